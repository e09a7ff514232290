rule track_init:
    """Create the MLflow store and experiment once, before parallel jobs log into it."""
    output:
        f"{EXP_DIR}/{eval_files.STORE_FILE}",
    params:
        cfg=section_hash("tracking"),
    log:
        f"{LOGS}/track_init.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/track_init.tsv"
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("track_init", run_dir="track_init") + " > {log} 2>&1"


rule evaluate_point:
    """Tables 1-5, cluster quality, figures and the MLflow run of one sweep point."""
    input:
        f"{EXP_DIR}/features.parquet",
        f"{EXP_DIR}/effects/{layout.EFFECT_MODEL}",
        rules.learn_point.output,
        rules.learn_svm.output,
        [f"{EXP_DIR}/ae/bottleneck~{{bottleneck}}/{layout.LATENT}"] if USES_AUTOENCODER else [],
        [f"{EXP_DIR}/{eval_files.STORE_FILE}"] if CFG.tracking.enabled else [],
    output:
        [str(p) for p in eval_files.point_outputs(POINT_DIR)],
    params:
        cfg=section_hash("seed", "eval", "tracking"),
    log:
        f"{LOGS}/evaluate_point/{SWEEP.wildcard_pattern}.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/evaluate_point/{SWEEP.wildcard_pattern}.tsv"
    wildcard_constraints:
        object_k=r"\d+",
        bottleneck=r"\d+",
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        point_app("evaluate_point") + " > {log} 2>&1"


rule summarize:
    """The sweep summary, the parent MLflow run and report.md beside the paper's numbers."""
    input:
        [f"{d}/{eval_files.METRICS_FILE}" for d in POINT_DIRS],
        f"{EXP_DIR}/planning/planning.md",
    output:
        f"{EXP_DIR}/{eval_files.SUMMARY_FILE}",
        f"{EXP_DIR}/{eval_files.REPORT_FILE}",
    params:
        cfg=section_hash("sweep", "eval", "svm", "tracking"),
    log:
        f"{LOGS}/summarize.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/summarize.tsv"
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("summarize", run_dir="summarize") + " > {log} 2>&1"
