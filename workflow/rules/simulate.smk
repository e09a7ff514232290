rule simulate:
    """One shard of robot interactions (a pure function of seed, shard index, config)."""
    output:
        f"{EXP_DIR}/shards/{{shard}}.parquet",
    params:
        cfg=section_hash("seed", "sim"),
    log:
        f"{LOGS}/simulate/{{shard}}.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/simulate/{{shard}}.tsv"
    threads: 1
    resources:
        mem_mb=1024,
    wildcard_constraints:
        shard=r"\d+",
    conda:
        "../envs/aff.yaml"
    shell:
        app("simulate", "sim.shard={wildcards.shard}", run_dir=f"simulate/{{wildcards.shard}}") + " > {log} 2>&1"


rule scene_figure:
    """One interaction as a person would look at it: the scene and the range images."""
    output:
        f"{EXP_DIR}/figures/scene.png",
    params:
        cfg=section_hash("seed", "sim"),
    log:
        f"{LOGS}/scene_figure.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/scene_figure.tsv"
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("scene_figure", run_dir="scene_figure") + " > {log} 2>&1"
