"""aff.data.range_codec: lossless at the camera's unit, NaN <-> invalid, shape checks."""

import numpy as np
import pytest

from aff.data.camera_model import CameraModel
from aff.data.range_codec import decode, decode_many, decode_units, encode, quantize

CAM = CameraModel(width=17, height=11)


def _image(rng):
    r = rng.uniform(0.3, 2.5, size=(CAM.height, CAM.width))
    r[rng.random(r.shape) < 0.2] = np.nan
    return r


def test_round_trip_is_exact_at_the_unit():
    rng = np.random.default_rng(0)
    img = _image(rng)
    out = decode(encode(img, CAM), CAM)
    assert np.array_equal(np.isnan(out), np.isnan(img))
    valid = ~np.isnan(img)
    # rounding to 1 mm: error at most half a unit (plus float32 representation)
    assert np.max(np.abs(out[valid] - img[valid])) <= CAM.range_unit_m / 2 + 1e-6
    assert np.array_equal(decode_units(encode(img, CAM), CAM), quantize(img, CAM))


def test_re_encoding_decoded_data_is_identity():
    rng = np.random.default_rng(1)
    blob = encode(_image(rng), CAM)
    assert encode(decode(blob, CAM).astype(np.float64), CAM) == blob


def test_out_of_range_values_become_invalid():
    img = np.full((CAM.height, CAM.width), 1.0)
    img[0, 0], img[0, 1], img[0, 2] = -1.0, 100.0, np.inf   # 100 m > uint16 mm
    units = decode_units(encode(img, CAM), CAM)
    assert units[0, 0] == units[0, 1] == units[0, 2] == CAM.invalid_value
    assert units[0, 3] == 1000


def test_decode_many_matches_decode():
    rng = np.random.default_rng(2)
    blobs = [encode(_image(rng), CAM) for _ in range(5)]
    many = decode_many(blobs, CAM)
    for blob, img in zip(blobs, many):
        np.testing.assert_array_equal(decode(blob, CAM), img)


def test_shape_and_length_errors():
    with pytest.raises(ValueError, match="shape"):
        encode(np.zeros((3, 3)), CAM)
    with pytest.raises(ValueError, match="bytes"):
        decode(b"\x00" * 10, CAM)
    with pytest.raises(ValueError, match="blob 1"):
        decode_many([encode(np.ones((CAM.height, CAM.width)), CAM), b"\x00"], CAM)
