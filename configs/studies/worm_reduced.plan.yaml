# A reduced chapter 8 study (docs/study-worm.md has its results): SC, IC and
# ANN-only worms of 3, 6, 9 and 12 joints, 5 replicates each, population 30
# and 50 generations instead of 1 to 12 joints x 120 x 1,000 x 20; about half
# an hour on two quiet cores.
#   sinew experiment configs/studies/worm_reduced.plan.yaml
name: worm-reduced
replicates: 5
treatments:
  - {name: sc, config: ../chapter8/worm_sc.yaml, set: [generations=50, neat.population=30]}
  - {name: ic, config: ../chapter8/worm_ic.yaml, set: [generations=50, neat.population=30]}
  - {name: ann, config: ../chapter8/worm_ann.yaml, set: [generations=50, neat.population=30]}
sweep:
  key: scenario.robot.worm.joints
  label: j
  values: ["3", "6", "9", "12"]
