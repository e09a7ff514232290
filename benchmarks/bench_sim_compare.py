"""Old simulator against new, in the same run: interactions per CPU second and the ratio.

The machine's cores are shared, so absolute figures drift by tens of percent from one
minute to the next; the two simulators therefore run alternately, each round in fresh
subprocesses (``benchmarks/bench_sim.py --json`` with one commit's ``src`` first on
``PYTHONPATH``), the order swapped every round, and the ratio is taken per round. Make
the old commit's tree with ``git worktree add /tmp/sim-old d433b25``, then

    .venv/bin/python benchmarks/bench_sim_compare.py /tmp/sim-old [n_interactions] [rounds]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PHASES = ("physics", "camera", "writing")


def run(src: Path, n: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_sim.py"), str(n), "--json"],
                         env=env, capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(old_tree: Path, n: int, rounds: int) -> None:
    trees = {"old": old_tree / "src", "new": ROOT / "src"}
    if not (trees["old"] / "aff" / "sim").is_dir():
        raise SystemExit(f"{old_tree}: no src/aff/sim there (make it with git worktree add {old_tree} d433b25)")
    results: dict[str, list[dict]] = {"old": [], "new": []}
    for r in range(rounds):
        for name in (("old", "new") if r % 2 == 0 else ("new", "old")):
            res = run(trees[name], n)
            results[name].append(res)
            print(f"round {r + 1} {name}: {n / res['cpu_s']:.1f} interactions per CPU second, "
                  f"{n / res['wall_s']:.1f} per wall second (load {res['load']:.2f})", flush=True)
    print(f"\n{n} interactions per run, {rounds} rounds, medians:")
    print(f"{'':<5}{'per CPU s':>10}{'per wall s':>11}" + "".join(f"{p + ' ms':>13}" for p in PHASES))
    for name, runs in results.items():
        cpu = statistics.median(n / x["cpu_s"] for x in runs)
        wall = statistics.median(n / x["wall_s"] for x in runs)
        phases = "".join(f"{statistics.median(x['ms_per_interaction'][p] for x in runs):>13.1f}" for p in PHASES)
        print(f"{name:<5}{cpu:>10.1f}{wall:>11.1f}{phases}")
    ratios = [o["cpu_s"] / w["cpu_s"] for o, w in zip(results["old"], results["new"])]
    print(f"speed-up new/old per CPU second: median {statistics.median(ratios):.2f} "
          f"(rounds: {', '.join(f'{x:.2f}' for x in ratios)})")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old_tree", type=Path, help="a worktree of the older commit")
    parser.add_argument("n_interactions", type=int, nargs="?", default=300)
    parser.add_argument("rounds", type=int, nargs="?", default=3)
    args = parser.parse_args()
    main(args.old_tree, args.n_interactions, args.rounds)
