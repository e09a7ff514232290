"""The simulated range camera against geometry with a known answer (noise off)."""

import numpy as np
import pytest

from aff.config import compose
from aff.sim.objects import ObjectSpec, create_body
from aff.sim.world import Scene

pytestmark = pytest.mark.slow  # runs PyBullet

BOX_SIZE = np.array([0.10, 0.06, 0.08])
BOX_CENTRE = np.array([0.03, -0.04, BOX_SIZE[2] / 2])


@pytest.fixture(scope="module")
def scene():
    cfg = compose("smoke", ["sim.camera.noise_variance_cm2=0.2"])
    s = Scene(cfg.sim)
    spec = ObjectSpec("box", tuple(BOX_SIZE), 1.0, 0.5, 0.0, 0.0)
    s.object = create_body(s.bc, spec, BOX_CENTRE.tolist(), [0, 0, 0, 1])
    yield s
    s.close()


def _slab(origin, dirs, lo, hi):
    """Distance along each unit ray to an axis-aligned box (inf where missed)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (lo - origin) / dirs
        t2 = (hi - origin) / dirs
    t_near = np.nanmax(np.minimum(t1, t2), axis=-1)
    t_far = np.nanmin(np.maximum(t1, t2), axis=-1)
    hit = (t_far >= t_near) & (t_far > 0)
    return np.where(hit, t_near, np.inf)


def _expected(scene):
    """Analytic range image: first hit of every ray with the box or the table slab."""
    model = scene.camera.model
    T = model.transform
    dirs = model.ray_directions() @ T[:3, :3].T
    origin = T[:3, 3]
    t = scene.cfg["table"]
    table = _slab(origin, dirs, np.array([t["x_min"], t["y_min"], -t["thickness"]]),
                  np.array([t["x_max"], t["y_max"], 0.0]))
    box = _slab(origin, dirs, BOX_CENTRE - BOX_SIZE / 2, BOX_CENTRE + BOX_SIZE / 2)
    r = np.minimum(table, box)
    r[~np.isfinite(r)] = np.nan
    return r, np.isfinite(box) & (box <= table)


def test_ray_cast_matches_geometry(scene):
    expected, on_box = _expected(scene)
    got = scene.camera.cast_rays()
    assert on_box.sum() > 200                      # the box is well inside the view
    # Bullet rounds box edges by its collision margin: the few rays that graze an edge
    # hit the next surface instead, or (at the table's outer edges) nothing
    missed = np.isnan(got) != np.isnan(expected)
    T = scene.camera.model.transform
    hits = T[:3, 3] + (scene.camera.model.ray_directions() @ T[:3, :3].T)[missed] * expected[missed, None]
    assert _near_an_edge(scene, hits).all()
    assert missed.mean() < 1e-3
    err = np.abs(got - expected)[~np.isnan(got) & ~missed]
    # and Bullet's ray test against a convex box is exact only to a fraction of a
    # millimetre in z, which a ray at a grazing angle stretches along its length
    assert np.mean(err < 1e-4) > 0.98
    assert np.quantile(err, 0.995) < 2e-3


def _near_an_edge(scene, points):
    """Whether each (N, 3) point lies within 2 mm of an edge of the table slab or the box."""
    t = scene.cfg["table"]
    boxes = [(np.array([t["x_min"], t["y_min"], -t["thickness"]]), np.array([t["x_max"], t["y_max"], 0.0])),
             (BOX_CENTRE - BOX_SIZE / 2, BOX_CENTRE + BOX_SIZE / 2)]
    near = np.zeros(len(points), dtype=bool)
    for lo, hi in boxes:
        on_faces = (np.abs(points - lo) < 2e-3) | (np.abs(points - hi) < 2e-3)   # (N, 3)
        near |= on_faces.sum(axis=1) >= 2       # on two faces at once: on an edge
    return near


def test_depth_buffer_matches_geometry(scene):
    expected, on_box = _expected(scene)
    got = scene.camera.render_depth()
    # a rasteriser and an exact ray may disagree on which surface covers a pixel only
    # along silhouette edges; everywhere else the depth conversion must be exact
    agree = np.isnan(got) == np.isnan(expected)
    assert agree.mean() > 0.99
    both = agree & ~np.isnan(got)
    err = np.abs(got[both] - expected[both])
    assert np.quantile(err, 0.99) < 1e-5
    assert np.median(err[on_box[both]]) < 1e-5


def test_retracted_arm_is_out_of_view(scene):
    scene.retract_arm()
    hidden = scene.camera.render_depth()
    scene.robot.set_visible(True)
    try:
        shown = scene.camera.render_depth(exclude_bodies=(scene.robot.body,))
    finally:
        scene.robot.set_visible(False)
    np.testing.assert_array_equal(hidden, shown)


def _full_render(scene, arm: bool = True):
    """One render of every body, the table included, the arm drawn (or not) and its pixels masked:
    what the camera's shortcuts (the table drawn once, the parked arm hidden) stand for."""
    from aff.sim.camera import RangeCamera

    plain = RangeCamera(scene.bc, scene.camera.model, scene.camera.near, scene.camera.far)
    was = scene.robot.visible
    scene.camera._show_static(True)
    scene.robot.set_visible(arm)
    try:
        return plain.render_depth(exclude_bodies=(scene.robot.body,))
    finally:
        scene.camera._show_static(False)
        scene.robot.set_visible(was)


def test_a_camera_that_sees_the_parked_arm_gets_it_drawn_and_masked(scene):
    assert not scene.robot.drawn_when_parked  # the default pose cannot see it: hidden, no pixel changes
    # in front of the table, looking back at the robot, the camera sees the parked arm
    seeing = Scene(compose("smoke", ["sim.camera.position=[0.9,0.3,0.6]", "sim.camera.target=[-0.2,0.0,0.05]"]).sim)
    try:
        assert seeing.robot.drawn_when_parked
        seeing.reset("box_small", np.random.default_rng(0))
        for _ in range(2):  # before an action, and after a push (parked again)
            got = seeing.sense()
            np.testing.assert_array_equal(np.isnan(got), np.isnan(_full_render(seeing)))
            assert np.isnan(got).sum() > np.isnan(_full_render(seeing, arm=False)).sum()  # the arm's pixels
            seeing.execute("push_left")
    finally:
        seeing.close()


def test_ranges_back_to_points_land_on_the_table(scene):
    expected, on_box = _expected(scene)
    got = scene.sense()
    model = scene.camera.model
    T = model.transform
    pts = (model.ray_directions() * got[..., None]) @ T[:3, :3].T + T[:3, 3]
    table_px = ~on_box & ~np.isnan(got) & ~np.isnan(expected)
    # on the table top, or on one of its side faces (the camera looks from outside the table)
    t = scene.cfg["table"]
    p = pts[table_px]
    on_top = np.abs(p[:, 2]) < 2e-3
    on_side = ((np.abs(p[:, 0] - t["x_min"]) < 2e-3) | (np.abs(p[:, 0] - t["x_max"]) < 2e-3)
               | (np.abs(p[:, 1] - t["y_min"]) < 2e-3) | (np.abs(p[:, 1] - t["y_max"]) < 2e-3))
    assert on_top.mean() > 0.95
    assert (on_top | (on_side & (p[:, 2] > -t["thickness"] - 2e-3) & (p[:, 2] < 2e-3))).all()
    top = pts[on_box & ~np.isnan(got)]
    assert np.isclose(np.quantile(top[:, 2], 0.95), BOX_SIZE[2], atol=2e-3)


def test_noise_has_the_configured_variance(scene):
    exact = scene.camera.render_depth()
    noisy = scene.camera.sense(rng=np.random.default_rng(0))
    diff = (noisy - exact)[~np.isnan(exact)]
    sigma = np.sqrt(0.2) / 100.0    # 0.2 cm^2
    assert abs(diff.mean()) < 3e-4
    assert abs(diff.std() / sigma - 1) < 0.05
