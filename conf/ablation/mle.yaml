# @package _global_
# Ablation: conf/bn/mle.yaml.
defaults:
  - override /bn: mle
