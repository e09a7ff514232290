# @package _global_
# Tiny: the whole DAG in well under 3 minutes on 2 cores (tests and CI).
exp_name: smoke

sim:
  n_shards: 2
  interactions_per_shard: 24

plan:
  search_states: 10
  episodes: 1
  # 48 interactions: about 9 train interactions per action
  neighbours: 5

# a 2 x 2 grid around the paper's point keeps the sweep (and its summary) in the smoke run
sweep:
  object_k: [5, 7]
  bottleneck: [2, 3]

eval:
  curve_points: 21
  latent_views: [[30, 45], [80, 0]]
