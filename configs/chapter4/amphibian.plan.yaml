# Chapter 4: the three treatments of section 4.2.2, 20 replicates each
# (seeds 1-20): 60 runs of 100,000 evaluations (treatment 3 evaluates each
# genome twice, once per medium).
#   sinew experiment configs/chapter4/amphibian.plan.yaml
#   sinew experiment configs/chapter4/amphibian.plan.yaml -r 2 -g 20   # a quick look
# Treatment 3's references (scenario.amphibious) should be the best distances
# of treatments 1 and 2: run those first and set them (docs/experiments.md).
name: chapter4-amphibian
replicates: 20
treatments:
  - {name: land, config: land.yaml}
  - {name: water, config: water.yaml}
  - {name: both, config: both.yaml}
