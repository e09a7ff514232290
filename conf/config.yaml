# The defaults list of aff's configuration. Every key, its type, range, default and meaning
# is declared once, in src/aff/schema.py; importing aff.config registers those defaults as
# the config groups below (Hydra's ConfigStore). Experiment files (conf/experiment/) set
# values on top. Snakemake composes this once (Snakefile); each stage is also a Hydra app
# (python -m aff.apps.<stage>) that reads the same keys.
defaults:
  - aff_defaults
  - _self_
  - sim: default
  - perception: default
  - inputs: default
  - ae: default
  - cluster: default
  - bn: default
  - svm: default
  - eval: default
  - sweep: default
  - plan: default
  - tracking: default
  - experiment: paper
  # an imported dataset of conf/dataset/ (dataset=<name>, its own results folder); none by default
  - dataset: null
  # one ablation of conf/ablation/ (ablation=<name>); none by default
  - ablation: null

hydra:
  job:
    chdir: false
    config:
      override_dirname:
        # the keys that pick the experiment's folder itself (aff.variants.FOLDER_KEYS)
        exclude_keys: [experiment, dataset, exp_name, paths.results, dataset.dir]
  # Deterministic folders, never timestamps; Snakemake rules point run.dir at their outputs.
  # A stage run by hand with other overrides records its config in a folder named after them,
  # never in the one of the workflow's job of that stage.
  run:
    dir: ${paths.results}/${exp_name}/hydra/${hydra.job.name}/${hydra.job.override_dirname}
  sweep:
    dir: ${paths.results}/${exp_name}/hydra/multirun/${hydra.job.name}
    subdir: ${hydra.job.override_dirname}
