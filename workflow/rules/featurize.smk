rule featurize:
    """Every interaction's range images -> the paper's 43 features, initial/final/effect."""
    input:
        expand(f"{EXP_DIR}/shards/{{shard}}.parquet", shard=SHARD_IDS),
    output:
        f"{EXP_DIR}/features.parquet",
    params:
        cfg=section_hash("seed", "perception"),
    log:
        f"{LOGS}/featurize.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/featurize.tsv"
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("featurize", run_dir="featurize") + " > {log} 2>&1"


rule feature_figures:
    """The paper's Fig. 4: one cylinder's 43 features, and the mean of each object type."""
    input:
        f"{EXP_DIR}/features.parquet",
    output:
        f"{EXP_DIR}/figures/features_cylinder.png",
        f"{EXP_DIR}/figures/features_by_object.png",
    log:
        f"{LOGS}/feature_figures.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/feature_figures.tsv"
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("feature_figures", run_dir="feature_figures") + " > {log} 2>&1"
