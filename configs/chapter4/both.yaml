# Dissertation chapter 4, treatment 3: the amphibious robot with passive fin
# hinges (docs/physics.md, "The amphibian"), evolved on land and in water (one body, a controller for each);
#   fitness [4 - (2 - aqua)(2 - terr)]^2 with terr and aqua the distances over
#   scenario.amphibious' references (the best of treatments 1 and 2: set them
#   from your own runs, docs/experiments.md); every individual is logged to
#   individuals.csv, as the dissertation's fitness landscape (fig. 4.5).
#   11 genes (table 4.1): fin height and width, body width, arm width, fin
#   friction, and per medium the arms' frequency and high and low limits;
#   constraints fin width <= arm width, body + 2 arms <= max_total_width,
#   low < high (the GA resamples a child that breaks one: docs/ga.md)
#   population 250, 400 generations, 20 replicates (seeds 1-20); elitism of
#   the best; tournament of 3; single-point crossover 25%; mutation 30% per
#   genome (one gene)
# One replicate: sinew run configs/chapter4/both.yaml --seed 1
# All three treatments: sinew experiment configs/chapter4/amphibian.plan.yaml
name: ch4-both
seed: 1
generations: 400
record_individuals: true
ga:
  population: 250
  tournament_size: 3
  elitism: 1
  crossover: single_point
  crossover_rate: 0.25
  mutation_scope: per_genome
  mutation_rate: 0.3
scenario:
  duration: 10
  timestep: 0.005
  control_period: 0.01
  physics:
    stepper: exact
  medium: both
  water:
    depth: 1
  amphibious:  # the best distances of the reduced study's land and water runs (docs/study-amphibian.md)
    land_reference: 0.408
    water_reference: 0.0812
  robot:
    amphibian: {}
  controller:
    sinusoid: {}
