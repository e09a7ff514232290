# @package _global_
# Ablation: conf/inputs/shape.yaml.
defaults:
  - override /inputs: shape
