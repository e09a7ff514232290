"""Wall time of a study (or one variant at one point) on data that is already there.

Issue 9's speed goals are measured with this, at paper scale, after the paper run
(``bash tools/run-pipeline.sh``) has left its shards and features:

    .venv/bin/python benchmarks/bench_study.py paper pca       # one variant at one point
    .venv/bin/python benchmarks/bench_study.py paper default   # the default study

It runs ``snakemake -j2 --config experiment=<exp> study=<study>`` in the project (or
``--directory DIR``), prints the wall time and the job time per rule of that run (from
the jobs' benchmark files, so only jobs this run executed count).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]


def jobs_since(results: Path, start: float) -> pd.DataFrame:
    """Per rule: jobs and job seconds of the benchmark files written after ``start``."""
    rows = []
    for tsv in results.rglob("benchmarks/**/*.tsv"):
        if tsv.stat().st_mtime >= start:
            bench_dir = next(p for p in tsv.parents if p.name == "benchmarks")
            rule = tsv.relative_to(bench_dir).parts[0].removesuffix(".tsv")
            rows.append({"rule": rule, "s": float(pd.read_csv(tsv, sep="\t").iloc[-1]["s"])})
    if not rows:
        return pd.DataFrame(columns=["jobs", "job_s"])
    jobs = pd.DataFrame(rows)
    return jobs.groupby("rule").agg(jobs=("s", "size"), job_s=("s", "sum")).sort_values("job_s", ascending=False)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("experiment")
    parser.add_argument("study")
    parser.add_argument("--directory", type=Path, default=ROOT)
    args = parser.parse_args()
    start = time.time()
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "workflow" / "Snakefile"), "--directory",
           str(args.directory), "-j2", "--config", f"experiment={args.experiment}", f"study={args.study}"]
    done = subprocess.run(cmd)
    wall = time.time() - start
    if done.returncode != 0:
        raise SystemExit(f"the study failed (exit {done.returncode}): see Snakemake's output above")
    print(f"study {args.study} on {args.experiment}: {wall / 60:.1f} min wall with -j2")
    print(jobs_since(args.directory / "results", start).to_string(float_format=lambda v: f"{v:,.1f}"))


if __name__ == "__main__":
    main()
