# @package _global_
# Ablation: conf/inputs/visibility_only_effect.yaml.
defaults:
  - override /inputs: visibility_only_effect
