# @package _global_
# Ablation: conf/cluster/pca.yaml.
defaults:
  - override /cluster: pca
