# XOR under MultiNEAT's own XOR example (examples/TestNEAT_xor.py at the
# 2024 head of peter-ch/MultiNEAT), at population 150 where the example has
# 100. Keys the example leaves unset take MultiNEAT 2024's defaults: threshold
# step 0.1, old-age penalty 0.5, tournament of 5, first weights uniform in
# [-max_weight, max_weight]. Scored as Stanley and Miikkulainen define XOR
# (study xor-multineat-scored scores it as the example does).
# 100 seeds in process: sinew-neat-bench xor-multineat
name: xor_multineat_example
seed: 1
generations: 100
stop_when_solved: true
scenario:
  task:
    kind: xor
    network: {mode: feed_forward, bias: 1.0}
neat:
  population: 150
  compatibility_threshold: 2.0
  min_species: 2
  max_species: 10
  recurrent_prob: 0
  max_weight: 8
  initial_weight_range: 8
  multineat:
    normalize_genome_size: true
    weight_diff_coeff: 0.1
    young_age_threshold: 15
    species_stagnation: 15
    old_age_threshold: 35
    overall_mutation_rate: 1.0
    crossover_rate: 0
    multipoint_crossover_rate: 0
    survival_rate: 0.2
    tournament_size: 5
    mutate_weights_prob: 0.05
    add_neuron_prob: 0.001
    add_link_prob: 0.3
    remove_link_prob: 0
    weight_mutation_rate: 0.25
    weight_mutation_max_power: 0.5
    weight_replacement_rate: 0.9
    weight_replacement_max_power: 8.0
    mutate_weights_severe_prob: 0
