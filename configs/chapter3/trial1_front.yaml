# Dissertation chapter 3, trial 1: station keeping against a flow from the front.
#   robot: the prototype of fig. 3.1 (13 cm body, 8 cm diameter, fins 8 x 2 cm),
#   a caudal fin within +-30 degrees, two continuous-rotation flippers
#   network: 9 inputs (previous three outputs, position x y z, distance to the
#   station x y z, each within +-1; no servo encoders) and 3 outputs (left and
#   right flipper speeds, caudal fin position), updated every 5 ms
#   evaluation: 120 s at 5 ms; no fitness in the first 60 s, then every 250 ms
#   1 - d / reward_radius if positive (the dissertation's 10 - d), mean over
#   the samples: 1 is on station for the whole evaluation phase
#   NEAT in Stanley's vocabulary: dropoff age 200, survival threshold 0.2,
#   mutate-only 0.25, mate-only 0.2; population 100, 2000 generations, 25 replicates
# All trials: sinew experiment configs/chapter3/station.plan.yaml
# The flow speed (2 cm/s) and reward radius (1 m) are ours: docs/physics.md, "Water".
name: ch3-trial1-front
seed: 1
generations: 2000
neat:
  population: 100
  stanley:
    dropoff_age: 200
    survival_threshold: 0.2
    mutate_only_prob: 0.25
    mate_only_prob: 0.2
# A 120 s evaluation takes about 0.35 s of CPU; on a loaded machine a worker
# can be busy with one for many seconds, so it is declared dead only after 60 s.
dispatch: {liveness: 60}
scenario:
  duration: 120
  timestep: 0.005
  control_period: 0.005
  medium: water
  water:
    depth: 2
    flow: {kind: constant, speed: 0.02, from_deg: 0}
  objective: station_keeping
  station_keeping: {transient: 60, sample_period: 0.25, reward_radius: 1.0}
  robot:
    fish: {}
  controller:
    network:
      mapping: ann
      sensors:
        sinusoid: false
        touch: false
        joint_angles: false
        previous_outputs: true
        position: true
        station_offset: true
        position_range: 1.0
