# @package _global_
# The paper's scale: about 42,000 interactions, 10,500 per action (section 4.1).
exp_name: paper

sim:
  n_shards: 42
  interactions_per_shard: 1000
