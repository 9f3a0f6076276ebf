# Chapter 5: the five tail treatments of table 5.1, 25 replicates each
# (seeds 1-25): 125 runs of 600,000 evaluations.
#   sinew experiment configs/chapter5/hopper.plan.yaml
#   sinew experiment configs/chapter5/hopper.plan.yaml -r 2 -g 20   # a quick look
name: chapter5-hopper
replicates: 25
treatments:
  - {name: no-tail, config: hopper_no_tail.yaml}
  - {name: fixed-tail, config: hopper_fixed_tail.yaml}
  - {name: actuated-tail, config: hopper_actuated_tail.yaml}
  - {name: ghost-tail, config: hopper_ghost_tail.yaml}
  - {name: evolved-tail, config: hopper_evolved_tail.yaml}
