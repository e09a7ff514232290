"""The robot's actions as planning sees them: which an episode may execute, and which each goal asks for."""

from __future__ import annotations

from collections.abc import Iterable

from aff.data.shards import ACTIONS

# the action each goal but `gone` asks for: the fixed policy repeats it (aff.plan.oracle)
MATCHING_ACTION = {"left": "push_left", "right": "push_right", "farther": "push_forward", "lifted": "lift"}


def repertoire(actions: Iterable[str]) -> tuple[str, ...]:
    """What the robot can do (``sim.actions``) in ``ACTIONS`` order: the order of the network's
    action states, and of the planner's and the oracle's ties between actions."""
    chosen = set(actions)
    return tuple(a for a in ACTIONS if a in chosen)
