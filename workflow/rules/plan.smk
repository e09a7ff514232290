PLAN_POINT = f"{EXP_DIR}/sweep/object_k~{CFG.plan.object_k}/bottleneck~{CFG.plan.bottleneck}"


rule plan:
    """Plans for desired effects with the network, executed and perceived in the simulator."""
    input:
        f"{EXP_DIR}/features.parquet",
        f"{EXP_DIR}/effects/{layout.EFFECT_CATEGORIES}",
        f"{EXP_DIR}/svm/{layout.svm_file('effect_from_object_action')}",
        f"{PLAN_POINT}/{layout.NETWORK}",
        f"{PLAN_POINT}/{layout.OBJECT_MODEL}",
        [f"{EXP_DIR}/ae/bottleneck~{CFG.plan.bottleneck}/{layout.AE_MODEL}"] if USES_AUTOENCODER else [],
        [f"{EXP_DIR}/{eval_files.STORE_FILE}"] if CFG.tracking.enabled else [],
    output:
        f"{EXP_DIR}/planning/search.csv",
        f"{EXP_DIR}/planning/episodes.csv",
        f"{EXP_DIR}/planning/closed_loop.csv",
        f"{EXP_DIR}/planning/planning.md",
    params:
        cfg=section_hash("seed", "plan", "sim", "perception", "tracking"),
    log:
        f"{LOGS}/plan.log",
    benchmark:
        f"{EXP_DIR}/benchmarks/plan.tsv"
    threads: 1
    conda:
        "../envs/aff.yaml"
    shell:
        app("plan", run_dir="plan") + " > {log} 2>&1"
