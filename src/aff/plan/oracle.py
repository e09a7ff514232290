"""What the closed loop's scenes allow, whatever plans: the oracle and the fixed policy.

The oracle is an upper bound of the simulator, not a policy: it knows the future. For each
closed-loop scene (``aff.plan.scenes``) it tries every action sequence of at most
``plan.depth`` actions, level by level and in action order, and stops at the first that
reaches the goal, judged on the perceived features like every policy. Extensions of a
prefix that has lost the object from view (any goal but ``gone``) are skipped, since a
policy's episode ends there too. Each branch continues from a snapshot of the world and of
the camera-noise generator, which is bit-identical to replaying its prefix from the seeds
(tests/test_sim_sequences.py); so every policy's episode is one of the oracle's branches, and
no policy can succeed where the oracle fails (``aff.plan.report`` checks). That needs the same
physics in the oracle and the closed loop: both run in a ``PlanningWorld``, whose
``Scene(branching=True)`` has a parked arm that never sleeps (the dataset's does, which changes
outcomes by solver noise only).

The fixed policy repeats the action that matches the goal (``fixed_action``). Both act only
with the robot's actions, ``sim.actions``, as the learned policies do. Neither depends on the
learned models, so the ``oracle`` stage runs once per scene set and the plan stage reads its
``oracle.csv``.
"""

from __future__ import annotations

import sys
from typing import Callable, Mapping

import numpy as np
import pandas as pd
from tqdm import tqdm

from aff.data.atomic import write_text
from aff.data.features import VISIBILITY_FEATURE, feature_names
from aff.paths import ExperimentPaths
from aff.plan.actions import MATCHING_ACTION, repertoire
from aff.plan.closed_loop import EpisodeResult, PlanningWorld, episode_row, run_episode
from aff.plan.goals import FeatureLayout, Goal, make_goals
from aff.plan.scenes import episode_scenes


def fixed_action(goal: Goal, origin: np.ndarray, table: Mapping, actions: tuple[str, ...]) -> str:
    """The action that matches the goal; for ``gone``, of the pushes in ``actions``, the one
    towards the table edge nearest the object's perceived centre (there is no push towards
    the robot). The configuration makes sure ``actions`` hold each goal's (``aff.config``)."""
    if goal.kind in MATCHING_ACTION:
        return MATCHING_ACTION[goal.kind]
    x, y = goal.layout.centre(origin, "x"), goal.layout.centre(origin, "y")
    room = {"push_left": table["y_max"] - y, "push_right": y - table["y_min"], "push_forward": table["x_max"] - x}
    return min((a for a in room if a in actions), key=room.get)


def oracle_search(scene, perceive: Callable[[], np.ndarray], noise: np.random.Generator, goal: Goal,
                  actions: tuple[str, ...], depth: int) -> tuple[EpisodeResult, int]:
    """The first sequence (shortest, then in action order) that reaches ``goal`` from the
    already reset ``scene``, and how many actions were simulated to find it.

    ``perceive`` draws its camera noise from ``noise``; both are snapshotted with the world.
    """
    nan = float("nan")
    origin = perceive()
    start_pose = tuple(float(v) for v in scene.object_pose())
    vis = goal.layout.names.index(VISIBILITY_FEATURE)
    if origin[vis] < goal.visible_min:
        return EpisodeResult(False, "unseen", (), nan, nan, 0, start_pose), 0
    live = [scene.snapshot()]
    frontier = [((), live[0], noise.bit_generator.state)]
    simulated = 0
    try:
        for level in range(1, depth + 1):
            deeper = []
            for prefix, snap, noise_state in frontier:
                for action in actions:
                    scene.restore(snap)
                    noise.bit_generator.state = noise_state
                    scene.execute(action)
                    simulated += 1
                    state = perceive()
                    if goal.reached(origin, state):
                        return EpisodeResult(True, "reached", (*prefix, action), nan, nan, 0,
                                             tuple(float(v) for v in scene.object_pose())), simulated
                    if level < depth and (goal.kind == "gone" or state[vis] >= goal.visible_min):
                        live.append(scene.snapshot())
                        deeper.append(((*prefix, action), live[-1], noise.bit_generator.state))
            frontier = deeper
    finally:
        for snap in live:
            scene.forget(snap)
    return EpisodeResult(False, "not_reached", (), nan, nan, 0, start_pose), simulated


def run_oracle(cfg, exp: ExperimentPaths) -> None:
    """The oracle and the fixed policy on every closed-loop scene: ``exp.oracle``, one row per
    scene and policy in the columns of ``episodes.csv``, plus ``simulated`` (the oracle's cost)."""
    plan, sim = cfg.plan, cfg.sim
    layout = FeatureLayout(feature_names(cfg.perception.n_bins))
    goals = make_goals(plan.goals, plan.distance_m, plan.lift_m, layout, plan.visible_min)
    scenes = episode_scenes(cfg.seed, plan.goals, plan.episodes, sim.objects)
    actions = repertoire(sim.actions)
    rows = []
    with PlanningWorld(cfg) as world:
        for spec in tqdm(scenes, desc="oracle", file=sys.stderr):
            goal = goals[spec.goal_index]
            perceive, _ = world.start(spec)
            start_pose = world.scene.object_pose()
            result = run_episode(world.scene, perceive, goal, "fixed", plan.depth, False, actions,
                                 fixed=lambda origin: fixed_action(goal, origin, sim.table, actions))
            rows.append({**episode_row(goal, spec, "fixed", result, start_pose), "simulated": len(result.actions)})
            perceive, noise = world.start(spec)
            result, simulated = oracle_search(world.scene, perceive, noise, goal, actions, plan.depth)
            rows.append({**episode_row(goal, spec, "oracle", result, start_pose), "simulated": simulated})
    write_text(pd.DataFrame(rows).to_csv(index=False), exp.oracle)
