# Chapter 7, quadruped: SC and IC hybrids vs ANN-only, 20 replicates each.
#   sinew experiment configs/chapter7/quadruped.plan.yaml
#   sinew experiment configs/chapter7/quadruped.plan.yaml -r 3 -g 50   # a quick look
name: chapter7-quadruped
replicates: 20
treatments:
  - {name: sc, config: quadruped_sc.yaml}
  - {name: ic, config: quadruped_ic.yaml}
  - {name: ann, config: quadruped_ann.yaml}
