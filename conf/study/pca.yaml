# One variant at one point: the object categories from PCA instead of the autoencoder,
# learned once (seed 0) at the paper's point, on the experiment's data.
# benchmarks/bench_study.py times it (issue 9: one variant at one point).
variants:
  pca: [ablation=pca]
seeds: [0]
points: [[7, 3]]
reference: pca
plan: false
