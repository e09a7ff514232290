# aff: the whole pipeline. `snakemake -j2` runs the paper's experiment;
# `snakemake -j2 --config experiment=smoke` the tiny one;
# `snakemake -j2 --config overrides='["sim.n_shards=8", "seed=3"]'` passes Hydra overrides.
# The Hydra configuration is composed and checked once, here, before any job starts.

from snakemake.utils import min_version, validate

min_version("9.0")


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/featurize.smk"
include: "workflow/rules/learn.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/plan.smk"


rule all:
    input:
        final_targets(),
    default_target: True
