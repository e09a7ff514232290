"""Wall time and peak memory of a pipeline run and of each rule, from what Snakemake recorded.

Every rule writes a benchmark file (``results/<exp>/benchmarks/<rule>[/<wildcards>].tsv``:
wall seconds and peak memory of each job; a variant with more shards adds its new shards' jobs
to the experiment's own, as it adds the shards); the pipeline's own wall time is read off the
newest Snakemake log of the run (``.snakemake/log/*.snakemake.log``: its first and last
timestamps). Run the pipeline first (``bash tools/run-pipeline.sh``), then

    .venv/bin/python benchmarks/bench_pipeline.py [experiment] [--directory DIR]

(``--directory``: the working directory of a ``snakemake --directory DIR`` run; default
the project.) ``peak_rss_mb`` per rule is what ``MEM_MB`` in workflow/rules/common.smk
declares as each rule's ``mem_mb``.
"""

from __future__ import annotations

import argparse
import re
from datetime import datetime
from pathlib import Path

import pandas as pd

from aff.paths import ExperimentPaths

ROOT = Path(__file__).resolve().parents[1]
_STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]", re.M)


def stage_times(bench_dir: Path) -> pd.DataFrame:
    rows = []
    for tsv in sorted(bench_dir.rglob("*.tsv")):
        stage = tsv.relative_to(bench_dir).parts[0].removesuffix(".tsv")
        job = pd.read_csv(tsv, sep="\t").iloc[-1]
        rows.append({"stage": stage, "s": float(job["s"]), "max_rss_mb": float(job["max_rss"])})
    if not rows:
        raise SystemExit(f"no benchmark files under {bench_dir}: run the pipeline first")
    jobs = pd.DataFrame(rows)
    return (jobs.groupby("stage", sort=False)
            .agg(jobs=("s", "size"), total_s=("s", "sum"), longest_s=("s", "max"), peak_rss_mb=("max_rss_mb", "max"))
            .sort_values("total_s", ascending=False))


def last_run_wall_time(log_dir: Path, experiment: str) -> tuple[Path, float] | None:
    """Wall seconds of the newest Snakemake run of ``experiment`` that did some work."""
    for log in sorted(log_dir.glob("*.snakemake.log"), reverse=True):
        text = log.read_text(errors="replace")
        stamps = _STAMP.findall(text)
        if f"results/{experiment}/" in text and len(stamps) >= 2:
            first, last = (datetime.strptime(" ".join(s.split()), "%a %b %d %H:%M:%S %Y") for s in (stamps[0], stamps[-1]))
            return log, (last - first).total_seconds()
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("experiment", nargs="?", default="paper")
    parser.add_argument("--directory", type=Path, default=ROOT)
    args = parser.parse_args()
    experiment, workdir = args.experiment, args.directory
    table = stage_times(ExperimentPaths(workdir / "results" / experiment).benchmarks_dir)
    print(f"experiment {experiment}: per rule, wall seconds and peak RSS of its jobs (2 jobs run at once under -j2)")
    print(table.to_string(float_format=lambda v: f"{v:,.1f}"))
    print(f"sum of all jobs: {table['total_s'].sum():,.0f} s")
    run = last_run_wall_time(workdir / ".snakemake" / "log", experiment)
    if run:
        print(f"newest run ({run[0].name}): {run[1] / 60:.1f} min wall")


if __name__ == "__main__":
    main()
