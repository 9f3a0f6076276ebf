# Chapter 7, hexapod: SC and IC hybrids vs ANN-only, 20 replicates each.
#   sinew experiment configs/chapter7/hexapod.plan.yaml
#   sinew experiment configs/chapter7/hexapod.plan.yaml -r 3 -g 50   # a quick look
name: chapter7-hexapod
replicates: 20
treatments:
  - {name: sc, config: hexapod_sc.yaml}
  - {name: ic, config: hexapod_ic.yaml}
  - {name: ann, config: hexapod_ann.yaml}
