# XOR under the dissertation's table 7.1 parameters (Sinew's defaults), at
# population 150. 100 seeds in process: sinew-neat-bench xor-table71
name: xor_table71
seed: 1
generations: 100
stop_when_solved: true
scenario:
  task:
    kind: xor
    network: {mode: feed_forward, bias: 1.0}
neat:
  population: 150
