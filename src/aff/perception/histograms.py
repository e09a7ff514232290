"""The 2 x n_bins shape features: normalised histograms of the normals' angles.

Bins are equal-width over each angle's whole range: polar over [0, 90] degrees and
azimuth over [0, 180] degrees (18 bins: 5 and 10 degrees wide). Bin i holds
[i*width, (i+1)*width); the last bin also holds the top of the range. Each histogram
sums to 1 over an image's normals; an image without normals gets all zeros.
"""

from __future__ import annotations

import numpy as np

POLAR_RANGE_DEG = 90.0
AZIMUTH_RANGE_DEG = 180.0


def bin_index(angle_deg: np.ndarray, angle_range_deg: float, n_bins: int) -> np.ndarray:
    """Bin of each angle in [0, angle_range_deg]."""
    idx = np.floor(angle_deg * (n_bins / angle_range_deg)).astype(np.int64)
    return np.clip(idx, 0, n_bins - 1)


def angle_histograms(polar: np.ndarray, azimuth: np.ndarray, valid: np.ndarray, n_bins: int) -> np.ndarray:
    """Per image of an (N, h, w) stack: [polar histogram, azimuth histogram], (N, 2*n_bins) float32."""
    n_images = valid.shape[0]
    image = np.broadcast_to(np.arange(n_images)[:, None, None], valid.shape)[valid]
    out = np.zeros((n_images, 2 * n_bins), dtype=np.float64)
    for k, (angle, angle_range) in enumerate(((polar, POLAR_RANGE_DEG), (azimuth, AZIMUTH_RANGE_DEG))):
        flat = image * n_bins + bin_index(angle[valid], angle_range, n_bins)
        out[:, k * n_bins:(k + 1) * n_bins] = np.bincount(flat, minlength=n_images * n_bins).reshape(n_images, n_bins)
    totals = out[:, :n_bins].sum(axis=1, keepdims=True)
    out /= np.maximum(totals, 1)
    return out.astype(np.float32)
