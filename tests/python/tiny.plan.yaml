# The Python package's tests (conftest.py): a DMM quadruped (GA) and an SC
# hybrid worm (NEAT), 2 replicates of 2 generations of 6, 1 s each.
name: python-test
replicates: 2
treatments:
  - {name: dmm, config: ../../configs/quickstart.yaml, set: [generations=2, ga.population=6, scenario.duration=1]}
  - {name: sc, config: ../../configs/chapter8/worm_sc.yaml, set: [generations=2, neat.population=6, scenario.duration=1]}
