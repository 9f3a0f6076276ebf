# Quick start: the chapter 6 quadruped (dissertation, treatment 1) driven by
# the Digital Muscle Model, evolved by the chapter 6 GA. The same experiment
# as configs/chapter6/dmm_sinusoid.yaml, shortened to finish in about two
# minutes on two cores. Every key not given here takes its default; `sinew
# config configs/quickstart.yaml` prints them all.
name: quickstart
seed: 1
generations: 80
ga:
  population: 100
