# XOR under an earlier version of MultiNEAT's XOR example
# (examples/TestNEAT_xor.py with population 150, weight coefficient 4 and
# ArchiveEnforcement, which Sinew does not model). The threshold step is
# Sinew's 0.1; study xor-multineat-earlier-step03 uses 0.3, MultiNEAT's
# default until 2015.
# 100 seeds in process: sinew-neat-bench xor-multineat-earlier
name: xor_multineat_example_earlier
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
  min_species: 5
  max_species: 10
  recurrent_prob: 0
  max_weight: 8
  multineat:
    weight_diff_coeff: 4.0
    young_age_threshold: 15
    species_stagnation: 15
    old_age_threshold: 35
    overall_mutation_rate: 0.8
    mutate_weights_prob: 0.9
    weight_mutation_max_power: 2.5
    weight_replacement_max_power: 5.0
    mutate_weights_severe_prob: 0.5
    weight_mutation_rate: 0.25
    add_neuron_prob: 0.03
    add_link_prob: 0.05
    remove_link_prob: 0
    crossover_rate: 0.75
    multipoint_crossover_rate: 0.4
    survival_rate: 0.2
