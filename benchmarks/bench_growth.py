"""How each stage's cost grows with the data: job-seconds per stage at several data sizes.

Reads Snakemake's benchmark files (``s``: wall seconds, ``cpu_time``: CPU seconds of the
job's processes) of runs of one experiment that differ only in ``sim.n_shards`` (more
shards = more simulation seeds; shard i is the same at every size), found through the path
registry and ``aff.variants`` (each size is a variant of the experiment, and a stage it does
not change, such as ``track_init``, is the experiment's own; so are the shards and their
features, which every size shares: each size counts its own shards' jobs). Run the pipeline at each size
first, through ``benchmarks/snakemake_sampled.py`` (Snakemake's own sampling misses up to the
last 30 s of a longer job's CPU time), then e.g.

    python benchmarks/bench_growth.py --shards 42 84 168 -- paths.results=results/growth \\
        'sweep.object_k=[7]' 'sweep.bottleneck=[3]'

(the overrides after ``--`` are those of the runs, less ``sim.n_shards``). Per stage it
prints the measured jobs, CPU and wall seconds per job at each size, the growth exponent of
the CPU seconds per job (log of the ratio of the largest to the smallest size over the log of
their size ratio: 1 linear, 0 constant), the jobs a full run has (the experiment's own sweep
and structures, which the runs' overrides may restrict), and a linear fit of CPU seconds per job
through the sizes, extrapolated to ``--at`` times the smallest size: per job (what no number
of cores shortens) and for the stage at the full sweep. A per-shard stage's jobs, and a stage
whose fit falls with the data (a cost that does not grow, under the runs' noise), are
extrapolated at their mean.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pandas as pd

import aff.config
from aff import variants
from aff.paths import ExperimentPaths

ROOT = Path(__file__).resolve().parents[1]


# each rule once (a structure's stage is a job of learn_structure), with its jobs' benchmark files
RULES = tuple(dict.fromkeys(aff.config.rule_of(stage) for stage in aff.config.STAGES))
PER_SHARD = ("simulate", "featurize")  # one job per shard: more jobs at more data, each the same size


def full_jobs(cfg, stage: str) -> int:
    """The jobs ``stage`` has in a full run of ``cfg`` (its rule's wildcards: shards, the sweep
    grid, bottlenecks, structures)."""
    grid = len(cfg.sweep.object_k) * len(cfg.sweep.bottleneck)
    return {"simulate": cfg.sim.n_shards, "featurize": cfg.sim.n_shards, "learn_autoencoder": len(cfg.sweep.bottleneck),
            "learn_point": grid, "evaluate_point": grid, "learn_structure": len(cfg.bn.structures)}.get(stage, 1)


def stage_jobs(experiment: str, overrides: list[str]) -> pd.DataFrame:
    """One row per benchmarked job of the run: stage, wall and CPU seconds."""
    exp = ExperimentPaths.of_run(variants.resolve(experiment, overrides))
    n_shards = aff.config.composed(experiment, tuple(overrides)).sim.n_shards
    rows = []
    for stage in RULES:
        if stage in PER_SHARD:  # the shards' folder holds those of every size: this size's own
            files = [p for p in (exp.benchmark(stage, i) for i in range(n_shards)) if p.is_file()]
        else:
            bench = exp.benchmark(stage)
            files = [bench] if bench.is_file() else sorted(bench.with_suffix("").rglob("*.tsv"))
        for tsv in files:
            job = pd.read_csv(tsv, sep="\t").iloc[-1]
            rows.append({"stage": stage, "s": float(job["s"]), "cpu_s": float(job["cpu_time"])})
    return pd.DataFrame(rows, columns=["stage", "s", "cpu_s"])


def growth_table(experiment: str, overrides: list[str], shards: list[int], at: float) -> pd.DataFrame:
    full_cfg = aff.config.composed(experiment, tuple(o for o in overrides if o.split("=")[0].startswith("paths.")))
    per_size = {}
    for n in shards:
        jobs = stage_jobs(experiment, [*overrides, f"sim.n_shards={n}"])
        if jobs.empty:
            raise SystemExit(f"no benchmark files for sim.n_shards={n} with {overrides}: run the pipeline first")
        per_size[n] = jobs.groupby("stage").agg(jobs=("s", "size"), s=("s", "mean"), cpu_s=("cpu_s", "mean"))
    rows, missing = [], []
    for stage in RULES:
        sizes = [n for n in shards if stage in per_size[n].index]  # a stage whose outputs were linked in is not
        if len(sizes) < 2:
            missing += [stage] if sizes else []
            continue
        x = np.array(sizes, dtype=float) / shards[0]
        cpu = np.array([per_size[n].loc[stage, "cpu_s"] for n in sizes])
        row = {"stage": stage}
        for n in shards:
            t = per_size[n].loc[stage] if n in sizes else {"jobs": 0, "cpu_s": np.nan, "s": np.nan}
            row[f"jobs@{n / shards[0]:g}x"] = int(t["jobs"])
            row[f"cpu/job@{n / shards[0]:g}x"] = t["cpu_s"]
            row[f"wall/job@{n / shards[0]:g}x"] = t["s"]
        row["exponent"] = math.log(cpu[-1] / cpu[0]) / math.log(x[-1] / x[0])
        slope, intercept = np.polyfit(x, cpu, 1)
        # a per-shard stage has more jobs at more data, each the same size; any other stage the
        # full sweep's jobs, each growing as fitted
        per_shard = stage in PER_SHARD
        row["jobs(full)@1x"] = full_jobs(full_cfg, stage)
        # a fit that falls with the data is the runs' noise on a cost that does not grow: its mean
        row[f"cpu/job@{at:g}x"] = float(np.mean(cpu)) if per_shard or slope <= 0 else intercept + slope * at
        row[f"stage cpu@{at:g}x"] = row[f"cpu/job@{at:g}x"] * full_jobs(full_cfg, stage) * (at if per_shard else 1)
        rows.append(row)
    if missing:
        print(f"left out, benchmarked at one size only: {missing}")
    if not rows:
        raise SystemExit(f"no stage was benchmarked at every size {shards}")
    return pd.DataFrame(rows).set_index("stage")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--experiment", default="paper")
    parser.add_argument("--shards", type=int, nargs="+", required=True, help="sim.n_shards of each run, smallest first")
    parser.add_argument("--at", type=float, default=10.0, help="extrapolate to this many times the smallest size")
    parser.add_argument("overrides", nargs="*", help="the runs' Hydra overrides, less sim.n_shards")
    args = parser.parse_args()
    if len(args.shards) < 2 or sorted(set(args.shards)) != args.shards:
        parser.error(f"--shards {args.shards}: expected at least two sizes, smallest first")
    table = growth_table(args.experiment, args.overrides, args.shards, args.at)
    print(f"experiment {args.experiment}, sim.n_shards {args.shards}, overrides {args.overrides}")
    print("CPU and wall seconds per job (mean over the stage's jobs); CPU time is what to compare on a shared machine")
    print(table.to_string(float_format=lambda v: f"{v:,.1f}"))
    at = f"{args.at:g}x"
    print(f"all stages at the full sweep, {at}: {table[f'stage cpu@{at}'].sum():,.0f} CPU s; "
          f"longest single job: {table[f'cpu/job@{at}'].idxmax()} ({table[f'cpu/job@{at}'].max():,.0f} CPU s)")


if __name__ == "__main__":
    main()
