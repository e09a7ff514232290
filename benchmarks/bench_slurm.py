"""An experiment through the SLURM profile against ``-j2`` on the same machine: wall times, their
ratio, and where each SLURM job's time beyond its own run goes.

Needs a SLURM controller that answers (``bash tools/slurm-cluster.sh start``: one node with
this machine's cores); both runs start from an empty folder and log to their own SQLite store:

    .venv/bin/python benchmarks/bench_slurm.py smoke            # 26 jobs; both runs took 8 min here
    .venv/bin/python benchmarks/bench_slurm.py paper            # the paper experiment, both runs
    .venv/bin/python benchmarks/bench_slurm.py smoke --scratch /tmp/bench-slurm --keep

Per SLURM job (a group job of the profile's ``groups`` runs several rules, in order), from the
Snakemake log (submission, "Finished jobid"), the job's SLURM log (when its inner Snakemake
started and when it started the first command) and the benchmark files (the commands' own
seconds), all to the second:

- queued: submission until SLURM started the job (waiting for a free core, and sbatch);
- start-up: the job's own Snakemake (the jobstep executor and its srun) parsing the workflow
  until the first command starts;
- detection: the last command's end until the main Snakemake saw the job finished (status
  polling; in a group job, also the later members' own start-up under srun).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

import pandas as pd

from aff import preflight

ROOT = Path(__file__).resolve().parents[1]
_STAMP = r"\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]"


def _time(stamp: str) -> datetime:
    return datetime.strptime(" ".join(stamp.split()), "%a %b %d %H:%M:%S %Y")


def snakemake_command(workdir: Path, *args: str, experiment: str, tree: Path = ROOT) -> tuple[list[str], dict]:
    """The command line and environment of a Snakemake run of ``experiment`` in ``workdir``, with
    the Snakefile and ``src`` of ``tree`` (another checkout: ``bench_end_to_end.py``) and the
    folder's own SQLite store."""
    env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{workdir / 'mlflow.db'}",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(tree / "src"), os.environ.get("PYTHONPATH")])),
           # the jobs' commands call `python`: this interpreter's, whatever PATH the caller has
           "PATH": os.pathsep.join(filter(None, [str(Path(sys.executable).parent), os.environ.get("PATH")]))}
    return ([sys.executable, "-m", "snakemake", "-s", str(tree / "workflow" / "Snakefile"), "--directory",
             str(workdir), *args, "--config", f"experiment={experiment}"], env)


def run(workdir: Path, *args: str, experiment: str, tree: Path = ROOT) -> float:
    """Wall seconds of one Snakemake run (``snakemake_command``) in the fresh folder ``workdir``."""
    command, env = snakemake_command(workdir, *args, experiment=experiment, tree=tree)
    start = time.monotonic()
    done = subprocess.run(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - start
    if done.returncode != 0:
        raise SystemExit(f"snakemake {' '.join(args)} failed in {workdir}:\n{done.stderr[-4000:]}")
    return wall


# A job's block in a Snakemake log, on its own or indented below "Group job <name>":
# (stamp, rule, outputs, jobid, benchmark file).
_JOB_BLOCK = re.compile(_STAMP + r"\n *(?:local)?rule (\w+):\n(?: +.*\n)*? +output: (.+)\n(?: +.*\n)*? +jobid: (\d+)\n"
                        r" +benchmark: (\S+)\n")


def slurm_jobs(workdir: Path) -> pd.DataFrame:
    """One row per SLURM job: its rules (a group job runs several, in order), their command
    seconds together, and queued / start-up / detection seconds."""
    log = sorted((workdir / ".snakemake" / "log").glob("*.snakemake.log"))[-1].read_text()
    submitted = re.findall(r"^Job \S+ has been submitted with SLURM jobid (\d+) \(log: (.+)\)\.$", log, re.M)
    finished = {job: _time(stamp) for stamp, job in re.findall(_STAMP + r"\nFinished jobid: (\d+) ", log)}
    planned = {(rule, outputs): (_time(stamp), job, bench)
               for stamp, rule, outputs, job, bench in _JOB_BLOCK.findall(log)}
    rows = []
    for _, slurm_log in submitted:
        text = Path(slurm_log).read_text()
        members = {(rule, outputs) for _, rule, outputs, _, _ in _JOB_BLOCK.findall(text)}
        submit = min(planned[m][0] for m in members)
        began = datetime.strptime(re.search(r"Date: (\S+ \d\d:\d\d:\d\d)", text).group(1), "%Y-%m-%d %H:%M:%S")
        # the job's Snakemake hands each member to one of its own under srun (the jobstep
        # executor); the first of those starts the first command after its parse
        inner = text.split("SNAKEMAKE\n=========")[2]
        command = min(_time(stamp) for stamp in re.findall(_STAMP + r"\n *(?:local)?rule ", inner))
        seconds = sum(float(pd.read_csv(workdir / planned[m][2], sep="\t").iloc[-1]["s"]) for m in members)
        done = max(finished[planned[m][1]] for m in members)
        rows.append({"rules": "+".join(sorted({rule for rule, _ in members})), "command_s": seconds,
                     "queued_s": (began - submit).total_seconds(), "startup_s": (command - began).total_seconds(),
                     "detection_s": (done - command).total_seconds() - seconds})
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("experiment", choices=["smoke", "paper"])
    parser.add_argument("--scratch", type=Path, help="folder for both runs (default: a new one in /tmp)")
    parser.add_argument("--keep", action="store_true", help="keep both runs' folders (a --scratch folder is always kept)")
    args = parser.parse_args()
    try:
        partitions = preflight.check_slurm()
    except preflight.PreflightError as exc:
        raise SystemExit(f"bench_slurm: {exc}") from None
    scratch = args.scratch or Path(tempfile.mkdtemp(prefix="bench-slurm-"))
    local, remote = scratch / "local", scratch / "slurm"
    for folder in (local, remote):
        if folder.exists() and any(folder.iterdir()):
            raise SystemExit(f"bench_slurm: {folder} is not empty; both runs must start from nothing")
        folder.mkdir(parents=True, exist_ok=True)
    print(f"{args.experiment}: -j2 in {local}, then the SLURM profile in {remote} (partitions {partitions})",
          flush=True)
    local_s = run(local, "-j2", experiment=args.experiment)
    print(f"-j2: {local_s:.0f} s wall", flush=True)
    slurm_s = run(remote, "--workflow-profile", str(ROOT / "workflow" / "profiles" / "slurm"),
                  experiment=args.experiment)
    jobs = slurm_jobs(remote)
    print(f"SLURM: {slurm_s:.0f} s wall, {len(jobs)} jobs; ratio SLURM / -j2 = {slurm_s / local_s:.2f}")
    print(f"wall time beyond -j2 per SLURM job: {(slurm_s - local_s) / len(jobs):.1f} s")
    mean = jobs[["command_s", "queued_s", "startup_s", "detection_s"]].mean()
    print("per SLURM job, mean seconds (median): " + ", ".join(
        f"{k.removesuffix('_s')} {mean[k]:.1f} ({jobs[k].median():.0f})" for k in mean.index))
    print(jobs.groupby("rules").agg(jobs=("command_s", "size"), command_s=("command_s", "mean"),
                                   queued_s=("queued_s", "mean"), startup_s=("startup_s", "mean"),
                                   detection_s=("detection_s", "mean")).to_string(float_format=lambda v: f"{v:.1f}"))
    if not args.keep and args.scratch is None:
        shutil.rmtree(scratch)


if __name__ == "__main__":
    main()
