# Dissertation chapter 6, treatment 1: the Digital Muscle Model on a
# quadruped, driven by one shared sinusoid, evolved with a GA.
#   population 100, 12,000 generations (1.2 million evaluations), 20 replicates
#   2-way tournament, no elitism, crossover 10% (whole muscle groups),
#   mutation 2.5% per parameter, normal with ~10% spread
#   controller updated every 20 ms; fitness: distance from the start after 5 s
# One replicate per seed: sinew run configs/chapter6/dmm_sinusoid.yaml --seed 1
# (and --seed 2 .. 20). A full replicate is about 1.2M evaluations; at the
# measured ~50 evaluations per second per core (docs/performance.md) that is
# about 6.5 core-hours.
name: ch6-dmm-sinusoid
seed: 1
generations: 12000
ga:
  population: 100
  tournament_size: 2
  elitism: 0
  crossover_rate: 0.1
  mutation_rate: 0.025
  mutation_sigma: 0.1
scenario:
  duration: 5
  control_period: 0.02
  robot:
    quadruped: {}
  controller:
    dmm:
      nodes_per_group: 4
      signal_frequency: 1
