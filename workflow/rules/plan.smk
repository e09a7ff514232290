rule plan:
    """Plans for desired effects with the network, executed and perceived in the simulator."""
    input:
        plan_inputs,
    output:
        PAT.planning_files,
        PAT.planning_report,
    params:
        cfg=trigger("plan"),
        overrides=overrides("plan"),
    log:
        PAT.log("plan"),
    benchmark:
        PAT.benchmark("plan")
    threads: 1
    resources:
        mem_mb=MEM_MB["plan"],
    wildcard_constraints:
        root=roots("plan"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("plan")
