# Dissertation chapter 8, worm of 1 to 12 2-DOF joints, individually connected hybrid: one network output per muscle node.
#   total length, width, height and mass fixed whatever the joint count;
#   joints +-90 degrees per axis; segments do not collide with each other
#   inputs: two angles per joint, touch per segment, and the bias neuron
#   NEAT with table 8.1's parameters (Sinew's defaults); 4 nodes per group
#   population 120, 1000 generations, 20 replicates per joint count
#   fitness: distance travelled in 10 s (the chapter gives no time; ours)
# Joint count: --set scenario.robot.worm.joints=N (6 here).
# Every joint count and treatment: sinew experiment configs/chapter8/worm.plan.yaml
name: ch8-worm-ic
seed: 1
generations: 1000
neat:
  population: 120
scenario:
  duration: 10
  control_period: 0.02
  robot:
    worm: {joints: 6, limit_deg: 90}
  controller:
    network:
      mapping: ic
      sensors: {sinusoid: false, touch: true, joint_angles: true}
      dmm: {nodes_per_group: 4}
