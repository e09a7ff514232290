# Learning. What a sweep parameter does not change is fitted once: effect categories and
# the four SVMs that never see object categories once per experiment, the autoencoder once
# per bottleneck; object categories, the network and SVM (b) once per sweep point.


rule learn_effects:
    """Effect categories: K-means on the 7 non-shape effect features (paper section 4.2)."""
    input:
        f"{EXP_DIR}/features.parquet",
    output:
        f"{EXP_DIR}/effects/{layout.EFFECT_MODEL}",
        f"{EXP_DIR}/effects/{layout.EFFECT_CATEGORIES}",
    params:
        cfg=section_hash("seed", "cluster", without=["cluster.object_k"]),
    log:
        f"{LOGS}/learn_effects.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/learn_effects.tsv"
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("learn_effects", run_dir="learn_effects") + " > {log} 2>&1"


rule learn_autoencoder:
    """The autoencoder of one bottleneck size and the latent code of every interaction."""
    input:
        f"{EXP_DIR}/features.parquet",
    output:
        f"{EXP_DIR}/ae/bottleneck~{{bottleneck}}/{layout.AE_MODEL}",
        f"{EXP_DIR}/ae/bottleneck~{{bottleneck}}/{layout.AE_LOSS}",
        f"{EXP_DIR}/ae/bottleneck~{{bottleneck}}/{layout.LATENT}",
    params:
        cfg=section_hash("seed", "ae", without=["ae.bottleneck"]),
    log:
        f"{LOGS}/learn_autoencoder/bottleneck~{{bottleneck}}.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/learn_autoencoder/bottleneck~{{bottleneck}}.tsv"
    wildcard_constraints:
        bottleneck=r"\d+",
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("learn_autoencoder", "ae.bottleneck={wildcards.bottleneck}",
            run_dir=f"learn_autoencoder/bottleneck~{{wildcards.bottleneck}}") + " > {log} 2>&1"


rule learn_svm:
    """The SVM baselines of [29] that need no object categories: (a), (c), (d), (e)."""
    input:
        f"{EXP_DIR}/features.parquet",
        f"{EXP_DIR}/effects/{layout.EFFECT_CATEGORIES}",
    output:
        [f"{EXP_DIR}/svm/{layout.svm_file(name)}" for name in layout.SHARED_BASELINES],
    params:
        cfg=section_hash("seed", "svm"),
    log:
        f"{LOGS}/learn_svm.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/learn_svm.tsv"
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("learn_svm", run_dir="learn_svm") + " > {log} 2>&1"


rule learn_point:
    """One sweep point: object categories, the Bayesian network O -> E <- A, SVM (b)."""
    input:
        f"{EXP_DIR}/features.parquet",
        f"{EXP_DIR}/effects/{layout.EFFECT_MODEL}",
        f"{EXP_DIR}/effects/{layout.EFFECT_CATEGORIES}",
        [f"{EXP_DIR}/ae/bottleneck~{{bottleneck}}/{layout.LATENT}"] if USES_AUTOENCODER else [],
    output:
        f"{POINT_DIR}/{layout.CATEGORIES}",
        f"{POINT_DIR}/{layout.OBJECT_MODEL}",
        f"{POINT_DIR}/{layout.NETWORK}",
        f"{POINT_DIR}/{layout.svm_file('object_from_effect_action')}",
        f"{POINT_DIR}/{layout.CONFIG}",
    params:
        cfg=section_hash("seed", "cluster", "bn", "svm", without=["cluster.object_k"]),
    log:
        f"{LOGS}/learn_point/{SWEEP.wildcard_pattern}.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/learn_point/{SWEEP.wildcard_pattern}.tsv"
    wildcard_constraints:
        object_k=r"\d+",
        bottleneck=r"\d+",
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        point_app("learn_point") + " > {log} 2>&1"
