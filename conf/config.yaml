# The one source of experiment parameters. Snakemake composes this once (Snakefile);
# each stage is also a Hydra app (python -m aff.apps.<stage>) that reads the same keys.
defaults:
  - _self_
  - sim: default
  - perception: default
  - ae: default
  - cluster: default
  - bn: default
  - svm: default
  - eval: default
  - sweep: default
  - plan: default
  - tracking: default
  - experiment: paper

# Name of the experiment: outputs go to results/<exp_name>/ (set by the experiment file).
exp_name: ???
# Master seed: every random choice of every stage derives from it.
seed: 0

paths:
  # Relative to the working directory (the project root under Snakemake).
  results: results
  exp_dir: ${paths.results}/${exp_name}
  shards: ${paths.exp_dir}/shards
  features: ${paths.exp_dir}/features.parquet
  figures: ${paths.exp_dir}/figures

hydra:
  job:
    chdir: false
  # Deterministic folders, never timestamps; Snakemake rules point run.dir at their outputs.
  run:
    dir: ${paths.exp_dir}/hydra/${hydra.job.name}
  sweep:
    dir: ${paths.exp_dir}/hydra/multirun/${hydra.job.name}
    subdir: ${hydra.job.override_dirname}
