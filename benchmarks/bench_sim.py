"""Simulator throughput: interactions/s per core, split into physics, camera, writing;
bytes per interaction on disk; peak memory of the process. Other jobs share the cores,
so it prints the load average and the process's CPU time too: interactions per CPU second
is the per-core figure that does not depend on the load.

    .venv/bin/python benchmarks/bench_sim.py [n_interactions] [--json]

``--json`` prints one JSON line instead (benchmarks/bench_sim_compare.py reads it). The
script uses only the simulator's stable API, so it measures any commit's simulator run
with that commit's ``src`` first on ``PYTHONPATH``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import tempfile
import time
from pathlib import Path

from aff.config import compose
from aff.sim.dataset import ShardTimings, simulate_shard


def main(n: int, as_json: bool = False) -> None:
    cfg = compose("smoke", [f"sim.interactions_per_shard={n}"])
    timings = ShardTimings()
    with tempfile.TemporaryDirectory() as tmp:
        load = os.getloadavg()[0]
        t0, c0 = time.perf_counter(), time.process_time()
        path = simulate_shard(cfg, 0, Path(tmp), timings)
        total, cpu = time.perf_counter() - t0, time.process_time() - c0
        size = path.stat().st_size
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    per = {k: getattr(timings, k) / n * 1e3 for k in ("physics", "camera", "writing")}
    if as_json:
        print(json.dumps({"n": n, "wall_s": total, "cpu_s": cpu, "load": load, "bytes": size,
                          "peak_mb": peak_mb, "ms_per_interaction": per}))
        return
    print(f"interactions: {n}, wall {total:.1f} s (incl. world set-up), cpu-bound single process")
    print(f"load average (1 min) at start: {load:.2f} on {os.cpu_count()} cores")
    print(f"interactions/s: {n / total:.1f} wall, {n / cpu:.1f} per CPU second")
    print("ms per interaction: " + ", ".join(f"{k} {v:.1f}" for k, v in per.items()))
    print(f"bytes per interaction: {size / n:,.0f}  ->  {size / n * 1000 / 1e6:.1f} MB per 1000, "
          f"{size / n * 42000 / 1e9:.2f} GB at paper scale (42,000)")
    print(f"peak memory (max RSS): {peak_mb:.0f} MB")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("n_interactions", type=int, nargs="?", default=200)
    parser.add_argument("--json", action="store_true", help="one JSON line instead of the figures")
    args = parser.parse_args()
    main(args.n_interactions, as_json=args.json)
