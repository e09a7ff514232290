# @package _global_
# Ablation: conf/inputs/no_shape_effect.yaml.
defaults:
  - override /inputs: no_shape_effect
