"""Surface normals by the paper's eq. (1) and their two angles.

N[r, c] = (d[r-n, c] - d[r, c]) x (d[r, c-n] - d[r, c]) with d the 3-D point of a pixel
in the table frame. Rows grow along the camera's y (down) and columns along its x
(right), so the two differences point up and left in the image and their cross product
points back towards the camera: normals of visible surfaces face the camera.

Angles, in degrees, read as the usual unsigned angles "between" a vector and a plane or
a vector and an axis:

* polar = angle between N and the x-z plane = atan2(|N_y|, hypot(N_x, N_z)), in [0, 90];
* azimuth = angle between N's projection on the x-z plane, (N_x, 0, N_z), and the z axis
  = atan2(|N_x|, N_z), in [0, 180] (0 for a normal along y, whose projection vanishes).

A horizontal surface (N along +z) has polar 0 and azimuth 0.
"""

from __future__ import annotations

import numpy as np


def normals(points: np.ndarray, valid: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, h, w, 3) points and their (N, h, w) validity -> eq. (1) normals (N, h, w, 3)
    and a mask of pixels whose normal exists: the pixel and both neighbours valid and
    the normal non-zero."""
    normal = np.zeros_like(points)
    ok = np.zeros(valid.shape, dtype=bool)
    if n >= points.shape[1] or n >= points.shape[2]:
        return normal, ok
    d = points[:, n:, n:]
    up = points[:, :-n, n:] - d
    left = points[:, n:, :-n] - d
    normal[:, n:, n:] = np.cross(up, left)
    ok[:, n:, n:] = valid[:, n:, n:] & valid[:, :-n, n:] & valid[:, n:, :-n]
    ok &= np.any(normal != 0, axis=-1)
    return normal, ok


def angles(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(..., 3) normals -> polar and azimuth angles in degrees (see module docstring)."""
    nx, ny, nz = normal[..., 0], normal[..., 1], normal[..., 2]
    polar = np.degrees(np.arctan2(np.abs(ny), np.hypot(nx, nz)))
    azimuth = np.degrees(np.arctan2(np.abs(nx), nz))
    return polar, azimuth
