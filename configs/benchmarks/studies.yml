# sinew-neat-bench's studies (docs/neat.md, "The study file"): NEAT's
# published benchmarks, each an experiment config of this folder run over
# many seeds from scratch. A study is `sinew run CONFIG --set KEY=VALUE ...`
# for seeds --first-seed, --first-seed + 1, ..., each run stopping at its
# first solver, counted as NEAT 1.2.1 counts (master/study/BenchmarkCount).
#
#   name         names the study on the command line and over its table
#   description  the table's title after the name
#   config       its experiment config, relative to this file
#   set          KEY=VALUE overrides of that config, as `sinew run --set`
#                (`sinew keys` lists the keys); the command line's --set,
#                --generations and --population apply after them
#   seeds        runs (default 100; --seeds replaces it)
#   block        > 0: also a table row per block of this many seeds
#   reference    the published or measured figure its rows compare with
#   default      run when sinew-neat-bench is given no study
#
# (The file ends in .yml, not .yaml: every *.yaml under configs/ but the
# *.plan.yaml is an experiment config, and the tests load each as one.)
studies:
  # MultiNEAT's own XOR example (examples/TestNEAT_xor.py) as of 2024.
  - name: xor-multineat
    description: XOR, MultiNEAT's XOR example parameters (2024)
    config: xor_multineat_example.yaml
    reference: "MultiNEAT 2024 head, same parameters, one feed-forward pass and the 0.5 criterion, 300 generations: 100/100 at 3,441"
    default: true
  - name: xor-multineat-300
    description: XOR, MultiNEAT's XOR example parameters (2024), 300 generations as the example allows
    config: xor_multineat_example.yaml
    set: [generations=300]
    reference: "MultiNEAT 2024 head, same parameters, one feed-forward pass and the 0.5 criterion, 300 generations: 100/100 at 3,441"
    default: true
  # As the example scores and stops: two synchronous activations per
  # pattern, solved when the fitness exceeds 15.
  - name: xor-multineat-scored
    description: "XOR, MultiNEAT's XOR example parameters (2024), scored as the example: two synchronous activations, solved above fitness 15"
    config: xor_multineat_example.yaml
    set:
      - scenario.task.network.mode=synchronous
      - scenario.task.activations=2
      - scenario.task.solve_fitness=15
    reference: "MultiNEAT 2024 head, its example's scoring, 300 generations: 100/100 at 5,131"
    default: true
  - name: xor-multineat-scored-300
    description: XOR, MultiNEAT's XOR example parameters (2024), scored as the example, 300 generations
    config: xor_multineat_example.yaml
    set:
      - scenario.task.network.mode=synchronous
      - scenario.task.activations=2
      - scenario.task.solve_fitness=15
      - generations=300
    reference: "MultiNEAT 2024 head, its example's scoring, 300 generations: 100/100 at 5,131"
    default: true
  # An earlier version of the example.
  - name: xor-multineat-earlier
    description: XOR, an earlier MultiNEAT XOR example's parameters
    config: xor_multineat_example_earlier.yaml
    default: true
  # The earlier example leaves the threshold step at MultiNEAT's default:
  # 0.3 in 2012-2015 (CompatTresholdModifier), 0.1 since.
  - name: xor-multineat-earlier-step03
    description: XOR, an earlier MultiNEAT XOR example's parameters, threshold step 0.3 (MultiNEAT 2012-2015)
    config: xor_multineat_example_earlier.yaml
    set: [neat.compatibility_modifier=0.3]
    default: true
  # The dissertation's table 7.1 (Sinew's defaults) at population 150.
  - name: xor-table71
    description: XOR, the dissertation's table 7.1 parameters
    config: xor_table71.yaml
    default: true
  # NEAT 1.2.1's pole2_markov.ne / test.ne in Stanley's vocabulary (Stanley
  # and Miikkulainen 2002 used it for XOR and the double pole).
  - name: xor-stanley
    description: XOR, NEAT 1.2.1 parameters (Stanley vocabulary)
    config: xor_stanley.yaml
    reference: "NEAT 1.2.1 published (Stanley 2002): 100/100 at 4,755"
    default: true
  - name: dpv
    description: double pole with velocities, NEAT 1.2.1 parameters
    config: double_pole.yaml
    seeds: 20
    reference: "NEAT published: 3,600"
    default: true
  # The whole neat section of xor_multineat_example_earlier.yaml in place of
  # the double pole's (tests/master/BenchmarkStudyTest.cpp checks it is).
  - name: dpv-multineat
    description: double pole with velocities, the earlier MultiNEAT XOR example's parameters
    config: double_pole.yaml
    set:
      - >-
        neat={population: 150, compatibility_threshold: 2.0, min_species: 5, max_species: 10,
        recurrent_prob: 0, max_weight: 8, multineat: {weight_diff_coeff: 4.0,
        young_age_threshold: 15, species_stagnation: 15, old_age_threshold: 35,
        overall_mutation_rate: 0.8, mutate_weights_prob: 0.9, weight_mutation_max_power: 2.5,
        weight_replacement_max_power: 5.0, mutate_weights_severe_prob: 0.5,
        weight_mutation_rate: 0.25, add_neuron_prob: 0.03, add_link_prob: 0.05,
        remove_link_prob: 0, crossover_rate: 0.75, multipoint_crossover_rate: 0.4,
        survival_rate: 0.2}}
    seeds: 20
    reference: "NEAT published: 3,600"
  # NEAT 1.2.1's p2nv.ne, population 1000, and its pole2_epoch: one
  # champion a generation is solve-tested (neat::champion_to_test), as
  # `sinew run` does.
  - name: dpnv
    description: double pole without velocities, NEAT 1.2.1 p2nv parameters and champion rule
    config: double_pole_no_velocities.yaml
    seeds: 40
    block: 20
    reference: "NEAT 1.2.1 published: 33,184"
  - name: pole1
    description: single pole, NEAT 1.2.1 parameters, random starts
    config: single_pole.yaml
    seeds: 20
