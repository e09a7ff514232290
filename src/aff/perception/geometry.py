"""Range images -> 3-D points in the table frame, and the per-pixel range window in which
a ray's first hit lies inside the workspace box.

Both depend only on the camera, so they are computed once per camera and applied to a
whole batch of images with a couple of multiply-adds or comparisons per pixel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aff.data.camera_model import CameraModel


@dataclass(frozen=True)
class Box:
    """Axis-aligned box in the table frame, metres."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]


@dataclass(frozen=True)
class CameraRays:
    """A camera's rays in the table frame."""

    origin: np.ndarray      # (3,) camera centre, float64
    directions: np.ndarray  # (H, W, 3) unit ray directions, float32

    @classmethod
    def of(cls, camera: CameraModel) -> "CameraRays":
        T = camera.transform
        dirs = camera.ray_directions() @ T[:3, :3].T
        return cls(origin=T[:3, 3].copy(), directions=dirs.astype(np.float32))

    def points(self, range_m: np.ndarray, rows: np.ndarray | None = None,
               cols: np.ndarray | None = None) -> np.ndarray:
        """(N, h, w) ranges -> (N, h, w, 3) float32 points; NaN ranges give NaN points.

        ``rows`` (N, h) and ``cols`` (N, w) say which image pixels a cropped stack holds.
        """
        if rows is None:
            dirs = self.directions[None]
        else:
            dirs = self.directions[rows[:, :, None], cols[:, None, :]]
        return self.origin.astype(np.float32) + range_m[..., None] * dirs

    def range_window(self, box: Box) -> tuple[np.ndarray, np.ndarray]:
        """Per pixel (t_enter, t_exit), float32 (H, W): a hit at range t is inside ``box``
        exactly when t_enter < t < t_exit (slab method; empty windows have t_enter >= t_exit).
        """
        o = self.origin[None, None, :]
        d = self.directions.astype(np.float64)
        lo, hi = np.asarray(box.lower, float), np.asarray(box.upper, float)
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (lo - o) / d, (hi - o) / d
        # a ray parallel to a slab is inside it everywhere or nowhere
        parallel = d == 0
        inside = (o >= lo) & (o <= hi)
        t_near = np.where(parallel, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
        t_far = np.where(parallel, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
        enter = np.maximum(t_near.max(axis=-1), 0.0)
        exit_ = t_far.min(axis=-1)
        return enter.astype(np.float32), exit_.astype(np.float32)
