"""What the robot sees of its own interactions: simulated range images (real camera,
noise on) through ``aff.perception``'s features. The lift is sensed while the hand
still holds the object, so the camera must see the object under the hand."""

import numpy as np
import pytest

from aff.config import compose
from aff.data.features import feature_names
from aff.perception.object_features import ObjectFeaturizer
from aff.perception.params import PerceptionParams
from aff.sim.world import Scene

pytestmark = pytest.mark.slow  # runs PyBullet

SMALL = ("ball_small", "box_small", "cylinder_small")
PUSHED = ("box_small", "cylinder_small", "box_large", "pitcher")
PLACEMENTS = 2


@pytest.fixture(scope="module")
def perceived():
    """(object, action) -> list of (features before, features after, true rise of the object)."""
    cfg = compose("smoke")
    scene = Scene(cfg.sim)
    featurize = ObjectFeaturizer(scene.camera.model, PerceptionParams.from_config(cfg.perception))
    runs = [(obj, "lift") for obj in (*SMALL, "box_large")]
    runs += [(obj, a) for a in ("push_left", "push_right", "push_forward") for obj in PUSHED]
    keys, images, rises = [], [], []
    try:
        for obj, action in runs:
            for k in range(PLACEMENTS):
                rng = np.random.default_rng([11, k])
                scene.reset(obj, rng)
                z0 = scene.object_pose()[2]
                before = scene.sense(rng)
                scene.execute(action)
                images += [before, scene.sense(rng)]
                keys.append((obj, action))
                rises.append(scene.object_pose()[2] - z0)
    finally:
        scene.close()
    feats = featurize(np.stack(images))
    names = feature_names(featurize.params.n_bins)
    out = {}
    for i, key in enumerate(keys):
        before, after = (dict(zip(names, f)) for f in feats[2 * i: 2 * i + 2])
        out.setdefault(key, []).append((before, after, rises[i]))
    return out, float(cfg.sim.actions_params.lift_height)


def test_every_object_is_visible_before_the_action(perceived):
    out, _ = perceived
    for key, runs in out.items():
        for before, _, _ in runs:
            assert before["visibility"] == 1, key


def test_a_lifted_small_object_is_seen_risen_under_the_hand(perceived):
    out, lift_height = perceived
    lifted = [(b, a) for obj in SMALL for b, a, rise in out[(obj, "lift")] if rise > 0.8 * lift_height]
    assert len(lifted) >= 4                     # of 6; a grasp may slip now and then
    for before, after in lifted:
        assert after["visibility"] == 1
        assert after["z_min"] - before["z_min"] > 0.7 * lift_height
        assert after["z_max"] - before["z_max"] > 0.7 * lift_height


def test_a_big_box_is_seen_where_it_was_after_a_failed_lift(perceived):
    out, _ = perceived
    for before, after, rise in out[("box_large", "lift")]:
        assert rise < 0.03
        assert after["visibility"] == 1
        assert abs(after["z_max"] - before["z_max"]) < 0.03


def _mean_centre_shift(out, action, axis):
    shifts = [(a[f"{axis}_min"] + a[f"{axis}_max"] - b[f"{axis}_min"] - b[f"{axis}_max"]) / 2
              for obj in PUSHED for b, a, _ in out[(obj, action)] if a["visibility"] == 1]
    assert len(shifts) >= len(PUSHED) * PLACEMENTS - 1, f"{action}: pushed objects left the view"
    return np.mean(shifts)


def test_push_left_is_seen_moving_left(perceived):
    assert _mean_centre_shift(perceived[0], "push_left", "y") > 0.04


def test_push_right_is_seen_moving_right(perceived):
    assert _mean_centre_shift(perceived[0], "push_right", "y") < -0.04


def test_push_forward_is_seen_moving_away_from_the_robot(perceived):
    assert _mean_centre_shift(perceived[0], "push_forward", "x") > 0.04


def test_pushes_sideways_do_not_look_like_a_forward_push(perceived):
    out = perceived[0]
    assert abs(_mean_centre_shift(out, "push_left", "x")) < 0.03
    assert abs(_mean_centre_shift(out, "push_right", "x")) < 0.03
