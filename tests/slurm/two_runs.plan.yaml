# The Slurm test (slurm_test.sh): the quick start's quadruped, 2 replicates;
# the test shortens it further from the command line.
name: slurm-test
replicates: 2
treatments:
  - {name: quadruped, config: ../../configs/quickstart.yaml}
