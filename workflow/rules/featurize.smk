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
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("featurize", f"hydra.run.dir={EXP_DIR}/hydra/featurize") + " > {log} 2>&1"
