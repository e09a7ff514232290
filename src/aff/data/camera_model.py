"""The range camera's geometry, shared by the simulator (which casts its rays) and
perception (which turns ranges back into 3-D points). Stored as JSON in every shard's
Parquet metadata so that a range image is interpretable without the code that made it.

Frames
------
camera: x right, y down, z forward (optical axis), metres.
table:  origin on the table top in front of the robot, x longitudinal (away from the
        robot), y lateral (to the robot's left), z vertical (up), metres.

Models
------
``equiangular``: the paper's camera (Fig. 3) -- rays leave the centre at fixed angular
steps. Pixel (r, c) has azimuth ``(c - (W-1)/2) * res`` about the camera y axis and
elevation ``(r - (H-1)/2) * res`` about the camera x axis.
``pinhole``: rays through a pinhole with intrinsics fx, fy, cx, cy (pixels); what a real
time-of-flight camera gives after lens calibration.

A range value is the distance along the pixel's ray from the camera centre to the first
surface hit (not the z-depth).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

import numpy as np

MODELS = ("equiangular", "pinhole")


def look_at(eye, target) -> tuple[tuple[float, ...], ...]:
    """``T_table_camera`` of a camera at ``eye`` looking at ``target`` (table frame), its
    image x to the right and y down (``target`` not straight below or above ``eye``)."""
    eye = np.asarray(eye, dtype=float)
    z = np.asarray(target, dtype=float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])      # camera right
    x /= np.linalg.norm(x)
    y = np.cross(z, x)                     # camera down
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye
    return tuple(tuple(float(v) for v in row) for row in T)


@dataclass(frozen=True)
class CameraModel:
    width: int
    height: int
    model: str = "equiangular"
    angular_resolution_deg: float = 0.23
    # pinhole intrinsics, pixels (ignored by the equiangular model)
    fx: float | None = None
    fy: float | None = None
    cx: float | None = None
    cy: float | None = None
    # 4x4 row-major homogeneous transform: p_table = T_table_camera @ p_camera
    T_table_camera: tuple[tuple[float, ...], ...] = field(
        default=((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    )
    # how range values are stored: integer units per metre and the value for "no hit"
    range_unit_m: float = 0.001
    invalid_value: int = 0
    noise_variance_cm2: float = 0.0

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"camera model {self.model!r} unknown; expected one of {MODELS}")
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"camera resolution must be positive, got {self.width}x{self.height}")
        if self.model == "equiangular" and not self.angular_resolution_deg > 0:
            raise ValueError(f"angular_resolution_deg must be > 0, got {self.angular_resolution_deg}")
        if self.model == "pinhole" and None in (self.fx, self.fy, self.cx, self.cy):
            raise ValueError("pinhole camera needs fx, fy, cx, cy")
        T = np.asarray(self.T_table_camera, dtype=float)
        if T.shape != (4, 4):
            raise ValueError(f"T_table_camera must be 4x4, got shape {T.shape}")
        if self.noise_variance_cm2 < 0:
            raise ValueError(f"noise_variance_cm2 must be >= 0, got {self.noise_variance_cm2}")

    @property
    def transform(self) -> np.ndarray:
        return np.asarray(self.T_table_camera, dtype=float)

    def ray_directions(self) -> np.ndarray:
        """Unit ray directions in the camera frame, shape (H, W, 3)."""
        rows = np.arange(self.height, dtype=float)
        cols = np.arange(self.width, dtype=float)
        if self.model == "equiangular":
            res = np.deg2rad(self.angular_resolution_deg)
            az = (cols - (self.width - 1) / 2.0) * res
            el = (rows - (self.height - 1) / 2.0) * res
            el_g, az_g = np.meshgrid(el, az, indexing="ij")
            d = np.stack(
                [np.cos(el_g) * np.sin(az_g), np.sin(el_g), np.cos(el_g) * np.cos(az_g)], axis=-1
            )
        else:
            r_g, c_g = np.meshgrid(rows, cols, indexing="ij")
            d = np.stack(
                [(c_g - self.cx) / self.fx, (r_g - self.cy) / self.fy, np.ones_like(r_g)], axis=-1
            )
            d /= np.linalg.norm(d, axis=-1, keepdims=True)
        return d

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str | bytes) -> "CameraModel":
        data = json.loads(text)
        data["T_table_camera"] = tuple(tuple(float(v) for v in row) for row in data["T_table_camera"])
        return cls(**data)
