"""Normals and angle histograms on surfaces whose normals are known."""

import numpy as np
import pytest

from aff.data.features import feature_names
from aff.perception.histograms import bin_index
from aff.perception.normals import angles, normals
from aff.perception.object_features import ObjectFeaturizer
from synthetic_scenes import Plane, Sphere, look_at_camera, perception_params, render

NAMES = feature_names(18)
POLAR = slice(NAMES.index("polar_00"), NAMES.index("polar_00") + 18)
AZIMUTH = slice(NAMES.index("azimuth_00"), NAMES.index("azimuth_00") + 18)


def features_of(solids, camera=None, **params):
    camera = camera or look_at_camera()
    image = render(camera, solids)
    return ObjectFeaturizer(camera, perception_params(**params))(image[None].astype(np.float32))[0]


@pytest.mark.parametrize("model", ["equiangular", "pinhole"])
def test_horizontal_plane_puts_every_normal_in_the_first_bins(model):
    # a horizontal surface 10 cm above the table: N along +z, polar 0 and azimuth 0
    f = features_of([Plane((0, 0, 0.10), (0, 0, 1))], camera=look_at_camera(model=model))
    assert f[0] == 1
    assert f[POLAR][0] == pytest.approx(1.0)
    assert f[AZIMUTH][0] == pytest.approx(1.0)


@pytest.mark.parametrize("tilt_deg, expected_bin", [(12.0, 2), (27.0, 5), (48.0, 9)])
def test_plane_tilted_about_x_lands_in_the_polar_bin_of_its_tilt(tilt_deg, expected_bin):
    # N = (0, sin a, cos a): angle a with the x-z plane; polar bins are 5 degrees wide
    a = np.radians(tilt_deg)
    f = features_of([Plane((0, 0, 0.15), (0, np.sin(a), np.cos(a)))])
    assert int(np.argmax(f[POLAR])) == expected_bin
    assert f[POLAR][expected_bin] > 0.99
    assert f[AZIMUTH][0] > 0.99  # projection on x-z is the z axis itself


@pytest.mark.parametrize("tilt_deg, expected_bin", [(35.0, 3), (65.0, 6)])
def test_plane_tilted_about_y_lands_in_the_azimuth_bin_of_its_tilt(tilt_deg, expected_bin):
    # N = (-sin b, 0, cos b), facing the camera: in the x-z plane (polar 0), b from z;
    # azimuth bins are 10 degrees wide
    b = np.radians(tilt_deg)
    f = features_of([Plane((0, 0, 0.15), (-np.sin(b), 0, np.cos(b)))])
    assert f[AZIMUTH][expected_bin] > 0.99
    assert f[POLAR][0] > 0.99


def test_sphere_spreads_over_many_bins():
    f = features_of([Sphere((0.0, 0.0, 0.06), 0.06)])
    for hist in (f[POLAR], f[AZIMUTH]):
        assert hist.sum() == pytest.approx(1.0, abs=1e-5)
        assert (hist > 0.01).sum() >= 6
        assert hist.max() < 0.5


def test_eq1_normals_face_the_camera_and_angles_follow_the_convention():
    # points on the plane z = 0.2 - 0.5 x, laid out as a camera sees them: rows grow
    # towards the viewer (-x), columns to the viewer's right (-y)
    r, c = np.meshgrid(np.arange(6.0), np.arange(7.0), indexing="ij")
    x, y = 0.3 - 0.01 * r, 0.1 - 0.01 * c
    pts = np.stack([x, y, 0.2 - 0.5 * x], axis=-1)[None].astype(np.float32)
    normal, ok = normals(pts, np.ones(pts.shape[:3], bool), n=2)
    assert ok[0, 2:, 2:].all() and not ok[0, :2].any() and not ok[0, :, :2].any()
    unit = normal[ok] / np.linalg.norm(normal[ok], axis=-1, keepdims=True)
    np.testing.assert_allclose(unit, np.tile([0.5, 0, 1] / np.hypot(0.5, 1), (len(unit), 1)), atol=1e-5)
    polar, azimuth = angles(normal[ok])
    np.testing.assert_allclose(polar, 0, atol=1e-3)
    np.testing.assert_allclose(azimuth, np.degrees(np.arctan2(0.5, 1)), atol=1e-3)


def test_bin_edges_and_the_top_of_the_range():
    idx = bin_index(np.array([0.0, 4.99, 5.0, 89.99, 90.0]), 90.0, 18)
    assert idx.tolist() == [0, 0, 1, 17, 17]
