# Dissertation chapter 6, treatment 2: a NEAT network fed by the sinusoid
# alone (1 input, plus the bias neuron) drives the 16 motor axes of the
# quadruped directly (16 outputs, ANN-only mapping).
#   population 100, 12,000 generations, 20 replicates (as treatment 1)
#   NEAT: overall mutation 33%, weight mutation 90%, add neuron 10%, add link 80%
#   fitness: distance from the start after 5 s
# Both treatments together: sinew experiment configs/chapter6/study.plan.yaml
name: ch6-ann-sinusoid
seed: 1
generations: 12000
neat:
  population: 100
  multineat:
    overall_mutation_rate: 0.33
    mutate_weights_prob: 0.9
    add_neuron_prob: 0.1
    add_link_prob: 0.8
scenario:
  duration: 5
  control_period: 0.02
  robot:
    quadruped: {}
  controller:
    network:
      mapping: ann
      signal_frequency: 1
      sensors: {sinusoid: true, touch: false, joint_angles: false}
