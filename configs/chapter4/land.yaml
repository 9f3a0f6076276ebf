# Dissertation chapter 4, treatment 1: the amphibious robot with passive fin
# hinges (docs/physics.md, "The amphibian"), evolved on land only (a flat surface); fitness: forward distance in 10 s.
#   11 genes (table 4.1): fin height and width, body width, arm width, fin
#   friction, and per medium the arms' frequency and high and low limits;
#   constraints fin width <= arm width, body + 2 arms <= max_total_width,
#   low < high (the GA resamples a child that breaks one: docs/ga.md)
#   population 250, 400 generations, 20 replicates (seeds 1-20); elitism of
#   the best; tournament of 3; single-point crossover 25%; mutation 30% per
#   genome (one gene)
# One replicate: sinew run configs/chapter4/land.yaml --seed 1
# All three treatments: sinew experiment configs/chapter4/amphibian.plan.yaml
name: ch4-land
seed: 1
generations: 400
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
  medium: land
  water:
    depth: 1
  amphibious:  # used by treatment 3 only (both.yaml)
    land_reference: 0.5
    water_reference: 0.5
  robot:
    amphibian: {}
  controller:
    sinusoid: {}
