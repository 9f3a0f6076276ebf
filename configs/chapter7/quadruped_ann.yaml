# Dissertation chapter 7, quadruped, ANN-only: one network output per motor axis.
#   2-DOF hip and knee joints, +-120 degrees per axis; outputs SC 8, IC 32, ANN-only 16
#   inputs: the sinusoid, touch per foot, two angles per joint, and the bias
#   neuron (22 in all); NEAT with table 7.1's parameters (Sinew's defaults)
#   population 100, 2000 generations, 20 replicates
#   fitness: distance travelled by the torso in 10 s on a high-friction surface
# All three treatments: sinew experiment configs/chapter7/quadruped.plan.yaml
name: ch7-quadruped-ann
seed: 1
generations: 2000
neat:
  population: 100
scenario:
  duration: 10
  control_period: 0.02
  physics:
    friction: 3.0
  robot:
    quadruped: {hip_limit_deg: 120, knee_limit_deg: 120}
  controller:
    network:
      mapping: ann
      signal_frequency: 1
      sensors: {sinusoid: true, touch: true, joint_angles: true}
