# A reduced chapter 4 study (docs/study-amphibian.md has its results): the
# three treatments of section 4.2.2, 5 replicates each, population 50 and 40
# generations instead of 250 x 400 x 20; about 10 minutes on two cores.
#   sinew experiment configs/studies/amphibian_reduced.plan.yaml
name: amphibian-reduced
replicates: 5
treatments:
  - {name: land, config: ../chapter4/land.yaml, set: [generations=40, ga.population=50]}
  - {name: water, config: ../chapter4/water.yaml, set: [generations=40, ga.population=50]}
  - {name: both, config: ../chapter4/both.yaml, set: [generations=40, ga.population=50]}
