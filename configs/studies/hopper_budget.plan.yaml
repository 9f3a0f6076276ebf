# The chapter 5 finding followed with budget (docs/findings.md): treatments 2
# (fixed tail) and 5 (evolved tail) of the reduced hopper study, 5 replicates,
# population 40, the same runs as configs/studies/hopper_reduced.plan.yaml,
# continued past its 30 generations by -g. scripts/budget-studies.sh hopper
# runs it at 30, 120 and 300 generations (1x, 4x, 10x).
#   sinew experiment configs/studies/hopper_budget.plan.yaml -g 120
name: hopper-budget
replicates: 5
treatments:
  - {name: fixed-tail, config: ../chapter5/hopper_fixed_tail.yaml, set: [generations=30, ga.population=40]}
  - {name: evolved-tail, config: ../chapter5/hopper_evolved_tail.yaml, set: [generations=30, ga.population=40]}
