# Structure learning beside the paper's fixed graph: the factored network's nodes once per
# experiment, one job per structure of bn.structures, then their comparison.


rule factor_nodes:
    """The factored network's node table: shape and position categories, the effect's parts."""
    input:
        from_owner("factor_nodes", lambda o: o.paths.features),
    output:
        PAT.nodes,
        PAT.node_states,
    params:
        cfg=trigger("factor_nodes"),
        overrides=overrides("factor_nodes"),
    log:
        PAT.log("factor_nodes"),
    benchmark:
        PAT.benchmark("factor_nodes")
    threads: 1
    resources:
        **job_resources("factor_nodes"),
    wildcard_constraints:
        root=roots("factor_nodes"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("factor_nodes")


rule learn_structure:
    """One structure (bn.structure): its DAG, CPTs, test log-likelihood and accuracies; its MLflow run."""
    input:
        structure_inputs,
    output:
        for_report(PAT.structure_files("{structure}"), STRUCTURE_REPORT, lambda w: {"structure": w.structure}),
    params:
        cfg=trigger(structure_job),
        overrides=overrides(structure_job),
    log:
        PAT.log("learn_structure", "{structure}"),
    benchmark:
        PAT.benchmark("learn_structure", "{structure}")
    wildcard_constraints:
        root=roots(*(paths.structure_stage(name) for name in schema.STRUCTURES)),
        structure="|".join(schema.STRUCTURES),
    threads: 1
    resources:
        **job_resources("learn_structure"),
    conda:
        "../envs/aff.yaml"
    shell:
        # the app fixes Python's hash seed itself (aff.apps.stage_app): pgmpy's hill climbing breaks
        # ties in the order of sets of strings, and the smoke run's graph came out three ways under four seeds
        app("learn_structure", "bn.structure={wildcards.structure}", job="{wildcards.structure}")


rule compare_structures:
    """Every structure of bn.structures beside the fixed graph: structure.md and comparison.csv."""
    input:
        from_owner("compare_structures", lambda o: [o.paths.node_states, *[o.paths.structure_dir(s) / "metrics.json"
                                                                           for s in o.cfg.bn.structures]]),
    output:
        report(PAT.structure_comparison, caption="../report/structure_comparison.rst", category="Structure learning",
               subcategory="Comparison"),
        report(PAT.structure_report, caption="../report/structure_comparison.rst", category="Structure learning",
               subcategory="Comparison"),
    params:
        cfg=trigger("compare_structures"),
        overrides=overrides("compare_structures"),
    log:
        PAT.log("compare_structures"),
    benchmark:
        PAT.benchmark("compare_structures")
    threads: 1
    resources:
        **job_resources("compare_structures"),
    wildcard_constraints:
        root=roots("compare_structures"),
    conda:
        "../envs/aff.yaml"
    shell:
        app("compare_structures")
