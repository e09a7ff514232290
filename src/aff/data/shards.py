"""The shard contract: one Parquet file per simulation shard, one row per interaction.

Learning never reads the ground-truth columns (``object_*``, ``pose_*``); they exist so
that evaluation can score what was learned without labels.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from aff.data.camera_model import CameraModel

ACTIONS = ("push_left", "push_right", "push_forward", "lift")
OBJECT_TYPES = (
    "ball_small",
    "ball_large",
    "cylinder_small",
    "cylinder_large",
    "box_small",
    "box_large",
    "pitcher",
)

SHARD_SCHEMA = pa.schema(
    [
        pa.field("interaction_id", pa.int64(), nullable=False),
        pa.field("shard", pa.int32(), nullable=False),
        pa.field("seed", pa.int64(), nullable=False),
        pa.field("action", pa.string(), nullable=False),
        # range images, encoded by aff.data.range_codec
        pa.field("range_before", pa.binary(), nullable=False),
        pa.field("range_after", pa.binary(), nullable=False),
        # ground truth (never read by learning)
        pa.field("object_type", pa.string(), nullable=False),
        # type-specific dimensions in metres, documented in aff.sim.objects
        pa.field("object_size", pa.list_(pa.float32(), 3), nullable=False),
        pa.field("object_mass", pa.float32(), nullable=False),
        # table frame: x, y, z (m), quaternion qx, qy, qz, qw
        pa.field("pose_before", pa.list_(pa.float64(), 7), nullable=False),
        pa.field("pose_after", pa.list_(pa.float64(), 7), nullable=False),
    ]
)

META_CAMERA = b"aff.camera"
META_CONFIG_HASH = b"aff.config_hash"
META_VERSIONS = b"aff.versions"


class ShardError(ValueError):
    """A shard file that does not honour the contract; the message names file and column."""


def shard_metadata(camera: CameraModel, config_hash: str, versions: dict[str, str]) -> dict[bytes, bytes]:
    return {
        META_CAMERA: camera.to_json().encode(),
        META_CONFIG_HASH: config_hash.encode(),
        META_VERSIONS: json.dumps(versions, sort_keys=True).encode(),
    }


def _camera(pf: pq.ParquetFile, path: str | os.PathLike) -> CameraModel:
    meta = pf.schema_arrow.metadata or {}
    if META_CAMERA not in meta:
        raise ShardError(f"{path}: no camera model in the Parquet metadata (key {META_CAMERA.decode()!r})")
    try:
        return CameraModel.from_json(meta[META_CAMERA])
    except (ValueError, TypeError, KeyError) as exc:
        raise ShardError(f"{path}: camera model in the metadata is invalid: {exc}") from exc


def validate_shard(path: str | os.PathLike, columns: list[str] | None = None) -> CameraModel:
    """Check one shard without reading its data: a Parquet file whose contract columns
    (or just ``columns``) are present with their types, and a camera model in its
    metadata. Returns the camera model."""
    pf = _open(path)
    _check_schema(pf, path, columns)
    return _camera(pf, path)


def read_shard(path: str | os.PathLike, columns: list[str] | None = None) -> tuple[pa.Table, CameraModel]:
    """Read and validate one shard: every contract column present with its type."""
    pf = _open(path)
    _check_schema(pf, path, columns)
    camera = _camera(pf, path)
    try:
        table = pf.read(columns=columns)
    except (OSError, pa.ArrowException) as exc:
        raise ShardError(f"{path}: cannot read the data ({exc})") from exc
    return table, camera


def _check_schema(pf: pq.ParquetFile, path: str | os.PathLike, columns: list[str] | None) -> None:
    schema = pf.schema_arrow
    for field in SHARD_SCHEMA:
        if columns is not None and field.name not in columns:
            continue
        if field.name not in schema.names:
            raise ShardError(f"{path}: column {field.name!r} missing (expected type {field.type})")
        actual = schema.field(field.name).type
        if actual != field.type:
            raise ShardError(f"{path}: column {field.name!r} has type {actual}, expected {field.type}")


def _open(path: str | os.PathLike) -> pq.ParquetFile:
    path = Path(path)
    if not path.is_file():
        raise ShardError(f"{path}: shard file does not exist; run the simulate stage first")
    try:
        return pq.ParquetFile(path)
    except (OSError, pa.ArrowException) as exc:
        raise ShardError(f"{path}: not a readable Parquet file ({exc})") from exc
