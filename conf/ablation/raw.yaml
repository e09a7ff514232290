# @package _global_
# Ablation: conf/cluster/raw.yaml.
defaults:
  - override /cluster: raw
