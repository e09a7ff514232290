"""Executing plans in the simulator: sense, featurise, plan, act, sense again.

Each episode is a fresh random scene (object type and placement) drawn from its own seed;
the three policies meet exactly the same scenes and camera noise, so their success rates
are paired comparisons:

- ``network``: best-first plan with the Bayesian network as the one-step model,
- ``svm``:     the same search with the deterministic SVM effect predictor of [29],
- ``random``:  a uniformly random action each step.

Success is judged on the perceived features, with the same goal test the planner uses;
an episode ends when the goal is reached, when the object is lost from view (for every
goal but ``gone``), when no plan exists, or after ``depth`` actions. A scene whose object
the camera does not see at the start is recorded as ``unseen`` and not attempted.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from aff.data import range_codec
from aff.data.features import VISIBILITY_FEATURE
from aff.plan.goals import Goal
from aff.plan.model import OneStepModel
from aff.plan.search import NoPlanFound, best_first, success_probability

POLICIES = ("network", "svm", "random")
OUTCOMES = ("reached", "no_plan", "lost", "not_reached", "unseen")


def perceiver(scene, featurize: Callable[[np.ndarray], np.ndarray],
              rng: np.random.Generator) -> Callable[[], np.ndarray]:
    """Sense the scene (camera noise from ``rng``) and featurise it, as the dataset is made.

    The range image goes through the shard codec (1 mm units) first, so perception sees
    exactly what it saw when the training features were computed.
    """
    camera = scene.camera.model

    def perceive() -> np.ndarray:
        blob = range_codec.encode(scene.sense(rng), camera)
        return np.asarray(featurize(range_codec.decode(blob, camera)[None])[0], dtype=np.float64)

    return perceive


@dataclass(frozen=True)
class EpisodeResult:
    success: bool
    outcome: str  # one of OUTCOMES
    actions: tuple[str, ...]  # executed
    plan_probability: float  # probability of the first plan (NaN for random / no plan)
    predicted_success: float  # its open-loop success probability under the network (NaN likewise)
    replans: int
    final_pose: tuple[float, ...]


def run_episode(scene, perceive: Callable[[], np.ndarray], goal: Goal, policy: str, model: OneStepModel | None,
                judge: OneStepModel, depth: int, threshold: float, replan: bool, actions: tuple[str, ...],
                action_rng: np.random.Generator) -> EpisodeResult:
    """One episode in an already reset ``scene``; ``perceive`` senses and featurises it.

    ``judge`` (the network model) scores the first plan's predicted success for every policy.
    """
    if policy not in POLICIES:
        raise ValueError(f"policy {policy!r} unknown; expected one of {list(POLICIES)}")
    origin = perceive()
    state = origin
    executed: list[str] = []
    plan, plan_step, replans = None, 0, 0
    first_p, first_success = float("nan"), float("nan")
    outcome = "not_reached"
    vis = goal.layout.names.index(VISIBILITY_FEATURE)
    if origin[vis] < goal.visible_min:  # nothing to plan from: the goals are relative to the object
        outcome, depth = "unseen", 0
    while len(executed) < depth:
        if policy == "random":
            action = actions[int(action_rng.integers(len(actions)))]
        else:
            if plan is None or replan or plan_step == len(plan):
                try:
                    plan = best_first(model, goal, origin, state, depth - len(executed), threshold)
                except NoPlanFound:
                    outcome = "no_plan"
                    break
                if executed:
                    replans += 1
                else:
                    first_p = plan.probability
                    first_success = success_probability(judge, goal, origin, state, plan.actions)
                plan_step = 0
            action = plan.actions[plan_step]
            plan_step += 1
        scene.execute(action)
        executed.append(action)
        state = perceive()
        if goal.reached(origin, state):
            outcome = "reached"
            break
        if goal.kind != "gone" and state[vis] < goal.visible_min:
            outcome = "lost"
            break
    return EpisodeResult(outcome == "reached", outcome, tuple(executed), first_p, first_success, replans,
                         tuple(float(v) for v in scene.object_pose()))
