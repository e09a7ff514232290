rule oracle:
    """What the closed loop's scenes allow: the oracle (every action sequence) and the fixed policy."""
    output:
        report(PAT.oracle, caption="../report/planning_oracle.rst", category="Planning",
               subcategory="What the world allows"),
    params:
        cfg=trigger("oracle"),
        overrides=overrides("oracle"),
    log:
        PAT.log("oracle"),
    benchmark:
        PAT.benchmark("oracle")
    priority: plan_first("oracle")
    threads: 1
    resources:
        **job_resources("oracle"),
    wildcard_constraints:
        root=roots("oracle"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("oracle")


rule plan:
    """Plans for desired effects with the network, executed and perceived in the simulator."""
    input:
        plan_inputs,
    output:
        for_report(PAT.planning_files, {
            "search.csv": ("planning_search", "Planning", "Search statistics"),
            "episodes.csv": ("planning_episodes", "Planning", "Closed-loop episodes"),
            paths.CLOSED_LOOP: ("planning_closed_loop", "Planning", "Closed-loop success"),
        }),
        report(PAT.planning_report, caption="../report/planning_report.rst", category="Planning",
               subcategory="planning.md"),
    params:
        cfg=trigger("plan"),
        overrides=overrides("plan"),
    log:
        PAT.log("plan"),
    benchmark:
        PAT.benchmark("plan")
    priority: plan_first("plan")
    threads: 1
    resources:
        **job_resources("plan"),
    wildcard_constraints:
        root=roots("plan"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("plan")
