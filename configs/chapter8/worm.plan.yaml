# Chapter 8: SC, IC and ANN-only worms of 1 to 12 joints, 20 replicates
# each: 36 treatments, 720 runs.
#   sinew experiment configs/chapter8/worm.plan.yaml
#   sinew experiment configs/chapter8/worm.plan.yaml -r 2 -g 20   # a quick look
name: chapter8-worm
replicates: 20
treatments:
  - {name: sc, config: worm_sc.yaml}
  - {name: ic, config: worm_ic.yaml}
  - {name: ann, config: worm_ann.yaml}
sweep:
  key: scenario.robot.worm.joints
  label: j
  values: ["1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "11", "12"]
