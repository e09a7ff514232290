# A study small enough for the test suite: 2 variants x 2 seeds at one point of the smoke
# experiment (`snakemake --config experiment=smoke study=smoke`).
variants:
  base: []
  no_shape_effect: [ablation=no_shape]
seeds: [0, 1]
points: [[5, 2]]
reference: base
plan: false
