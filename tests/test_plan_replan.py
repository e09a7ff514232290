"""The closed loop's plan.replan: re-plan after every action, or execute the first plan open loop."""

from types import SimpleNamespace

import numpy as np
import pytest

from aff.plan.closed_loop import run_episode
from aff.plan.goals import Goal
from test_plan_core import ACTIONS, LAYOUT, state

Y_MIN, Y_MAX = LAYOUT.names.index("y_min"), LAYOUT.names.index("y_max")


class PushWorld:
    """An object that every push_left moves 10 cm to the left (+y)."""

    def __init__(self):
        self.state = state(y=0.0)

    def execute(self, action):
        assert action == "push_left"
        self.state[[Y_MIN, Y_MAX]] += 0.1

    def object_pose(self):
        return (0.0, float(self.state[[Y_MIN, Y_MAX]].mean()), 0.0, 0.0, 0.0, 0.0, 1.0)


class OnePushPlanner:
    """Always plans a single push to the left, however far the goal is; counts its plans."""

    def __init__(self):
        self.plans = 0

    def plan(self, goal, origin, current, budget):
        self.plans += 1
        return SimpleNamespace(actions=("push_left",), probability=0.5)

    def score(self, goal, origin, current, actions):
        return 0.5


@pytest.mark.parametrize("replan, executed, plans, outcome", [
    (True, 3, 3, "reached"),       # three pushes of 10 cm for a goal 25 cm away, a plan before each
    (False, 1, 1, "not_reached"),  # the one-push plan, then nothing: open loop
])
def test_replan_or_the_first_plan_only(replan, executed, plans, outcome):
    world, planner = PushWorld(), OnePushPlanner()
    result = run_episode(world, lambda: world.state.copy(), Goal("left", 0.25, LAYOUT), "network/paper", depth=3,
                         replan=replan, actions=ACTIONS, planning=planner)
    assert (len(result.actions), planner.plans, result.outcome) == (executed, plans, outcome)
    assert result.replans == plans - 1
    assert np.isclose(result.plan_probability, 0.5)
