"""Physics sanity over a small batch of real interactions performed by the arm."""

import numpy as np
import pytest

from aff.config import compose
from aff.sim.world import Scene

pytestmark = pytest.mark.slow  # runs PyBullet

OBJECTS = ["box_small", "cylinder_small", "box_large", "ball_small"]


@pytest.fixture(scope="module")
def outcomes():
    """(object, action) -> list of (pose_before, pose_after) over a few placements."""
    scene = Scene(compose("smoke").sim)
    out = {}
    try:
        for action in ["push_left", "push_right", "push_forward", "lift"]:
            for obj in OBJECTS:
                for k in range(2):
                    scene.reset(obj, np.random.default_rng([7, k]))
                    before = np.array(scene.object_pose())
                    scene.execute(action)
                    out.setdefault((obj, action), []).append((before, np.array(scene.object_pose())))
    finally:
        scene.close()
    return out


def _mean_shift(outcomes, action, objects=OBJECTS):
    return np.mean([after[:3] - before[:3] for o in objects for before, after in outcomes[(o, action)]], axis=0)


def test_push_left_moves_objects_left(outcomes):
    assert _mean_shift(outcomes, "push_left")[1] > 0.03


def test_push_right_moves_objects_right(outcomes):
    assert _mean_shift(outcomes, "push_right")[1] < -0.03


def test_push_forward_moves_objects_away_from_the_robot(outcomes):
    assert _mean_shift(outcomes, "push_forward")[0] > 0.03


def test_lift_raises_small_objects(outcomes):
    # a grasp may slip on a corner now and then; most must succeed
    rises = [after[2] - before[2] for obj in ("box_small", "ball_small", "cylinder_small")
             for before, after in outcomes[(obj, "lift")]]
    assert np.mean(np.array(rises) > 0.05) >= 0.5


def test_lift_fails_for_a_big_box(outcomes):
    for before, after in outcomes[("box_large", "lift")]:
        assert after[2] - before[2] < 0.03


def test_balls_travel_farther_than_boxes(outcomes):
    def travel(obj):
        return np.mean([np.linalg.norm(a[:3] - b[:3]) for act in ("push_left", "push_right", "push_forward")
                        for b, a in outcomes[(obj, act)]])
    assert travel("ball_small") > 2 * travel("box_small")


def test_objects_are_never_teleported_before_the_action(outcomes):
    # spawned resting: before the action every object sits on the table (z = its half height)
    for (obj, _), pairs in outcomes.items():
        for before, _ in pairs:
            assert 0.0 < before[2] < 0.1, obj
