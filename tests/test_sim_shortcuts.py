"""The simulator's shortcuts change nothing they should not (issue 15):

* the camera draws the table once and composites it with each render of the window the
  object may cover: the range image must be one render of the whole scene's (the same
  pixels valid, ranges within 10 um: the window's frustum rounds a float32 depth's last
  bit differently);
* the parked arm sleeps: it must still be an obstacle, wake for the next action, and
  leave the outcomes of interactions as they are with an arm kept awake (up to the
  solver noise a changed warm start brings);
* the PyBullet client keeps the callables it makes: each stays bound to its own simulation."""

import numpy as np
import pybullet
import pytest

from aff.config import compose
from aff.sim import robot as robot_module
from aff.sim.camera import RangeCamera
from aff.sim.objects import SPECS, create_body
from aff.sim.world import Scene, _Client

pytestmark = pytest.mark.slow  # runs PyBullet

PANDA_HAND = 8   # the hand's link (its palm and finger mounts), above the fingers


@pytest.fixture(scope="module")
def scene():
    s = Scene(compose("smoke").sim)
    yield s
    s.close()


def _whole_scene_render(scene) -> np.ndarray:
    """The range image of one render with the table drawn in it (no compositing)."""
    plain = RangeCamera(scene.bc, scene.camera.model, scene.camera.near, scene.camera.far)
    scene.camera._show_static(True)
    try:
        return plain.render_depth(exclude_bodies=(scene.robot.body,))
    finally:
        scene.camera._show_static(False)


def _assert_same_image(got, want):
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    np.testing.assert_allclose(got[~np.isnan(got)], want[~np.isnan(want)], rtol=0, atol=1e-5)


@pytest.mark.parametrize("obj, action", [("box_large", "push_left"), ("cylinder_small", "push_forward"),
                                         ("box_small", "lift"), ("pitcher", "lift"), ("ball_small", "lift"),
                                         ("cylinder_small", "lift"), ("box_large", "lift")])
def test_composited_range_image_is_the_whole_scene_render(scene, obj, action):
    scene.reset(obj, np.random.default_rng([3, len(obj)]))
    before = scene.sense()
    assert np.isfinite(before).mean() > 0.5
    _assert_same_image(before, _whole_scene_render(scene))
    scene.execute(action)
    assert scene.robot.visible == (action == "lift")   # a lift ends holding: the arm is drawn, and masked
    _assert_same_image(scene.sense(), _whole_scene_render(scene))


def test_link_hulls_hold_what_the_camera_draws_of_each_link(scene):
    """The arm's links are drawn only where their hulls may change a pixel: each link's
    hull must hold what the camera draws of it, in the pose the arm is in."""
    robot, camera = scene.robot, scene.camera
    pixels = 0
    for k, obj in enumerate(["box_small", "ball_small", "cylinder_small", "pitcher"]):
        scene.reset(obj, np.random.default_rng([5, k]))
        scene.execute("lift")
        scene.bc.changeVisualShape(scene.object, -1, rgbaColor=[1, 1, 1, 0])
        try:
            for link in robot.visual_links:
                robot.show_links([link])
                seen = np.argwhere(camera._depth_and_segmentation()[1] == robot.body)
                rows, cols = camera._window_of(robot.link_hull(link))
                pixels += len(seen)
                assert ((seen[:, 0] >= rows.start) & (seen[:, 0] < rows.stop)
                        & (seen[:, 1] >= cols.start) & (seen[:, 1] < cols.stop)).all(), (obj, link)
        finally:
            robot.set_visible(True)
    assert pixels > 1000          # the links are in view


def test_rgb_picture_still_shows_the_table(scene):
    scene.retract_arm()
    rgb = scene.camera.render_rgb(88, 72)
    assert (rgb < 250).all(axis=-1).mean() > 0.4     # the table: half the view (the renderer clears to white)


def test_parked_arm_sleeps_and_wakes_for_the_next_action(scene):
    scene.reset("box_small", np.random.default_rng(0))
    assert scene.robot.asleep and not scene.robot.visible
    scene.robot.set_hand_pose([0.0, 0.0, 0.2], 0.0, finger=0.0)
    assert not scene.robot.asleep and scene.robot.visible
    scene.retract_arm()
    assert scene.robot.asleep


def _ball_dropped_on_the_parked_hand(scene) -> tuple[float, float]:
    """Height of a ball 40 steps after it is dropped 10 cm above the parked hand, and where
    it would be had it met nothing."""
    scene.reset("box_small", np.random.default_rng(0))
    bc = scene.bc
    lo, hi = (np.asarray(v) for v in bc.getAABB(scene.robot.body, PANDA_HAND))
    ball = create_body(bc, SPECS["ball_small"], [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2] + 0.1],
                       [0, 0, 0, 1])
    steps = 40
    try:
        for _ in range(steps):
            scene.step()
        t = steps * scene.robot.dt
        return bc.getBasePositionAndOrientation(ball)[0][2], hi[2] + 0.1 - 0.5 * scene.cfg["physics"]["gravity"] * t * t
    finally:
        bc.removeBody(ball)


def test_a_sleeping_parked_arm_is_the_obstacle_an_awake_one_is(scene, monkeypatch):
    asleep, unhindered = _ball_dropped_on_the_parked_hand(scene)
    monkeypatch.setattr(robot_module.Panda, "_set_asleep", lambda self, asleep: None)
    scene.robot.asleep = False
    scene.robot.set_hand_pose([0.0, 0.0, 0.2], 0.0, finger=0.0)   # wake it: it stays awake now
    awake, _ = _ball_dropped_on_the_parked_hand(scene)
    assert asleep > unhindered + 0.1, "the ball fell through the sleeping hand"
    assert abs(asleep - awake) < 0.005


def _outcomes(monkeypatch=None):
    """Final object positions of a few pushes and lifts of objects that neither roll nor fall."""
    scene = Scene(compose("smoke").sim)
    out = []
    try:
        for k, (obj, action) in enumerate([("box_small", "push_left"), ("box_large", "push_right"),
                                           ("pitcher", "push_forward"), ("box_small", "lift"),
                                           ("box_large", "push_forward"), ("pitcher", "push_left")]):
            scene.reset(obj, np.random.default_rng([21, k]))
            before = np.array(scene.object_pose()[:3])
            scene.execute(action)
            out.append((before, np.array(scene.object_pose()[:3])))
    finally:
        scene.close()
    return out


def test_sleeping_changes_outcomes_by_solver_noise_only(monkeypatch):
    new = _outcomes()
    monkeypatch.setattr(robot_module.Panda, "_set_asleep", lambda self, asleep: None)
    awake = _outcomes()
    moved = [np.linalg.norm(a - b) for b, a in awake]
    apart = [np.linalg.norm(n[1] - a[1]) for n, a in zip(new, awake)]
    assert np.mean(moved) > 0.03                 # the actions did move the objects
    assert np.max(apart) < 0.01 and np.mean(apart) < 0.004


def test_the_client_keeps_its_callables_each_bound_to_its_own_simulation():
    a, b = _Client(connection_mode=pybullet.DIRECT), _Client(connection_mode=pybullet.DIRECT)
    try:
        for client, n in ((a, 2), (b, 1)):
            for _ in range(n):
                client.createMultiBody(1.0, client.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.05))
        assert a.createMultiBody is a.createMultiBody   # kept, not made anew
        assert (a.getNumBodies(), b.getNumBodies()) == (2, 1)
        assert (a.getNumBodies(), b.getNumBodies()) == (2, 1)   # the kept ones, still each its own
    finally:
        a.disconnect()
        b.disconnect()
    assert a._client == b._client == -1   # disconnect still marks the client closed
