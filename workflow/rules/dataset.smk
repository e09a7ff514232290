# An imported dataset (`snakemake --config dataset=<name>`, conf/dataset/<name>.yaml): its canonical
# table with the folds once, one job per cross-validation fold, then the summary over the folds.


rule import_dataset:
    """The dataset's files -> the canonical table, every value checked, each row's fold."""
    input:
        from_owner("import_dataset", dataset_files),
    output:
        PAT.trials,
    params:
        cfg=trigger("import_dataset"),
        sources=from_owner("import_dataset", dataset_sources),
        overrides=overrides("import_dataset"),
    log:
        PAT.log("import_dataset"),
    benchmark:
        PAT.benchmark("import_dataset")
    threads: 1
    resources:
        **job_resources("import_dataset"),
    wildcard_constraints:
        root=roots("import_dataset"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("import_dataset")


rule dataset_fold:
    """One fold: the nodes' states and the network on the other folds, every question on this one."""
    input:
        from_owner("dataset_fold", lambda o: o.paths.trials),
    output:
        PAT.fold_files("{fold}"),
    params:
        cfg=trigger("dataset_fold"),
        overrides=overrides("dataset_fold"),
    log:
        PAT.log("dataset_fold", "fold~{fold}"),
    benchmark:
        PAT.benchmark("dataset_fold", "fold~{fold}")
    threads: 1
    resources:
        **job_resources("dataset_fold"),
    wildcard_constraints:
        root=roots("dataset_fold"),
        fold=r"\d+",
    conda:
        "../envs/aff.yaml"
    shell:
        # the app fixes Python's hash seed itself, as learn_structure's (aff.apps.stage_app)
        app("dataset_fold", "++dataset.fold={wildcards.fold}", job="fold~{wildcards.fold}")


rule summarize_dataset:
    """Mean and sd over the folds, the folds' shared edges, figures, the MLflow run, cv_report.md."""
    input:
        from_owner("summarize_dataset", lambda o: [o.paths.trials, *(o.paths.fold_files(f)[-1] for f in folds(o))]),
    output:
        for_report(PAT.cv_files, DATASET_REPORT),
        report(PAT.dataset_report, caption="../report/dataset_report.rst", category="Dataset",
               subcategory="Report"),
    params:
        cfg=trigger("summarize_dataset"),
        overrides=overrides("summarize_dataset"),
    log:
        PAT.log("summarize_dataset"),
    benchmark:
        PAT.benchmark("summarize_dataset")
    threads: 1
    resources:
        **job_resources("summarize_dataset"),
    wildcard_constraints:
        root=roots("summarize_dataset"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("summarize_dataset")
