"""Position and visibility features of objects of known extent."""

import numpy as np
import pytest

from aff.data.features import feature_names
from aff.perception.object_features import ObjectFeaturizer
from synthetic_scenes import Box, Cylinder, Sphere, look_at_camera, perception_params, render

NAMES = feature_names(18)
POSITION = slice(1, 7)


def featurize(solids, camera, **params):
    image = render(camera, solids)[None].astype(np.float32)
    return ObjectFeaturizer(camera, perception_params(**params))(image)[0]


@pytest.mark.parametrize("model", ["equiangular", "pinhole"])
def test_box_of_known_extent_gives_its_extent_within_1cm(model):
    lower, upper = (-0.05, -0.04, 0.0), (0.07, 0.06, 0.08)
    f = featurize([Box(lower, upper)], look_at_camera(model=model), edge_width=0, table_margin=0.005)
    expected = [lower[0], upper[0], lower[1], upper[1], lower[2], upper[2]]
    assert f[0] == 1
    np.testing.assert_allclose(f[POSITION], expected, atol=0.01)


def test_edge_removal_only_shrinks_the_extent():
    lower, upper = (-0.05, -0.04, 0.0), (0.07, 0.06, 0.08)
    camera = look_at_camera()
    full = featurize([Box(lower, upper)], camera, edge_width=0, median_size=1, gaussian_size=1)
    cut = featurize([Box(lower, upper)], camera, edge_width=3, median_size=1, gaussian_size=1)
    mins, maxs = slice(1, 7, 2), slice(2, 7, 2)
    assert (cut[mins] >= full[mins]).all() and (cut[maxs] <= full[maxs]).all()
    assert (cut[mins] > full[mins]).sum() + (cut[maxs] < full[maxs]).sum() >= 4
    # noise-free and unfiltered, every point lies on the box
    assert (full[mins] >= np.array(lower) - 1e-4).all() and (full[maxs] <= np.array(upper) + 1e-4).all()


def test_sphere_top_and_sides():
    f = featurize([Sphere((0.02, -0.03, 0.05), 0.05)], look_at_camera(), edge_width=0)
    x_min, x_max, y_min, y_max, z_min, z_max = f[POSITION]
    assert z_max == pytest.approx(0.10, abs=0.01)          # its top is seen
    assert y_min == pytest.approx(-0.08, abs=0.01) and y_max == pytest.approx(0.02, abs=0.01)
    assert x_min == pytest.approx(-0.03, abs=0.01)         # the side facing the camera
    assert x_max < 0.02 + 0.05                             # the far side is hidden


def test_empty_table_is_invisible_with_all_zero_features():
    f = featurize([], look_at_camera())
    assert f.shape == (len(NAMES),)
    assert not f.any()


def test_object_off_the_table_is_invisible():
    # a ball beyond the table's far edge, below the table top: outside the workspace
    f = featurize([Sphere((0.5, 0.0, -0.3), 0.05)], look_at_camera())
    assert not f.any()


def test_too_few_pixels_is_invisible_and_enough_is_visible():
    camera = look_at_camera()
    tiny = [Cylinder(0.0, 0.0, 0.012, 0.03)]
    seen = featurize(tiny, camera, min_pixels=1)
    assert seen[0] == 1 and np.isfinite(seen).all()
    assert not featurize(tiny, camera, min_pixels=10_000).any()


def test_a_batch_mixes_visible_and_invisible_images_without_nan():
    camera = look_at_camera()
    images = np.stack([render(camera, s) for s in ([], [Sphere((0, 0, 0.04), 0.04)], [],
                                                    [Box((0, 0, 0), (0.1, 0.1, 0.1))])]).astype(np.float32)
    f = ObjectFeaturizer(camera, perception_params())(images)
    assert f[:, 0].tolist() == [0, 1, 0, 1]
    assert np.isfinite(f).all() and not f[[0, 2]].any()
    # each image is featurized as if alone
    np.testing.assert_allclose(f[1], ObjectFeaturizer(camera, perception_params())(images[1:2])[0], atol=1e-6)


def test_wrong_image_shape_is_refused():
    camera = look_at_camera()
    with pytest.raises(ValueError, match="expected"):
        ObjectFeaturizer(camera, perception_params())(np.zeros((2, 10, 10), np.float32))
