"""Executing plans in the simulator: sense, featurise, plan, act, sense again.

Each episode is a fresh random scene (``aff.plan.scenes``); every policy meets exactly the
same scenes and camera noise, so their success rates are paired comparisons:

- ``network/<model>``: best-first plan with the Bayesian network and the one-step model
  ``<model>`` of ``plan.models`` (``aff.plan.model``),
- ``svm/<model>``: the same search with the deterministic SVM effect predictor of [29],
- ``random``: a uniformly random action each step,
- ``fixed``: the action that matches the goal, repeated (``aff.plan.oracle.fixed_action``).

``aff.plan.oracle`` runs ``fixed`` and the oracle (every action sequence) on the same scenes.

Success is judged on the perceived features, with the same goal test the planner uses;
an episode ends when the goal is reached, when the object is lost from view (for every
goal but ``gone``), when no plan exists, or after ``depth`` actions. A scene whose object
the camera does not see at the start is recorded as ``unseen`` and not attempted.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from aff.data import range_codec
from aff.data.features import VISIBILITY_FEATURE
from aff.plan.goals import Goal
from aff.plan.scenes import EpisodeScene

PLANNERS = ("network", "svm")  # the policies that plan, each with every one-step model
MODEL_FREE = ("random", "fixed")


def policy_name(planner: str, model: str) -> str:
    return f"{planner}/{model}"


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


class PlanningWorld:
    """The closed loop's simulator and perception, shared by the policies, the fixed policy and
    the oracle: a ``Scene(branching=True)`` of ``cfg.sim`` (the oracle's physics, see
    ``aff.plan.oracle``) and perception's featuriser. A context manager; it closes the scene."""

    def __init__(self, cfg):
        from aff.perception.object_features import ObjectFeaturizer
        from aff.perception.params import PerceptionParams
        from aff.sim.world import Scene

        self.scene = Scene(cfg.sim, branching=True)
        self.featurize = ObjectFeaturizer(self.scene.camera.model, PerceptionParams.from_config(cfg.perception))

    def start(self, spec: EpisodeScene) -> tuple[Callable[[], np.ndarray], np.random.Generator]:
        """Reset the scene to episode ``spec`` from its seeds; its perceiver and the camera-noise
        generator (fresh: every start replays the same placement and noise)."""
        noise = spec.scene_rng()
        self.scene.reset(spec.object_type, noise)
        return perceiver(self.scene, self.featurize, noise), noise

    def __enter__(self) -> "PlanningWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.scene.close()


class SharedScene:
    """One closed-loop scene as every policy meets it, in the Scene API that ``run_episode``
    uses (``execute``, ``object_pose``, and ``perceive`` for its perceiver).

    The world and its camera noise are deterministic given the scene's seeds and the actions
    executed, and a restored snapshot continues bit-identically (tests/test_sim_sequences.py),
    so an action sequence that one policy has executed is looked up for the next, not simulated
    again: the policies often act alike (every one but random pushes left for "left"). A
    context manager; it frees its snapshots. ``rewind`` starts the next policy's episode.
    """

    def __init__(self, scene, perceive: Callable[[], np.ndarray], noise: np.random.Generator):
        self.scene, self._perceive, self._noise = scene, perceive, noise
        self._seen: dict[tuple[str, ...], tuple] = {}  # actions -> (state, pose, snapshot, noise state)
        self._remember(())
        self.simulated = 0  # actions simulated, against those looked up

    def _remember(self, actions: tuple[str, ...]) -> None:
        state = self._perceive()
        self._seen[actions] = (state, self.scene.object_pose(), self.scene.snapshot(), self._noise.bit_generator.state)
        self._real, self._at = actions, actions  # where the simulated world is; where the episode is

    def rewind(self) -> None:
        self._at = ()

    def execute(self, action: str) -> None:
        actions = (*self._at, action)
        if actions not in self._seen:
            if self._real != self._at:
                _, _, snap, noise_state = self._seen[self._at]
                self.scene.restore(snap)
                self._noise.bit_generator.state = noise_state
            self.scene.execute(action)
            self.simulated += 1
            self._remember(actions)
        self._at = actions

    def perceive(self) -> np.ndarray:
        return self._seen[self._at][0].copy()

    def object_pose(self) -> tuple[float, ...]:
        return self._seen[self._at][1]

    def __enter__(self) -> "SharedScene":
        return self

    def __exit__(self, *exc) -> None:
        for _, _, snap, _ in self._seen.values():
            self.scene.forget(snap)


class Planning(Protocol):
    """How a planning policy plans, as ``run_episode`` asks it (``aff.plan.search.PlanningPolicy``).
    This module leaves the search to it, so that the oracle, which runs episodes of the fixed
    policy, does not depend on the planner's code."""

    def plan(self, goal: Goal, origin: np.ndarray, state: np.ndarray, depth: int):
        """A plan (``actions``, ``probability``) of at most ``depth`` actions from ``state``, or None."""

    def score(self, goal: Goal, origin: np.ndarray, state: np.ndarray, actions: tuple[str, ...]) -> float:
        """The open-loop success probability of ``actions`` under the network, the first plan's judge."""


@dataclass(frozen=True)
class EpisodeResult:
    success: bool
    outcome: str  # one of OUTCOMES
    actions: tuple[str, ...]  # executed
    plan_probability: float  # the first plan's probability (paper: of its branch sequence; conditioned: of success); NaN without a plan
    predicted_success: float  # its open-loop success probability under the network (NaN likewise)
    replans: int
    final_pose: tuple[float, ...]


def run_episode(scene, perceive: Callable[[], np.ndarray], goal: Goal, policy: str, depth: int, replan: bool,
                actions: tuple[str, ...], planning: Planning | None = None,
                action_rng: np.random.Generator | None = None,
                fixed: Callable[[np.ndarray], str] | None = None) -> EpisodeResult:
    """One episode in an already reset ``scene``; ``perceive`` senses and featurises it.

    The planners plan with ``planning`` (``aff.plan.search.PlanningPolicy``: a search over a
    one-step model, its first plan scored by the network); ``action_rng`` draws the random
    policy's actions; ``fixed`` gives the fixed policy's action from the first perceived state.
    """
    if policy not in MODEL_FREE and planning is None:
        raise ValueError(f"policy {policy!r} plans, so it needs its planning (aff.plan.search.PlanningPolicy); "
                         f"the policies without one are {list(MODEL_FREE)}")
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
        elif policy == "fixed":
            action = fixed(origin)
        else:
            if plan is not None and not replan and plan_step == len(plan.actions):
                break  # open loop: the policy executes its first plan and no other
            if plan is None or replan:
                plan = planning.plan(goal, origin, state, depth - len(executed))
                if plan is None:
                    outcome = "no_plan"
                    break
                if executed:
                    replans += 1
                else:
                    first_p = plan.probability
                    first_success = planning.score(goal, origin, state, plan.actions)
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


def episode_row(goal: Goal, scene: EpisodeScene, policy: str, result: EpisodeResult, start_pose) -> dict:
    """One row of ``episodes.csv``."""
    return dict(goal=str(goal), episode=scene.episode, object_type=scene.object_type, policy=policy,
                success=result.success, outcome=result.outcome,
                pose_success=goal.reached_by_pose(start_pose, result.final_pose),
                steps=len(result.actions), actions=" ".join(result.actions), replans=result.replans,
                plan_probability=result.plan_probability, predicted_success=result.predicted_success,
                start_pose=list(start_pose), final_pose=list(result.final_pose))
