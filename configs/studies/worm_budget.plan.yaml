# The chapter 8 finding followed with budget (docs/findings.md): the reduced
# worm study's 3- and 12-joint treatments (SC, IC, ANN-only, 5 replicates,
# population 30), the same runs as configs/studies/worm_reduced.plan.yaml,
# continued past its 50 generations by -g. scripts/budget-studies.sh worm runs
# it at 50, 200 and 500 generations (1x, 4x, 10x).
#   sinew experiment configs/studies/worm_budget.plan.yaml -g 200
name: worm-budget
replicates: 5
treatments:
  - {name: sc, config: ../chapter8/worm_sc.yaml, set: [generations=50, neat.population=30]}
  - {name: ic, config: ../chapter8/worm_ic.yaml, set: [generations=50, neat.population=30]}
  - {name: ann, config: ../chapter8/worm_ann.yaml, set: [generations=50, neat.population=30]}
sweep:
  key: scenario.robot.worm.joints
  label: j
  values: ["3", "12"]
