# Featurizing grows with the data, so it runs one job per shard (as simulate does); the
# gather only reads the shards' rows and assigns the split, which needs all of them.


rule featurize:
    """One shard's range images -> the paper's 43 features, initial/final/effect (no split yet)."""
    input:
        lambda wildcards: owner("featurize", wildcards).paths.shard(wildcards.shard),
    output:
        PAT.shard_features("{shard}"),
    params:
        cfg=trigger("featurize"),
        overrides=overrides("featurize"),
    log:
        PAT.log("featurize", "{shard}"),
    benchmark:
        PAT.benchmark("featurize", "{shard}")
    threads: 1
    resources:
        **job_resources("featurize"),
    wildcard_constraints:
        root=roots("featurize"),
        shard=r"\d+",
    conda:
        "../envs/aff.yaml"
    shell:
        app("featurize", "sim.shard={wildcards.shard}", job="{wildcards.shard}")


rule gather_features:
    """Every shard's features -> features.parquet, the train/test split assigned over all rows."""
    input:
        from_owner("gather_features", lambda o: [o.paths.shard_features(i) for i in range(o.cfg.sim.n_shards)]),
    output:
        PAT.features,
    params:
        cfg=trigger("gather_features"),
        overrides=overrides("gather_features"),
    log:
        PAT.log("gather_features"),
    benchmark:
        PAT.benchmark("gather_features")
    threads: 1
    resources:
        **job_resources("gather_features"),
    wildcard_constraints:
        root=roots("gather_features"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("gather_features")


rule feature_figures:
    """The paper's Fig. 4: one cylinder's 43 features, and the mean of each object type."""
    input:
        from_owner("feature_figures", lambda o: o.paths.features),
    output:
        [report(figure, caption="../report/fig4.rst", category="Figures", subcategory="Fig. 4: object features",
                labels={"figure": what})
         for figure, what in zip(PAT.feature_figures, ("one cylinder", "mean of each object type"))],
    params:
        cfg=trigger("feature_figures"),
        overrides=overrides("feature_figures"),
    log:
        PAT.log("feature_figures"),
    benchmark:
        PAT.benchmark("feature_figures")
    threads: 1
    resources:
        **job_resources("feature_figures"),
    wildcard_constraints:
        root=roots("feature_figures"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("feature_figures")
