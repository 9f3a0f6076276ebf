# Dissertation chapter 5, treatment 4: the hopping kangaroo rat with
# an actuated tail that passes through the ground; 14 genes (table 5.1, docs/controllers.md).
#   population 150, 4000 generations, 25 replicates (seeds 1-25)
#   2-way tournament among ring neighbours (geographic selection; the
#   radius is our choice, the dissertation gives none: docs/ga.md)
#   single-point crossover 25% per genome; mutation 20% per gene, normal
#   with a small step (2% of the gene's range)
#   fitness: distance travelled in 10 s from a standing start
# One replicate: sinew run configs/chapter5/hopper_ghost_tail.yaml --seed 1
# All five treatments: sinew experiment configs/chapter5/hopper.plan.yaml
name: ch5-hopper-ghost-tail
seed: 1
generations: 4000
ga:
  population: 150
  tournament_size: 2
  elitism: 0
  selection: ring
  ring_radius: 5
  crossover: single_point
  crossover_rate: 0.25
  mutation_rate: 0.2
  mutation_sigma: 0
  mutation_sigma_floor: 0.02
scenario:
  duration: 10
  timestep: 0.005
  control_period: 0.01
  physics:
    stepper: exact
    stop_fudge: 0.1  # light toes and paws leave their stops without a jump (docs/physics.md)
  robot:
    hopper:
      treatment: ghost_tail
  controller:
    sinusoid:
      max_frequency: 2.5
      max_tail_frequency: 2.5
