# A study (`--config study=<name>`, conf/study/<name>.yaml): every variant x seed is one run
# (RUNS in common.smk), learned and evaluated at the study's points in its own folders;
# this rule compares them side by side. Included only when a study is asked for.
STUDY = load_study(config["study"])
STUDY_DIR = study_dir(PLAIN.run.exp_dir, config["study"], OVERRIDES)
STUDY_REPORT = {  # the comparison in the report (comparison.md holds the same table, for GitHub)
    "comparison.csv": ("study_table", f"Study {config['study']}", "Comparison table"),
    "comparison.png": ("study_figure", f"Study {config['study']}", "Comparison figure"),
}


rule compare_study:
    """The study's comparison: one row per variant, mean +- sd over seeds, and a figure."""
    input:
        lambda wildcards: [p for _, _, metrics, loop in study_members() for p in (metrics, loop) if p],
    output:
        for_report(study_targets(), STUDY_REPORT),
    params:
        study=config.get("study"),
        out=STUDY_DIR,
        members=lambda wildcards: " ".join(shlex.quote(f"{v}:{s}:{m}" + (f":{c}" if c else ""))
                                           for v, s, m, c in study_members()),
        reference=STUDY.reference,
        # in one order and spelling (aff.variants.effective): the same overrides rerun nothing
        overrides=shlex.join([f"experiment={EXPERIMENT}", *variants.effective(config["overrides"])]),
        # its code's hash (aff.code): Snakemake's own code trigger sees only the command
        code=aff.code.code_hash("compare_study"),
    log:
        STUDY_DIR / "compare.log",
    threads: 1
    resources:
        **job_resources("summarize"),
    conda:
        "../envs/aff.yaml"
    shell:
        "python -m aff.apps.compare_study --study {params.study} --out {params.out} --reference {params.reference}"
        " --run {params.members} -- {params.overrides} > {log} 2>&1"
