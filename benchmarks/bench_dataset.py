"""An imported dataset end to end on one core: import, 5-fold cross-validation (three network
structures and three baselines per fold), summary with its MLflow run, through Snakemake with -j1.

    .venv/bin/python benchmarks/bench_dataset.py [small|large ...]

small: the iCub hand-posture shape (tests/synthetic_datasets.py) with 250 trials, one row each
(views averaged); large: its 245 trials with every view of the hand (12-15) and of the object
kept as rows, as ``dataset.descriptors.*.views=rows`` does on the real set, about 44,000 rows.
Targets (issue 11): 250 trials in at most 60 s, 40,000 rows in at most 5 min. Prints the wall time and,
per rule, the jobs' summed wall seconds, the longest job's, their CPU seconds and peak memory (Snakemake's
benchmark files).
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from synthetic_datasets import write_icub  # noqa: E402

CASES = {
    "small": {"trials": 250, "overrides": []},
    "large": {"trials": 245, "overrides": ["dataset.descriptors.hand.views=rows", "dataset.descriptors.object.views=rows"]},
}


def run(case: str) -> None:
    spec = CASES[case]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        data = write_icub(work / "data", n_trials=spec["trials"])
        overrides = ",".join(f'"{o}"' for o in [f"dataset.dir={data}", *spec["overrides"]])
        env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{work / 'mlflow.db'}", "MPLBACKEND": "Agg"}
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "workflow" / "Snakefile"),
                               "--directory", str(work), "-j1", "--config", "dataset=icub_hand_posture",
                               f"overrides=[{overrides}]"], env=env, capture_output=True, text=True)
        wall = time.perf_counter() - start
        if done.returncode:
            sys.exit(done.stderr[-3000:])
        # the large case's overrides make a variant: its folder is below variants/
        out = next((work / "results" / "icub_hand_posture").rglob("cv_report.md")).parent
        rows = len(pd.read_parquet(out / "trials.parquet", columns=["trial"]))
        jobs = []
        for path in (out / "benchmarks").rglob("*.tsv"):
            rule = path.relative_to(out / "benchmarks").parts[0].removesuffix(".tsv")
            jobs.append(pd.read_csv(path, sep="\t").assign(rule=rule))
        table = pd.concat(jobs).groupby("rule").agg(jobs=("s", "size"), job_s=("s", "sum"), longest_s=("s", "max"),
                                                    cpu_s=("cpu_time", "sum"), max_rss_mb=("max_rss", "max"))
        print(f"{case}: {spec['trials']} trials, {rows} rows: {wall:.1f} s wall with -j1 (Snakemake's own start "
              f"included)")
        print(table.round(1).to_string())


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cases", nargs="*", choices=list(CASES), default=list(CASES), metavar="small|large")
    for case in parser.parse_args().cases:
        run(case)
