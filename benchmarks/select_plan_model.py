"""Compare one-step models on scenes the closed loop never meets, to choose among them honestly.

    python benchmarks/select_plan_model.py experiment=paper [scenes_seed=1] [oracle=true] [episodes=<file.csv>] [plan.models=[...] ...]

The closed loop's scenes derive from ``seed`` (``aff.plan.scenes``); these derive from
``scenes_seed`` instead, as many per goal, so a choice made here is not tuned to the scenes the
report shows. Runs the network and SVM policies with each of ``plan.models`` (each with its
own search, ``aff.plan.search.planner``) and the fixed policy on the same scenes, and prints
the success rate per goal. ``oracle=true`` also runs the oracle on them (``aff.plan.oracle``,
about as long again): what is achievable there, so that a goal on which no model can gain is
not read as evidence against one. ``episodes=<file.csv>`` also writes one row per scene and
policy, in the columns of the closed loop's ``episodes.csv`` (``episode_row``), to see which
scenes a choice turns on.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pandas as pd
from overrides_cli import key_values

from aff.config import compose, validate
from aff.data.atomic import write_text
from aff.paths import ExperimentPaths
from aff.plan.actions import repertoire
from aff.plan.closed_loop import PLANNERS, PlanningWorld, SharedScene, episode_row, policy_name, run_episode
from aff.plan.goals import make_goals
from aff.plan.learned import load_plan_point
from aff.plan.oracle import fixed_action, oracle_search
from aff.plan.scenes import episode_scenes
from aff.plan.search import PlanningPolicy, planner

OPTIONS = ("experiment", "scenes_seed", "oracle", "episodes")  # the script's own; the rest are config overrides


def main(argv: list[str]) -> None:
    options = dict(a.split("=", 1) for a in argv if a.split("=", 1)[0] in OPTIONS)
    overrides = [a for a in argv if "=" in a and a.split("=", 1)[0] not in options]
    cfg = validate(compose(options.get("experiment", "paper"), overrides))
    scenes_seed = int(options.get("scenes_seed", 1))
    with_oracle = options.get("oracle", "false").lower() in ("true", "1", "yes")
    if scenes_seed == int(cfg.seed):
        raise SystemExit(f"scenes_seed={scenes_seed} is the closed loop's own seed; choose another")
    plan, exp = cfg.plan, ExperimentPaths.from_config(cfg)
    point = load_plan_point(exp, cfg)
    policies = {}
    for name in plan.models:
        m = point.one_step(name, plan)
        for kind in PLANNERS:
            policies[policy_name(kind, name)] = PlanningPolicy(getattr(m, f"{kind}_model"), m.network_model,
                                                               planner(name, plan.threshold, plan.discount))
    goals = make_goals(plan.goals, plan.distance_m, plan.lift_m, m.layout, plan.visible_min)
    actions, rows, t0 = repertoire(cfg.sim.actions), [], time.perf_counter()
    with PlanningWorld(cfg) as world:
        for spec in episode_scenes(scenes_seed, plan.goals, plan.episodes, cfg.sim.objects):
            goal = goals[spec.goal_index]
            with SharedScene(world.scene, *world.start(spec)) as scene:
                start_pose = scene.object_pose()
                for policy, planning in policies.items():
                    scene.rewind()
                    result = run_episode(scene, scene.perceive, goal, policy, plan.depth, plan.replan, actions,
                                         planning)
                    rows.append(episode_row(goal, spec, policy, result, start_pose))
                scene.rewind()
                result = run_episode(scene, scene.perceive, goal, "fixed", plan.depth, False, actions,
                                     fixed=lambda origin: fixed_action(goal, origin, cfg.sim.table, actions))
                rows.append(episode_row(goal, spec, "fixed", result, start_pose))
            if with_oracle:
                result, _ = oracle_search(world.scene, *world.start(spec), goal, actions, plan.depth)
                rows.append(episode_row(goal, spec, "oracle", result, start_pose))
    table = pd.DataFrame(rows)
    table = table[table["outcome"] != "unseen"]
    if "episodes" in options:
        write_text(table.to_csv(index=False), Path(options["episodes"]))
    rates = table.pivot_table(index="policy", columns="goal", values="success", aggfunc="mean", sort=False)
    print(f"scenes_seed={scenes_seed}: {plan.episodes} scenes per goal, {time.perf_counter() - t0:.0f} s")
    print(rates.round(2).to_string())


if __name__ == "__main__":
    main(key_values(sys.argv[1:], __doc__))
