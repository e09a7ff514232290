# @package _global_
# Tiny: the whole DAG in well under 3 minutes on 2 cores (tests and CI).
exp_name: smoke

sim:
  n_shards: 2
  interactions_per_shard: 24
