# Chapter 6: DMM driven by one sinusoid (GA) vs a NEAT network fed by the
# same sinusoid; 20 replicates each, seeds 1-20.
#   sinew experiment configs/chapter6/study.plan.yaml
#   sinew experiment configs/chapter6/study.plan.yaml -r 2 -g 20   # a quick look
name: chapter6
replicates: 20
treatments:
  - {name: dmm, config: dmm_sinusoid.yaml}
  - {name: ann, config: ann_sinusoid.yaml}
