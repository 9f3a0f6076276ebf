# A reduced chapter 6 study (docs/study-chapter6.md has its results): the
# DMM driven by one sinusoid (GA) against a NEAT network fed by the same
# sinusoid, 5 replicates each, population 50 and 300 generations instead of
# 100 x 12,000 x 20; about half an hour on two quiet cores.
#   sinew experiment configs/studies/chapter6_reduced.plan.yaml
name: chapter6-reduced
replicates: 5
treatments:
  - {name: dmm, config: ../chapter6/dmm_sinusoid.yaml, set: [generations=300, ga.population=50]}
  - {name: ann, config: ../chapter6/ann_sinusoid.yaml, set: [generations=300, neat.population=50]}
