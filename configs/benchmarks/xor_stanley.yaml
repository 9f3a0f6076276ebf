# XOR (Stanley and Miikkulainen 2002): inputs a, b and the bias, one
# output; fitness (4 - sum |error|)^2; solved when every output is on the
# right side of 0.5. NEAT 1.2.1's parameters (Stanley's vocabulary).
# Published: 4,755 evaluations on average, no failure in 100 runs.
# One run (stops at the first solver): sinew run configs/benchmarks/xor_stanley.yaml
# 100 seeds in process, with the table: sinew-neat-bench xor-stanley
name: xor_stanley
seed: 1
generations: 100
stop_when_solved: true
scenario:
  task:
    kind: xor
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
