"""Synthetic range images of known geometry, and tiny shards with the real contract.

Scenes are a table top (z = 0 in the table frame) plus simple solids, rendered by
analytic ray casting in numpy along the rays of an ``aff.data.CameraModel``. Other
test modules may use this helper: nothing here imports the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pyarrow as pa

from aff.data import range_codec
from aff.data.atomic import write_parquet
from aff.data.camera_model import CameraModel, look_at
from aff.data.shards import ACTIONS, OBJECT_TYPES, SHARD_SCHEMA, shard_metadata
from aff.perception.params import PerceptionParams

# like the simulator's default camera: behind the robot, looking down at the table
EYE = (-0.70, 0.0, 0.62)
TARGET = (0.02, 0.0, 0.0)


def perception_params(**changes) -> PerceptionParams:
    """The configured perception parameters (aff.schema's defaults), with ``changes`` (read from
    the process's one composition of the smoke experiment: a composition takes 0.15 s)."""
    import aff.config

    return replace(PerceptionParams.from_config(aff.config.composed("smoke").perception), **changes)


def look_at_camera(eye=EYE, target=TARGET, width: int = 176, height: int = 144,
                   model: str = "equiangular", angular_resolution_deg: float = 0.23) -> CameraModel:
    """A camera at ``eye`` looking at ``target`` (table frame), image x to the right."""
    kw = dict(width=width, height=height, model=model, angular_resolution_deg=angular_resolution_deg,
              T_table_camera=look_at(eye, target))
    if model == "pinhole":
        f = 1.0 / np.tan(np.radians(angular_resolution_deg))
        kw.update(fx=f, fy=f, cx=(width - 1) / 2, cy=(height - 1) / 2)
    return CameraModel(**kw)


# ---------------------------------------------------------------- solids: ray -> range


@dataclass(frozen=True)
class Table:
    """The table top z = 0 over a rectangle; nothing beyond it (so nothing is hit there)."""
    x_min: float = -0.65
    x_max: float = 0.30
    y_min: float = -0.40
    y_max: float = 0.40

    def hit(self, o, d):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -o[2] / d[..., 2]
        p = o + t[..., None] * d
        ok = (t > 0) & (p[..., 0] >= self.x_min) & (p[..., 0] <= self.x_max) \
            & (p[..., 1] >= self.y_min) & (p[..., 1] <= self.y_max)
        return np.where(ok, t, np.inf)


@dataclass(frozen=True)
class Plane:
    """An unbounded plane through ``point`` with normal ``normal``."""
    point: tuple[float, float, float]
    normal: tuple[float, float, float]

    def hit(self, o, d):
        n = np.asarray(self.normal, float)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((np.asarray(self.point) - o) @ n) / (d @ n)
        return np.where(t > 0, t, np.inf)


@dataclass(frozen=True)
class Sphere:
    center: tuple[float, float, float]
    radius: float

    def hit(self, o, d):
        oc = o - np.asarray(self.center)
        b = d @ oc
        disc = b * b - (oc @ oc - self.radius ** 2)
        t = -b - np.sqrt(np.maximum(disc, 0.0))
        return np.where((disc >= 0) & (t > 0), t, np.inf)


@dataclass(frozen=True)
class Cylinder:
    """Upright cylinder at (x, y) from z = base to z = base + height."""
    x: float
    y: float
    radius: float
    height: float
    base: float = 0.0

    def hit(self, o, d):
        ox, oy = o[0] - self.x, o[1] - self.y
        dx, dy = d[..., 0], d[..., 1]
        a = dx * dx + dy * dy
        b = ox * dx + oy * dy
        c = ox * ox + oy * oy - self.radius ** 2
        disc = b * b - a * c
        with np.errstate(divide="ignore", invalid="ignore"):
            t_side = (-b - np.sqrt(np.maximum(disc, 0.0))) / a
            z = o[2] + t_side * d[..., 2]
            top = self.base + self.height
            t_side = np.where((disc >= 0) & (t_side > 0) & (z >= self.base) & (z <= top), t_side, np.inf)
            t_cap = (top - o[2]) / d[..., 2]
        px, py = ox + t_cap * dx, oy + t_cap * dy
        t_cap = np.where((t_cap > 0) & (px * px + py * py <= self.radius ** 2), t_cap, np.inf)
        return np.minimum(t_side, t_cap)


@dataclass(frozen=True)
class Box:
    """Axis-aligned box (table frame)."""
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    def hit(self, o, d):
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (np.asarray(self.lower) - o) / d
            t2 = (np.asarray(self.upper) - o) / d
        t_near = np.nan_to_num(np.minimum(t1, t2), nan=-np.inf).max(axis=-1)
        t_far = np.nan_to_num(np.maximum(t1, t2), nan=np.inf).min(axis=-1)
        return np.where((t_near <= t_far) & (t_near > 0), t_near, np.inf)


def render(camera: CameraModel, solids, table: Table | None = Table(), noise_sigma_m: float = 0.0,
           rng: np.random.Generator | None = None) -> np.ndarray:
    """(H, W) float64 range in metres of the first hit along each ray, NaN where none."""
    T = camera.transform
    o = T[:3, 3]
    d = camera.ray_directions() @ T[:3, :3].T
    t = np.full(d.shape[:2], np.inf)
    for solid in ([table] if table is not None else []) + list(solids):
        t = np.minimum(t, solid.hit(o, d))
    out = np.where(np.isfinite(t), t, np.nan)
    if noise_sigma_m > 0:
        out = out + (rng or np.random.default_rng(0)).normal(0.0, noise_sigma_m, out.shape)
    return out


# ---------------------------------------------------------------- tiny shards


def solid_of(object_type: str, x: float, y: float):
    """A simple stand-in solid per object type, resting on the table at (x, y)."""
    kind, size = object_type.split("_")[0], object_type.rsplit("_", 1)[-1]
    s = 1.0 if size == "small" else 2.0
    if kind == "ball":
        return Sphere((x, y, 0.03 * s), 0.03 * s)
    if kind == "cylinder":
        return Cylinder(x, y, 0.025 * s, 0.08 * s)
    if kind == "box":
        h = 0.03 * s
        return Box((x - h, y - h, 0.0), (x + h, y + h, 2 * h))
    return Cylinder(x, y, 0.045, 0.15)  # pitcher, without its handle


def synthetic_rows(n: int, camera: CameraModel, seed: int = 0, shard: int = 0,
                   first_id: int = 0) -> list[dict]:
    """``n`` interactions in shard-contract form: random type, place and action; a push
    moves the object 8 cm, a lift raises it 10 cm, a pushed ball rolls off the table."""
    rng = np.random.default_rng(seed)
    moves = {"push_left": (0, 0.08, 0), "push_right": (0, -0.08, 0), "push_forward": (0.08, 0, 0), "lift": (0, 0, 0.10)}
    rows = []
    for k in range(n):
        obj = OBJECT_TYPES[k % len(OBJECT_TYPES)]
        action = ACTIONS[(k // len(OBJECT_TYPES)) % len(ACTIONS)]
        x, y = rng.uniform(-0.1, 0.1), rng.uniform(-0.14, 0.14)
        before = solid_of(obj, x, y)
        dx, dy, dz = moves[action]
        gone = obj.startswith("ball") and action != "lift"
        after = [] if gone else [_lifted(solid_of(obj, x + dx, y + dy), dz)]
        z0 = 0.03
        rows.append({
            "interaction_id": first_id + k, "shard": shard, "seed": seed * 1000 + k, "action": action,
            "range_before": range_codec.encode(render(camera, [before]), camera),
            "range_after": range_codec.encode(render(camera, after), camera),
            "object_type": obj, "object_size": [0.06, 0.06, 0.06], "object_mass": 0.1,
            "pose_before": [x, y, z0, 0.0, 0.0, 0.0, 1.0],
            "pose_after": [x + dx, y + dy, (-1.0 if gone else z0 + dz), 0.0, 0.0, 0.0, 1.0],
        })
    return rows


def _lifted(solid, dz: float):
    """The solid raised by dz (a lifted object, held in the air)."""
    if dz == 0:
        return solid
    if isinstance(solid, Sphere):
        return Sphere((solid.center[0], solid.center[1], solid.center[2] + dz), solid.radius)
    if isinstance(solid, Box):
        return Box((solid.lower[0], solid.lower[1], solid.lower[2] + dz), (solid.upper[0], solid.upper[1], solid.upper[2] + dz))
    return Cylinder(solid.x, solid.y, solid.radius, solid.height, solid.base + dz)


def write_synthetic_shard(path: str | Path, camera: CameraModel, rows: list[dict],
                          metadata: dict[bytes, bytes] | None = None) -> Path:
    """Write ``rows`` as a contract shard (camera model in the metadata unless overridden)."""
    table = pa.Table.from_pylist(rows, schema=SHARD_SCHEMA)
    meta = shard_metadata(camera, "synthetic", {"aff": "test"}) if metadata is None else metadata
    write_parquet(table.replace_schema_metadata(meta), path)
    return Path(path)
