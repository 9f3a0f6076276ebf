# Single pole balancing (NEAT 1.2.1's go_cart): 4 inputs and the bias, 2
# outputs (push right unless output 0 exceeds output 1), random start per
# evaluation; solved at 100,000 steps. 20 seeds: sinew-neat-bench pole1
name: single_pole
seed: 1
generations: 100
stop_when_solved: true
scenario:
  task:
    kind: single_pole
    max_steps: 100000
    network: {mode: feed_forward, bias: 1.0}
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
