# Double pole balancing without velocities: inputs x, theta1, theta2 and the
# bias (0.5); Gruau's fitness over 1000 steps; solved when a genome balances
# 100,000 steps from the standard start and then 200 of the 625
# generalisation starts. NEAT 1.2.1's p2nv parameters, population 1000.
# 20 seeds: sinew-neat-bench dpnv --seeds 20
name: double_pole_no_velocities
seed: 1
generations: 200
stop_when_solved: true
scenario:
  task:
    kind: double_pole_no_velocities
    max_steps: 100000
    network: {mode: feed_forward, bias: 0.5}
neat:
  population: 1000
  compatibility_threshold: 4.0
  dynamic_compatibility: false
  max_weight: 8
  recurrent_prob: 0.05
  interspecies_mating_rate: 0.001
  link_tries: 20
  stanley:
    c1: 1.0
    c2: 1.0
    c3: 3.0
    age_significance: 1.0
    survival_threshold: 0.4
    mutate_only_prob: 0.25
    mutate_link_weights_prob: 0.8
    mutate_add_node_prob: 0.01
    mutate_add_link_prob: 0.3
    mate_multipoint_prob: 0.6
    mate_only_prob: 0.2
    dropoff_age: 15
    weight_mut_power: 1.8
