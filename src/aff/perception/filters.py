"""Noise reduction on the object's values: median, then Gaussian (paper, section 3).

Only the object's own pixels (after edge removal) may shape the result, or the table
behind the object would bleed into its surface. The Gaussian is therefore a normalised
convolution over the object's pixels, and before the median the object's values are
extended outward by the median's radius (each new pixel the mean of its known
neighbours), so a median window at the object's rim sees object values only. The
median runs as selection networks (aff.perception.sorting_network).

Values are (N, h, w) or (N, h, w, C) stacks, masks (N, h, w); every image and every
channel is filtered separately.
"""

from __future__ import annotations

import numpy as np
import scipy.ndimage as ndi

from aff.perception.sorting_network import window_median


def extend(values: np.ndarray, mask: np.ndarray, depth: int) -> np.ndarray:
    """Copy of ``values`` whose values outside ``mask`` but within ``depth`` pixels of it
    are filled outward ring by ring with the mean of their already known 8-neighbours."""
    channels = (1,) * (values.ndim - 3)
    known = mask.astype(np.float32, copy=False)
    out = np.where(_expand(mask, channels), values, 0.0).astype(np.float32, copy=False)
    for _ in range(depth):
        total = ndi.uniform_filter(out, size=(1, 3, 3) + channels, mode="constant")
        count = ndi.uniform_filter(known, size=(1, 3, 3), mode="constant")
        new = (count > 1e-6) & (known == 0)
        out = np.where(_expand(new, channels), total / _expand(np.maximum(count, 1e-6), channels), out)
        known = np.where(new, np.float32(1), known)
    return out


def median(values: np.ndarray, size: int) -> np.ndarray:
    """size x size median, borders extended by their nearest pixel (size 1: unchanged)."""
    if size == 1:
        return values
    r = size // 2
    return window_median(np.pad(values, ((0, 0), (r, r), (r, r)) + ((0, 0),) * (values.ndim - 3), mode="edge"), size)


def masked_gaussian(values: np.ndarray, mask: np.ndarray, size: int, sigma: float) -> np.ndarray:
    """Gaussian (window size x size, std ``sigma`` pixels) of the values under ``mask``,
    renormalised by the mask's own weight; values outside ``mask`` are meaningless."""
    if size == 1:
        return values
    r = size // 2
    channels = (1,) * (values.ndim - 3)
    no = (0,) * len(channels)
    den = ndi.gaussian_filter(mask.astype(np.float32), sigma=(0, sigma, sigma), radius=(0, r, r), mode="constant")
    num = ndi.gaussian_filter(np.where(_expand(mask, channels), values, 0.0).astype(np.float32, copy=False),
                              sigma=(0, sigma, sigma) + no, radius=(0, r, r) + no, mode="constant")
    return num / _expand(np.maximum(den, 1e-6), channels)


def _expand(a: np.ndarray, channels: tuple[int, ...]) -> np.ndarray:
    return a.reshape(a.shape + channels)
