"""Which one-step model plans best: each improvement of the ``conditioned`` model (one of
``plan.models``) on its own, in the closed loop at the experiment's scale, against the oracle stage's bounds.

    python benchmarks/bench_plan_models.py experiment=paper [plan.episodes=50 ...]

Needs the learning outputs of the run (the experiment with the overrides given: a variant reads
its own folders) and its ``planning/oracle.csv`` (``snakemake results/<exp>/planning/oracle.csv``,
or the variant's). Runs the network and SVM policies on the closed loop's
scenes with, cumulatively:

- ``paper``: the category's mean effect, re-categorised, most probable branch sequence ([29]);
- ``paper, most likely``: the same model, the action sequence most likely to succeed;
- ``conditioned, most probable``: per (object category, action, effect) mean effects, the
  category kept along the path, the seen table's edge, most probable branch sequence;
- ``conditioned, table's edge``: the conditioned planner, but a fall predicted at the
  perception workspace's edge instead of where objects were seen;
- ``conditioned``: that model and the sequence most likely to succeed (``plan.models``' own).

Prints the success rate per goal, with the fixed policy and the oracle from ``oracle.csv``.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import pandas as pd
import plan_point
from overrides_cli import key_values

from aff.plan.closed_loop import PlanningWorld, run_episode
from aff.plan.goals import make_goals
from aff.plan.scenes import episode_scenes
from aff.plan.search import PlanningPolicy, best_first, most_likely_to_succeed


def main(argv: list[str]) -> None:
    # the run's own paths: a variant's oracle.csv holds its own scenes (plan.episodes, plan.goals)
    cfg, exp, point = plan_point.from_argv(argv)
    plan = cfg.plan
    models = {name: point.one_step(name, plan) for name in ("paper", "conditioned")}

    def most_probable(m, goal, origin, start, depth):
        return best_first(m, goal, origin, start, depth, plan.threshold)

    ws = cfg.perception.workspace
    table = {k: float(ws[k]) for k in ("x_min", "x_max", "y_min", "y_max")}
    c = models["conditioned"]
    models["table's edge"] = replace(c, network_model=replace(c.network_model, extent=table),
                                     svm_model=replace(c.svm_model, extent=table))
    variants = {"paper": ("paper", most_probable), "paper, most likely": ("paper", most_likely_to_succeed),
                "conditioned, most probable": ("conditioned", most_probable),
                "conditioned, table's edge": ("table's edge", most_likely_to_succeed),
                "conditioned": ("conditioned", most_likely_to_succeed)}
    goals = make_goals(plan.goals, plan.distance_m, plan.lift_m, models["paper"].layout, plan.visible_min)
    rows, t0 = [], time.perf_counter()
    with PlanningWorld(cfg) as world:
        for spec in episode_scenes(cfg.seed, plan.goals, plan.episodes, cfg.sim.objects):
            goal = goals[spec.goal_index]
            for variant, (name, search) in variants.items():
                for kind in ("network", "svm"):
                    m = models[name]
                    perceive, _ = world.start(spec)
                    planning = PlanningPolicy(getattr(m, f"{kind}_model"), m.network_model, search)
                    result = run_episode(world.scene, perceive, goal, kind, plan.depth, plan.replan,
                                         m.network_model.actions, planning, spec.action_rng())
                    if result.outcome != "unseen":
                        rows.append(dict(goal=str(goal), policy=f"{kind}: {variant}", success=result.success))
    oracle = pd.read_csv(exp.oracle)
    oracle = oracle[oracle["outcome"] != "unseen"]
    table = pd.concat([pd.DataFrame(rows), oracle[["goal", "policy", "success"]]])
    rates = table.pivot_table(index="policy", columns="goal", values="success", aggfunc="mean", sort=False)
    print(f"{plan.episodes} scenes per goal, {time.perf_counter() - t0:.0f} s")
    print(rates.round(2).to_string())


if __name__ == "__main__":
    main(key_values(sys.argv[1:], __doc__))
