"""The whole pipeline, an older tree against this one, in the same run: wall times and their ratio.

Issue 15 asks for the paper experiment end to end against the code it was filed on, as a ratio,
since these machines' speed drifts by tens of percent within an hour. Each run starts from an
empty folder (``snakemake --directory``) with ``-j2``, the tree's own Snakefile and ``src`` (on
``PYTHONPATH``) and its own MLflow store (``bench_slurm.run``), its log in the folder's
``.snakemake/log``; the runs alternate in the order given, by default
old, new, old, so that a drift of the machine over the hour weighs on both trees alike. Make
the old tree with ``git worktree add /tmp/e2e-oldsrc d433b25``, then

    .venv/bin/python benchmarks/bench_end_to_end.py /tmp/e2e-oldsrc [--order old,new,old]
        [--experiment paper] [--scratch /tmp/e2e]

Prints, per run, its start, Snakemake's wall time, the seconds of all jobs and of the simulate
jobs (``bench_pipeline.stage_times``), and the ratio of this tree's mean wall time to the old
tree's; then the ratio of their job times on the stages both trees ran, since this tree runs
stages the issue's code does not (the oracle, structure learning, the gather of features). The
runs' folders stay in ``--scratch`` for ``bench_pipeline.py --directory``.

``--side-by-side`` runs the two trees at once instead, each with ``-j1`` on one of the two
cores, so that the machine's drift falls on both alike at every moment and not only on
average. It measures the ratio of the trees' job time, not the ``-j2`` wall the issue names;
the two differ by how well ``-j2`` packs each tree's jobs (each run's wall over half its job
time, which the sequential runs print too).
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import statistics
import subprocess
import time
from datetime import datetime
from pathlib import Path

from bench_pipeline import last_run_wall_time, stage_times
from bench_slurm import run, snakemake_command

ROOT = Path(__file__).resolve().parents[1]


def empty(folder: Path) -> Path:
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    return folder


def run_pipeline(tree: Path, folder: Path, experiment: str) -> dict:
    """One run of ``tree``'s workflow from the empty ``folder`` with ``-j2`` (``bench_slurm.run``,
    which stops at a failure); its figures (``measured``)."""
    started = datetime.now()
    run(empty(folder), "-j2", experiment=experiment, tree=tree)
    return measured(folder, experiment, started)


def measured(folder: Path, experiment: str, started: datetime) -> dict:
    """A finished run's start, its wall time as Snakemake logged it (as ``bench_pipeline.py``
    reads it) and the seconds of its jobs and of its simulate jobs."""
    stages = stage_times(folder / "results" / experiment / "benchmarks")
    _, wall = last_run_wall_time(folder / ".snakemake" / "log", experiment)
    return {"start": started.strftime("%H:%M:%S"), "wall_s": wall, "stages_s": stages["total_s"],
            "jobs_s": float(stages["total_s"].sum()), "simulate_s": float(stages.loc["simulate", "total_s"])}


def shared_stages(old: dict, new: dict) -> str:
    """The new tree's job time over the old one's on the stages (rules) both trees ran, and the
    stages only one of them ran: the issue's code does not run the stages added since."""
    old_s, new_s = old["stages_s"], new["stages_s"]
    both = old_s.index.intersection(new_s.index)
    only = {tree: ", ".join(sorted(s.index.difference(both))) or "none" for tree, s in (("new", new_s), ("old", old_s))}
    return (f"on the stages both trees ran: jobs {new_s[both].sum() / old_s[both].sum():.3f} "
            f"(only the new tree ran: {only['new']}; only the old: {only['old']})")


def report(i: int, name: str, result: dict, cores: int) -> None:
    print(f"run {i} {name}, from {result['start']}: {result['wall_s']:,.0f} s wall, {result['jobs_s']:,.0f} s of "
          f"jobs (wall / jobs per core {result['wall_s'] * cores / result['jobs_s']:.3f}), simulate "
          f"{result['simulate_s']:,.0f} s", flush=True)


def side_by_side(trees: dict[str, Path], scratch: Path, experiment: str, poll_s: float = 5.0) -> None:
    """Both trees at once, each with ``-j1`` in ``scratch/side-<name>`` (Snakemake's stderr in
    ``side-<name>.stderr``); the ratios of their job times and wall times. When one run fails
    the other is stopped, its jobs with it, and the failure is reported at once."""
    started = datetime.now()
    runs = {}
    try:
        for name, tree in trees.items():
            command, env = snakemake_command(empty(scratch / f"side-{name}"), "-j1", experiment=experiment, tree=tree)
            with open(scratch / f"side-{name}.stderr", "w") as stderr:
                # a session of its own: stopping the run stops its jobs too
                runs[name] = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=stderr,
                                              start_new_session=True)
        while True:
            failed = [name for name, process in runs.items() if process.poll()]  # None: running, 0: done
            if failed:
                error = (scratch / f"side-{failed[0]}.stderr").read_text()[-4000:]
                raise SystemExit(f"the {failed[0]} tree's run failed in {scratch / f'side-{failed[0]}'} "
                                 f"(the other, if still running, is stopped):\n{error}")
            if all(process.returncode == 0 for process in runs.values()):
                break
            time.sleep(poll_s)
    finally:
        for process in runs.values():
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGTERM)
                process.wait()
    results = {name: measured(scratch / f"side-{name}", experiment, started) for name in trees}
    for i, name in enumerate(results, 1):
        report(i, name, results[name], cores=1)
    old, new = results["old"], results["new"]
    print(f"\nnew / old, side by side: jobs {new['jobs_s'] / old['jobs_s']:.3f}, simulate "
          f"{new['simulate_s'] / old['simulate_s']:.3f}, wall {new['wall_s'] / old['wall_s']:.3f}")
    print(f"new / old, side by side, {shared_stages(old, new)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old_tree", type=Path, help="a checkout of the code to compare with (git worktree)")
    design = parser.add_mutually_exclusive_group()
    design.add_argument("--order", default="old,new,old", help="the runs, in order: old and new, comma-separated")
    design.add_argument("--side-by-side", action="store_true",
                        help="run the two trees at once, each with -j1 (in --scratch/side-old and side-new)")
    parser.add_argument("--experiment", default="paper")
    parser.add_argument("--scratch", type=Path, default=Path("/tmp/e2e"))
    args = parser.parse_args()
    trees = {"old": args.old_tree.resolve(), "new": ROOT}
    order = args.order.split(",")
    if not set(order) <= set(trees) or not {"old", "new"} <= set(order):
        raise SystemExit(f"--order {args.order}: expected runs named old and new, each at least once")
    if not (trees["old"] / "workflow" / "Snakefile").is_file() or not (trees["old"] / "src" / "aff").is_dir():
        raise SystemExit(f"{args.old_tree}: no workflow/Snakefile and src/aff there "
                         f"(make it with git worktree add {args.old_tree} d433b25)")
    if args.side_by_side:
        side_by_side(trees, args.scratch, args.experiment)
        return
    runs = []
    for i, name in enumerate(order, 1):
        result = run_pipeline(trees[name], args.scratch / f"{i}-{name}", args.experiment)
        runs.append((name, result))
        report(i, name, result, cores=2)
    mean = {name: statistics.mean(r["wall_s"] for n, r in runs if n == name) for name in trees}
    print(f"\nmean wall: old {mean['old']:,.0f} s ({mean['old'] / 60:.1f} min), new {mean['new']:,.0f} s "
          f"({mean['new'] / 60:.1f} min); ratio new / old {mean['new'] / mean['old']:.3f}")
    stages = {name: {"stages_s": sum(r["stages_s"] for n, r in runs if n == name) / order.count(name)}
              for name in trees}
    print(f"new / old, the runs' mean {shared_stages(stages['old'], stages['new'])}")


if __name__ == "__main__":
    main()
