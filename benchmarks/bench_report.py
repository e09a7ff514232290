"""Wall time of ``snakemake --report`` (README: the HTML report) on a finished run.

    .venv/bin/python benchmarks/bench_report.py paper    # results/paper/report.html

Runs ``snakemake --report results/<exp>/report.html --config experiment=<exp>`` in the
project (or ``--directory DIR``) on one core, then prints the wall time, how many files
the report embeds and its size. The run's outputs must be there: the report reads them
and Snakemake's metadata, and runs no job.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiment")
    parser.add_argument("--directory", type=Path, default=ROOT)
    args = parser.parse_args()
    html = Path("results") / args.experiment / "report.html"
    # one core, as the README's figure is measured: BLAS and OpenMP threads too
    env = {**os.environ, **{v: "1" for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}}
    command = ["taskset", "-c", "0", sys.executable, "-m", "snakemake", "-s", str(ROOT / "workflow" / "Snakefile"),
               "--directory", str(args.directory), "--report", str(html), "--config", f"experiment={args.experiment}"]
    start = time.monotonic()
    done = subprocess.run(command, env=env, capture_output=True, text=True)
    wall = time.monotonic() - start
    if done.returncode != 0:
        sys.exit(f"snakemake --report failed ({done.returncode}):\n{done.stderr[-3000:]}")
    embedded = len(re.findall(r"^Adding ", done.stderr, flags=re.MULTILINE))
    size = (args.directory / html).stat().st_size / 1e6
    print(f"{args.directory / html}: {wall:.1f} s wall on one core, {embedded} files embedded, {size:.1f} MB")


if __name__ == "__main__":
    main()
