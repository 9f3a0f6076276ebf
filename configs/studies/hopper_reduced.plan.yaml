# A reduced chapter 5 study (the five tail treatments of table 5.1) sized to
# finish in about an hour on two quiet cores: 5 replicates each, population
# 40 and 30 generations instead of 25 x 150 x 4000 (docs/study-hopper.md).
#   sinew experiment configs/studies/hopper_reduced.plan.yaml --out studies/hopper-reduced
#   sinew tails studies/hopper-reduced/evolved-tail      # section 5.3.7
name: hopper-reduced
replicates: 5
treatments:
  - {name: no-tail, config: ../chapter5/hopper_no_tail.yaml, set: [generations=30, ga.population=40]}
  - {name: fixed-tail, config: ../chapter5/hopper_fixed_tail.yaml, set: [generations=30, ga.population=40]}
  - {name: actuated-tail, config: ../chapter5/hopper_actuated_tail.yaml, set: [generations=30, ga.population=40]}
  - {name: ghost-tail, config: ../chapter5/hopper_ghost_tail.yaml, set: [generations=30, ga.population=40]}
  - {name: evolved-tail, config: ../chapter5/hopper_evolved_tail.yaml, set: [generations=30, ga.population=40]}
