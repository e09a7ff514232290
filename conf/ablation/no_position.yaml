# @package _global_
# Ablation: conf/inputs/no_position.yaml.
defaults:
  - override /inputs: no_position
