"""Choose the one-step model and ``plan.memory_radius_m`` on scenes the closed loop never meets.

    python benchmarks/select_plan_model.py experiment=paper [scenes_seed=1] [radii=0.02,0.03,0.05,0.08]

The closed loop's scenes derive from ``seed`` (``aff.plan.scenes``); these derive from
``scenes_seed`` instead, with the same number per goal, so a choice made here is not tuned to
the scenes the report shows. Runs the network policy with ``conditioned`` and with ``episodic``
at every radius, and the fixed policy, on the same scenes; prints the success rate per goal.
"""

from __future__ import annotations

import sys
import time

import pandas as pd

from aff.config import compose, validate
from aff.data.shards import ACTIONS
from aff.paths import ExperimentPaths
from aff.plan.closed_loop import PlanningWorld, run_episode
from aff.plan.goals import make_goals
from aff.plan.learned import load_point
from aff.plan.oracle import fixed_action
from aff.plan.scenes import episode_scenes
from aff.plan.search import planner


def main(argv: list[str]) -> None:
    options = dict(a.split("=", 1) for a in argv if a.split("=", 1)[0] in ("experiment", "scenes_seed", "radii"))
    overrides = [a for a in argv if "=" in a and a.split("=", 1)[0] not in options]
    cfg = validate(compose(options.get("experiment", "paper"), overrides))
    scenes_seed = int(options.get("scenes_seed", 1))
    if scenes_seed == int(cfg.seed):
        raise SystemExit(f"scenes_seed={scenes_seed} is the closed loop's own seed; choose another")
    radii = [float(r) for r in options.get("radii", "0.02,0.03,0.05,0.08").split(",")]
    plan, exp = cfg.plan, ExperimentPaths.from_config(cfg)
    point = load_point(exp, plan.object_k, plan.bottleneck, cfg.cluster.space, cfg.inputs)
    models = {"conditioned": point.one_step("conditioned", plan.min_branch_count, plan.visible_min)}
    for r in radii:
        models[f"episodic r={r:g}"] = point.one_step("episodic", plan.min_branch_count, plan.visible_min, r)
    goals = make_goals(plan.goals, plan.distance_m, plan.lift_m, models["conditioned"].layout, plan.visible_min)
    search = planner("conditioned", plan.threshold)
    rows, t0 = [], time.perf_counter()
    with PlanningWorld(cfg) as world:
        for spec in episode_scenes(scenes_seed, len(goals), plan.episodes, cfg.sim.objects):
            goal = goals[spec.goal_index]
            for name, m in models.items():
                perceive, _ = world.start(spec)
                result = run_episode(world.scene, perceive, goal, "network", m.network_model, m.network_model,
                                     plan.depth, search, plan.replan, ACTIONS)
                rows.append(dict(goal=str(goal), policy=f"network/{name}", outcome=result.outcome,
                                 success=result.success))
            perceive, _ = world.start(spec)
            result = run_episode(world.scene, perceive, goal, "fixed", None, None, plan.depth, None, False, ACTIONS,
                                 fixed=lambda origin: fixed_action(goal, origin, cfg.sim.table))
            rows.append(dict(goal=str(goal), policy="fixed", outcome=result.outcome, success=result.success))
    table = pd.DataFrame(rows)
    table = table[table["outcome"] != "unseen"]
    rates = table.pivot_table(index="policy", columns="goal", values="success", aggfunc="mean", sort=False)
    print(f"scenes_seed={scenes_seed}: {plan.episodes} scenes per goal, {time.perf_counter() - t0:.0f} s")
    print(rates.round(2).to_string())


if __name__ == "__main__":
    main(sys.argv[1:])
