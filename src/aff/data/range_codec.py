"""Lossless compact storage of range images.

A range image (metres, NaN where a ray hit nothing) is quantised to integer units of
``CameraModel.range_unit_m`` (1 mm by default: ten times finer than the paper's 1 cm
accuracy), 0 meaning "no hit", then each row is delta-encoded with uint16 wrap-around.
Neighbouring pixels see nearby surfaces, so the deltas are small and Parquet's zstd
packs them far better than the raw values; decoding is an exact inverse.
"""

from __future__ import annotations

import numpy as np

from aff.data.camera_model import CameraModel

_MAX_UNITS = np.iinfo(np.uint16).max


def quantize(range_m: np.ndarray, camera: CameraModel) -> np.ndarray:
    """Metres (NaN = no hit) -> uint16 units with ``camera.invalid_value`` for no hit."""
    units = np.rint(np.asarray(range_m, dtype=np.float64) / camera.range_unit_m)
    valid = np.isfinite(units) & (units > 0) & (units <= _MAX_UNITS)
    out = np.full(units.shape, camera.invalid_value, dtype=np.uint16)
    out[valid] = units[valid].astype(np.uint16)
    return out


def encode(range_m: np.ndarray, camera: CameraModel) -> bytes:
    """Encode one (H, W) range image in metres to bytes."""
    if range_m.shape != (camera.height, camera.width):
        raise ValueError(
            f"range image has shape {range_m.shape}, camera expects {(camera.height, camera.width)}"
        )
    q = quantize(range_m, camera)
    delta = np.diff(q, axis=1, prepend=np.zeros((q.shape[0], 1), dtype=np.uint16))
    return delta.astype("<u2").tobytes()


def decode_units(blob: bytes, camera: CameraModel) -> np.ndarray:
    """Bytes -> (H, W) uint16 range units (exact inverse of :func:`encode`'s quantisation)."""
    expected = camera.height * camera.width * 2
    if len(blob) != expected:
        raise ValueError(
            f"range blob has {len(blob)} bytes, expected {expected} for a "
            f"{camera.width}x{camera.height} uint16 image"
        )
    delta = np.frombuffer(blob, dtype="<u2").reshape(camera.height, camera.width)
    return np.cumsum(delta, axis=1, dtype=np.uint16)


def decode(blob: bytes, camera: CameraModel) -> np.ndarray:
    """Bytes -> (H, W) float32 range in metres, NaN where the ray hit nothing."""
    return _metres(decode_units(blob, camera), camera)


def decode_many(blobs: list[bytes], camera: CameraModel) -> np.ndarray:
    """A list of blobs -> (N, H, W) float32 metres; vectorised over the batch."""
    expected = camera.height * camera.width * 2
    bad = [i for i, b in enumerate(blobs) if len(b) != expected]
    if bad:
        raise ValueError(f"range blob {bad[0]} has {len(blobs[bad[0]])} bytes, expected {expected}")
    delta = np.frombuffer(b"".join(blobs), dtype="<u2").reshape(len(blobs), camera.height, camera.width)
    return _metres(np.cumsum(delta, axis=2, dtype=np.uint16), camera)


def _metres(units: np.ndarray, camera: CameraModel) -> np.ndarray:
    """uint16 range units -> float32 metres, NaN where ``camera.invalid_value``."""
    out = units.astype(np.float32) * np.float32(camera.range_unit_m)
    out[units == camera.invalid_value] = np.nan
    return out
