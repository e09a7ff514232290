$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Snakemake-level configuration of aff. Every experiment parameter lives in Hydra
  (conf/); Snakemake only picks the experiment and passes Hydra overrides through.
type: object
properties:
  experiment:
    type: string
    pattern: "^[A-Za-z0-9_]+$"
    description: name of a file conf/experiment/<name>.yaml
    default: paper
  overrides:
    type: array
    items:
      type: string
      # Hydra's override grammar: key=value, +key=value (add), ++key=value (add or set),
      # ~key or ~key=value (delete)
      pattern: "^((\\+\\+|[+~])?[A-Za-z_][A-Za-z0-9_.]*=.*|~[A-Za-z_][A-Za-z0-9_.]*)$"
    description: Hydra overrides, e.g. ["sim.n_shards=8", "seed=3"] or ["ablation=pca"]
    default: []
  dataset:
    type: ["string", "null"]
    pattern: "^[A-Za-z0-9_]+$"
    description: name of a file conf/dataset/<name>.yaml; learns from that imported dataset instead of the simulation
    default: null
  study:
    type: ["string", "null"]
    pattern: "^[A-Za-z0-9_]+$"
    description: name of a file conf/study/<name>.yaml; builds that study's comparison instead of the run
    default: null
additionalProperties: false
