# The report's browser test (browser_test.sh): a tiny chapter 8 sweep, SC
# and ANN-only worms of 2 and 3 joints, 2 replicates of 2 generations of 6.
name: report-test
replicates: 2
treatments:
  - {name: sc, config: ../../configs/chapter8/worm_sc.yaml, set: [generations=2, neat.population=6, scenario.duration=1]}
  - {name: ann, config: ../../configs/chapter8/worm_ann.yaml, set: [generations=2, neat.population=6, scenario.duration=1]}
sweep:
  key: scenario.robot.worm.joints
  label: j
  values: ["2", "3"]
