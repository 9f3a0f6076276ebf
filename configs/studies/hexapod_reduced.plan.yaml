# A reduced chapter 7 hexapod study that fits in under an hour on two cores
# (docs/study-hexapod.md has its results): SC, IC and ANN-only, 5
# replicates each, a smaller population and fewer generations than the
# dissertation's 120 x 2000 x 20.
#   sinew experiment configs/studies/hexapod_reduced.plan.yaml
name: hexapod-reduced
replicates: 5
treatments:
  - {name: sc, config: ../chapter7/hexapod_sc.yaml, set: [generations=100, neat.population=40]}
  - {name: ic, config: ../chapter7/hexapod_ic.yaml, set: [generations=100, neat.population=40]}
  - {name: ann, config: ../chapter7/hexapod_ann.yaml, set: [generations=100, neat.population=40]}
