# Dissertation chapter 7, hexapod, singly connected hybrid: one network output per muscle group.
#   2-DOF hip and knee joints, +-90 degrees per axis; outputs SC 12, IC 48, ANN-only 24
#   inputs: the sinusoid, touch per foot, two angles per joint, and the bias
#   neuron (32 in all); NEAT with table 7.1's parameters (Sinew's defaults)
#   population 120, 2000 generations, 20 replicates
#   fitness: distance travelled by the torso in 10 s on a high-friction surface
# All three treatments: sinew experiment configs/chapter7/hexapod.plan.yaml
name: ch7-hexapod-sc
seed: 1
generations: 2000
neat:
  population: 120
scenario:
  duration: 10
  control_period: 0.02
  physics:
    friction: 3.0
  robot:
    hexapod: {hip_limit_deg: 90, knee_limit_deg: 90}
  controller:
    network:
      mapping: sc
      signal_frequency: 1
      sensors: {sinusoid: true, touch: true, joint_angles: true}
