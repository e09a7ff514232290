"""Planning speed on a learned sweep point: search time and nodes per plan, per search and
threshold (the closed loop's time is the plan job's: ``benchmarks/bench_pipeline.py``).

    python benchmarks/bench_plan.py experiment=smoke [hydra overrides ...]

Needs the learning outputs of the experiment (effects, svm, the plan.* sweep point).
"""

from __future__ import annotations

import sys
import time

import numpy as np
import plan_point
from overrides_cli import key_values

from aff.plan.goals import make_goals
from aff.plan.search import NoPlanFound, best_first, exhaustive, most_likely_to_succeed


def _timed_searches(search, starts, goals):
    nodes, found, t0 = [], 0, time.perf_counter()
    for goal in goals:
        for s in starts:
            try:
                plan = search(goal, s)
                nodes.append(plan.expanded)
                found += 1
            except NoPlanFound as err:
                nodes.append(err.expanded)
    dt = time.perf_counter() - t0
    return dt / len(nodes) * 1e3, float(np.mean(nodes)), found / len(nodes)


def main(argv: list[str]) -> None:
    cfg, _, point = plan_point.from_argv(argv, default_experiment="smoke")
    plan = cfg.plan
    models = point.one_step()
    goals = make_goals(plan.goals, plan.distance_m, plan.lift_m, models.layout, plan.visible_min)
    df = models.features
    cols = [f"init_{n}" for n in models.layout.names]
    starts = df.loc[df["split"] == "test", cols].to_numpy(dtype=np.float64)[:30]
    net = models.network_model

    t0 = time.perf_counter()
    for s in starts:
        net.branches(s[None])
    print(f"one-state expansion (categorise + CPT lookup): {(time.perf_counter() - t0) / len(starts) * 1e3:.3f} ms")
    print(f"depth {plan.depth}, {len(starts)} test states x {len(goals)} goals:")
    for t in plan.thresholds:
        ms, nodes, found = _timed_searches(lambda g, s: best_first(net, g, s, s, plan.depth, t), starts, goals)
        print(f"  best-first threshold {t:<5g} {ms:8.2f} ms/plan  {nodes:7.1f} nodes  plan found {found:.0%}")
    ms, nodes, found = _timed_searches(lambda g, s: exhaustive(net, g, s, s, plan.depth), starts, goals)
    print(f"  exhaustive              {ms:8.2f} ms/plan  {nodes:7.1f} nodes  plan found {found:.0%}")
    ms, nodes, found = _timed_searches(lambda g, s: most_likely_to_succeed(net, g, s, s, plan.depth), starts, goals)
    print(f"  most likely to succeed  {ms:8.2f} ms/plan  {nodes:7.1f} nodes  plan found {found:.0%}")
    ms, nodes, found = _timed_searches(lambda g, s: best_first(models.svm_model, g, s, s, plan.depth, 0.0),
                                       starts, goals)
    print(f"  svm one-step model      {ms:8.2f} ms/plan  {nodes:7.1f} nodes  plan found {found:.0%}")


if __name__ == "__main__":
    main(key_values(sys.argv[1:], __doc__))
