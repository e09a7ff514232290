# Learning. What a sweep parameter does not change is fitted once: effect categories and
# the four SVMs that never see object categories once per experiment, the autoencoder once
# per bottleneck; object categories, the network and SVM (b) once per sweep point.


rule learn_effects:
    """Effect categories: K-means on the 7 non-shape effect features (paper section 4.2)."""
    input:
        from_owner("learn_effects", lambda o: o.paths.features),
    output:
        PAT.effect_model,
        PAT.effect_categories,
    params:
        cfg=trigger("learn_effects"),
        overrides=overrides("learn_effects"),
    log:
        PAT.log("learn_effects"),
    benchmark:
        PAT.benchmark("learn_effects")
    priority: plan_first("learn_effects")
    threads: 1
    resources:
        **job_resources("learn_effects"),
    wildcard_constraints:
        root=roots("learn_effects"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("learn_effects")


rule learn_autoencoder:
    """The autoencoder of one bottleneck size and the latent code of every interaction."""
    input:
        from_owner("learn_autoencoder", lambda o: o.paths.features),
    output:
        PAT.ae_files("{bottleneck}"),
    params:
        cfg=trigger("learn_autoencoder"),
        overrides=overrides("learn_autoencoder"),
    log:
        PAT.log("learn_autoencoder", "bottleneck~{bottleneck}"),
    benchmark:
        PAT.benchmark("learn_autoencoder", "bottleneck~{bottleneck}")
    wildcard_constraints:
        root=roots("learn_autoencoder"),
        bottleneck=r"\d+",
    priority: plan_first("learn_autoencoder")
    threads: 1
    resources:
        **job_resources("learn_autoencoder"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("learn_autoencoder", "ae.bottleneck={wildcards.bottleneck}", job="bottleneck~{wildcards.bottleneck}")


rule learn_svm:
    """The SVM baselines of [29] that need no object categories: (a), (c), (d), (e)."""
    input:
        from_owner("learn_svm", lambda o: [o.paths.features, o.paths.effect_categories]),
    output:
        [PAT.shared_svm(name) for name in paths.SHARED_BASELINES],
        PAT.svm_predictions,
    params:
        cfg=trigger("learn_svm"),
        overrides=overrides("learn_svm"),
    log:
        PAT.log("learn_svm"),
    benchmark:
        PAT.benchmark("learn_svm")
    priority: plan_first("learn_svm")
    threads: 1
    resources:
        **job_resources("learn_svm"),
    wildcard_constraints:
        root=roots("learn_svm"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("learn_svm")


rule learn_point:
    """One sweep point: object categories, the Bayesian network O -> E <- A, SVM (b)."""
    input:
        learn_point_inputs,
    output:
        for_report(POINT.learned(), POINT_REPORT, point_labels("learn_point")),
    params:
        cfg=trigger("learn_point"),
        overrides=overrides("learn_point"),
    log:
        PAT.log("learn_point", POINT_JOB),
    benchmark:
        PAT.benchmark("learn_point", POINT_JOB)
    wildcard_constraints:
        root=roots("learn_point"),
        object_k=r"\d+",
        bottleneck=r"\d+",
    priority: plan_first("learn_point")
    threads: 1
    resources:
        **job_resources("learn_point"),
    conda:
        "../envs/aff.yaml"
    shell:
        point_app("learn_point")
