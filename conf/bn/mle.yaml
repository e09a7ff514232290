# The network's CPTs by maximum likelihood (no Dirichlet prior).
defaults:
  - default
  - _self_
estimator: mle
