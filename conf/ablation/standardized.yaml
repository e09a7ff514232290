# @package _global_
# Ablation: conf/cluster/standardized.yaml.
defaults:
  - override /cluster: standardized
