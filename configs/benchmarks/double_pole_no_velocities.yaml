# Double pole balancing without velocities: inputs x, theta1, theta2 and the
# bias (0.5); Gruau's fitness over 1000 steps; solved when the one champion
# tested each generation (NEAT 1.2.1's pole2_epoch rule, docs/neat.md)
# balances 100,000 steps from the standard start and then 200 of the 625
# generalisation starts. NEAT 1.2.1's p2nv.ne, value by value (docs/neat.md,
# "p2nv, value by value"), population 1000.
# 40 seeds: sinew-neat-bench dpnv
name: double_pole_no_velocities
seed: 1
generations: 200
stop_when_solved: true
scenario:
  task:
    kind: double_pole_no_velocities
    max_steps: 100000
    # NEAT 1.2.1 activates its network once per step, one synchronous pass
    # (every link reads the previous pass), so hidden neurons delay.
    network: {mode: synchronous, bias: 0.5}
neat:
  population: 1000            # pop_size
  compatibility_threshold: 4.0  # compat_thresh
  dynamic_compatibility: false
  max_weight: 8               # mutate_link_weights' clamp
  recurrent_prob: 0.2         # recur_only_prob (recur_prob 0.05 is never read)
  recurrent_loop_prob: 0.5    # mutate_add_link: randfloat() > 0.5 tries a loop,
  loop_each_try: true         # drawn again at each of its tries
  interspecies_mating_rate: 0.001  # interspecies_mate_rate
  link_tries: 20              # newlink_tries
  innovations_forever: false  # NEAT 1.2.1 empties its innovation list every generation
  stanley:
    c1: 1.0                   # excess_coeff
    c2: 1.0                   # disjoint_coeff
    c3: 3.0                   # mutdiff_coeff
    age_significance: 1.0
    survival_threshold: 0.4   # survival_thresh
    mutate_only_prob: 0.25
    mutate_link_weights_prob: 0.8
    mutate_toggle_enable_prob: 0.1
    mutate_gene_reenable_prob: 0.05
    mutate_add_node_prob: 0.01
    mutate_add_link_prob: 0.3
    mate_multipoint_prob: 0.6  # mate_multipoint_avg_prob 0.4 is the rest
    mate_only_prob: 0.2
    dropoff_age: 15
    weight_mut_power: 1.8
