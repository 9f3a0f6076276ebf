# Double pole balancing with velocities (NEAT 1.2.1's CartPole): 6 inputs
# and the bias (0.5), one output, force (output - 0.5) x 20 N; fitness the
# actions survived; solved at 100,000. NEAT 1.2.1's parameters.
# Published: 3,600 evaluations on average. 20 seeds: sinew-neat-bench dpv
name: double_pole
seed: 1
generations: 200
stop_when_solved: true
scenario:
  task:
    kind: double_pole
    max_steps: 100000
    network: {mode: feed_forward, bias: 0.5}
neat:
  population: 150
  compatibility_threshold: 3.0
  dynamic_compatibility: false
  max_weight: 8
  recurrent_prob: 0
  interspecies_mating_rate: 0.001
  link_tries: 20
  stanley:
    c1: 1.0
    c2: 1.0
    c3: 0.4
    age_significance: 1.0
    survival_threshold: 0.2
    mutate_only_prob: 0.25
    mutate_link_weights_prob: 0.9
    mutate_add_node_prob: 0.03
    mutate_add_link_prob: 0.05
    mate_multipoint_prob: 0.6
    mate_only_prob: 0.2
    dropoff_age: 15
    weight_mut_power: 2.5
