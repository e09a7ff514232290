# The default study at paper scale: the ablations that test the report's explanations of
# where our numbers differ from the paper's, each learned with 3 seeds on the same data,
# at the paper's point. `snakemake --config study=default` builds
# results/<exp>/studies/default/comparison.{csv,md,png}.
variants:
  base: []
  pca: [ablation=pca]
  raw: [ablation=raw]
  shape: [ablation=shape]
  no_shape_effect: [ablation=no_shape]
  visibility_only_effect: [ablation=visibility_only]
  standardized_latent: [ablation=standardized]
seeds: [0, 1, 2]
points: [[7, 3]]
reference: base
plan: false
