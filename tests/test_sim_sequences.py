"""Several actions on one object, as planning and the oracle do them: snapshots that continue
exactly, and a lifted object put back down rather than dropped."""

import numpy as np
import pytest

from aff.config import compose
from aff.sim.world import Scene

pytestmark = pytest.mark.slow  # runs PyBullet

LIFTABLE = ("box_small", "ball_small", "cylinder_small")


@pytest.fixture(scope="module")
def scene():
    s = Scene(compose("smoke").sim, branching=True)
    yield s
    s.close()


@pytest.mark.parametrize("object_type", ["box_small", "ball_small"])
def test_a_restored_snapshot_continues_bit_identically(scene, object_type):
    def reset():
        scene.reset(object_type, np.random.default_rng([3, 1]))

    reset()
    scene.execute("push_forward")
    for action in ("lift", "push_left"):
        scene.execute(action)
    straight = scene.object_pose()

    reset()
    scene.execute("push_forward")
    snap = scene.snapshot()
    scene.execute("push_right")  # a detour that the restore must undo, arm and fingers included
    scene.execute("lift")
    scene.restore(snap)
    for action in ("lift", "push_left"):
        scene.execute(action)
    scene.forget(snap)
    assert scene.object_pose() == straight


class StepLog:
    """Per physics step: the object's position, speed, and whether it touches anything."""

    def __init__(self, scene):
        self.scene, self.rows = scene, []
        self._step = scene.bc.stepSimulation
        scene.bc.stepSimulation = self

    def __call__(self):
        self._step()
        bc, body = self.scene.bc, self.scene.object
        position = np.array(bc.getBasePositionAndOrientation(body)[0])
        speed = float(np.linalg.norm(bc.getBaseVelocity(body)[0]))
        self.rows.append((position, speed, bool(bc.getContactPoints(bodyA=body))))

    def close(self):
        self.scene.bc.stepSimulation = self._step


def _longest_free_fall(rows, resting_z):
    """Most consecutive steps in which the object touches nothing while above its resting height."""
    longest = run = 0
    for position, _, touching in rows:
        run = run + 1 if (not touching and position[2] > resting_z + 0.01) else 0
        longest = max(longest, run)
    return longest


@pytest.mark.parametrize("object_type", LIFTABLE)
def test_after_a_lift_the_object_is_put_down_not_dropped(scene, object_type):
    for k in range(3):
        scene.reset(object_type, np.random.default_rng([5, k]))
        resting_z = scene.object_pose()[2]
        scene.execute("lift")
        if not scene.holding:  # a slipped grasp: nothing to put down
            continue
        assert scene.object_pose()[2] > resting_z + 0.05
        log = StepLog(scene)
        try:
            scene.execute("push_left")
        finally:
            log.close()
        # dropped from the lift's 12 cm it would fall for about 19 steps of 1/120 s
        assert _longest_free_fall(log.rows, resting_z) <= 3, (object_type, k)
        # and never jumps: each step moves it no farther than its speed allows
        dt = scene.robot.dt
        for (before, _, _), (after, speed, _) in zip(log.rows, log.rows[1:]):
            assert np.linalg.norm(after - before) <= 1.5 * speed * dt + 1e-3, (object_type, k)
        return
    pytest.fail(f"no grasp of {object_type} held in 3 tries")


def test_a_scene_whose_parked_arm_sleeps_refuses_snapshots():
    sleeping = Scene(compose("smoke").sim)
    try:
        sleeping.reset("box_small", np.random.default_rng(0))
        with pytest.raises(RuntimeError, match="build it with Scene\\(sim_cfg, branching=True\\)"):
            sleeping.snapshot()
    finally:
        sleeping.close()
