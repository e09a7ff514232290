"""Edge removal, the median network, the masked Gaussian and segmentation on tiny arrays."""

import numpy as np
import pytest
import scipy.ndimage as ndi

from aff.perception import filters
from aff.perception.geometry import Box, CameraRays
from aff.perception.segmentation import Crops, object_mask, remove_edges
from aff.perception.sorting_network import batcher_pairs, program, run
from synthetic_scenes import look_at_camera


def test_remove_edges_keeps_the_inside_of_a_square():
    mask = np.zeros((1, 9, 9), bool)
    mask[0, 1:8, 2:7] = True            # 7 rows x 5 columns
    one = remove_edges(mask, 1)
    expected = np.zeros_like(mask)
    expected[0, 2:7, 3:6] = True
    assert np.array_equal(one, expected)
    two = remove_edges(mask, 2)
    assert two.sum() == 3 and two[0, 3:6, 4].all()
    assert not remove_edges(mask, 3).any()
    assert remove_edges(mask, 0) is mask


def test_remove_edges_treats_the_image_border_as_an_edge_and_kills_isolated_pixels():
    mask = np.zeros((2, 6, 6), bool)
    mask[0] = True
    mask[1, 3, 3] = True
    out = remove_edges(mask, 1)
    assert out[0, 1:5, 1:5].all() and out[0].sum() == 16
    assert not out[1].any()


@pytest.mark.parametrize("width", [1, 2, 3])
def test_remove_edges_is_a_square_erosion(width):
    mask = np.random.default_rng(width).random((3, 20, 25)) > 0.15
    ref = ndi.minimum_filter(mask, size=(1, 2 * width + 1, 2 * width + 1), mode="constant", cval=False)
    assert np.array_equal(remove_edges(mask, width), ref)


def test_batcher_network_sorts_every_zero_one_input():
    pairs = batcher_pairs(8)
    for bits in range(256):
        v = [(bits >> k) & 1 for k in range(8)]
        for i, j in pairs:
            v[i], v[j] = min(v[i], v[j]), max(v[i], v[j])
        assert v == sorted(v)


@pytest.mark.parametrize("n", [9, 25, 49, 4])
def test_median_program_is_the_median(n):
    rng = np.random.default_rng(n)
    values = [rng.random(500).astype(np.float32) for _ in range(n)]
    expected = np.sort(np.stack(values), axis=0)[(n - 1) // 2]
    assert np.array_equal(run(*program(n, (), (n - 1) // 2), values)[0], expected)
    assert len(program(n, (), (n - 1) // 2)[0]) <= len(batcher_pairs(1 << (n - 1).bit_length()))


def test_known_sorted_runs_prune_comparators_and_sorting_sorts():
    chains = tuple(tuple(j * 5 + i for i in range(5)) for j in range(5))
    assert len(program(25, chains, 12)[0]) < len(program(25, (), 12)[0])
    rng = np.random.default_rng(1)
    values = [rng.random(300) for _ in range(7)]
    assert np.array_equal(np.stack(run(*program(7), values)), np.sort(np.stack(values), axis=0))


@pytest.mark.parametrize("size", [3, 5, 7])
def test_median_filter_matches_scipy_and_removes_a_spike(size):
    rng = np.random.default_rng(size)
    a = rng.random((2, 11, 13)).astype(np.float32)
    ref = ndi.median_filter(a, size=(1, size, size), mode="nearest")
    assert np.array_equal(filters.median(a, size), ref)
    flat = np.ones((1, 9, 9), np.float32)
    flat[0, 4, 4] = 100.0
    assert np.array_equal(filters.median(flat, size), np.ones_like(flat))
    channels = np.stack([a, 2 * a], axis=-1)
    assert np.array_equal(filters.median(channels, size)[..., 1], filters.median(2 * a, size))


def test_masked_gaussian_ignores_values_outside_the_mask():
    values = np.full((1, 7, 7), 5.0, np.float32)
    values[0, :, 4:] = 100.0            # "table" behind the object
    mask = np.zeros((1, 7, 7), bool)
    mask[0, :, :4] = True
    out = filters.masked_gaussian(values, mask, 5, 1.0)
    np.testing.assert_allclose(out[mask], 5.0, rtol=1e-6)
    # inside, it is an ordinary normalised 5x5 Gaussian
    ramp = np.tile(np.arange(7, dtype=np.float32), (1, 7, 1))
    inner = filters.masked_gaussian(ramp, np.ones_like(mask), 5, 1.0)
    np.testing.assert_allclose(inner[0, 2:5, 2:5], ramp[0, 2:5, 2:5], atol=1e-5)


def test_extend_fills_rings_with_the_mean_of_known_neighbours():
    values = np.zeros((1, 5, 5), np.float32)
    values[0, 2, 2] = 3.0
    mask = np.zeros((1, 5, 5), bool)
    mask[0, 2, 2] = True
    out = filters.extend(values, mask, 1)
    assert np.array_equal(out[0, 1:4, 1:4], np.full((3, 3), 3.0))
    assert not out[0, 0].any()
    assert (filters.extend(values, mask, 2) == 3.0).all()


def test_segmentation_window_agrees_with_the_points():
    camera = look_at_camera()
    rays = CameraRays.of(camera)
    box = Box((-0.2, -0.1, 0.01), (0.1, 0.15, 0.3))
    window = rays.range_window(box)
    rng = np.random.default_rng(0).uniform(0.3, 1.6, (2, camera.height, camera.width)).astype(np.float32)
    rng[0, :3] = np.nan
    pts = rays.points(rng)
    inside = np.all((pts > np.array(box.lower)) & (pts < np.array(box.upper)), axis=-1)
    mask = object_mask(rng, window)
    # identical up to float rounding exactly on the box's faces
    assert (mask != inside).mean() < 1e-3 and mask.sum() > 1000 and not mask[0, :3].any()


def test_crops_hold_every_masked_pixel():
    mask = np.zeros((3, 20, 30), bool)
    mask[0, 2:5, 3:9] = True
    mask[1, 15:20, 25:30] = True        # touches the image corner
    crops = Crops.around(mask, pad=2)
    assert crops.rows.shape == (3, 9) and crops.cols.shape == (3, 10)
    assert (crops.take(mask).sum(axis=(1, 2)) == mask.sum(axis=(1, 2))).all()
    img = np.arange(20 * 30).reshape(1, 20, 30).repeat(3, 0)
    assert crops.take(img)[1, -1, -1] == img[1, 19, 29]

