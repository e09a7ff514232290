"""The featurize stage: shards -> ``features.parquet`` (contract in aff.data.features).

All shards are checked (readable Parquet, contract columns and types, camera model,
known actions and object types, unique interaction ids) before any is featurized, so a
bad shard costs no work; then shards are read one at a
time and their range images featurized in batches, so memory stays bounded by a shard.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pyarrow as pa
from tqdm import tqdm

from aff.data import range_codec
from aff.data.atomic import write_parquet
from aff.data.features import STATES, feature_names
from aff.data.shards import ACTIONS, OBJECT_TYPES, ShardError, read_shard, validate_shard
from aff.perception.object_features import ObjectFeaturizer
from aff.perception.params import PerceptionParams
from aff.perception.split import split_labels

FEATURE_DTYPE = pa.float32()
POSE_PARTS = ("x", "y", "z", "qx", "qy", "qz", "qw")
META_PERCEPTION = b"aff.perception"


def features_schema(n_bins: int) -> pa.Schema:
    """Column names and types of the features file, in order."""
    fields = [pa.field("interaction_id", pa.int64(), nullable=False),
              pa.field("action", pa.string(), nullable=False),
              pa.field("split", pa.string(), nullable=False)]
    names = feature_names(n_bins)
    fields += [pa.field(f"{state}_{f}", FEATURE_DTYPE, nullable=False) for state in STATES for f in names]
    fields += [pa.field("object_type", pa.string(), nullable=False)]
    fields += [pa.field(f"object_size_{i}", pa.float32(), nullable=False) for i in range(3)]
    fields += [pa.field("object_mass", pa.float32(), nullable=False)]
    fields += [pa.field(f"pose_{when}_{part}", pa.float64(), nullable=False)
               for when in ("before", "after") for part in POSE_PARTS]
    fields += [pa.field("shard", pa.int32(), nullable=False), pa.field("seed", pa.int64(), nullable=False)]
    return pa.schema(fields)


def featurize_shards(shard_paths: list[str | os.PathLike], features_path: str | os.PathLike,
                     params: PerceptionParams, test_fraction: float, seed: int,
                     batch_size: int = 512) -> pa.Table:
    """Featurize every interaction of ``shard_paths`` and write ``features_path`` atomically."""
    if not shard_paths:
        raise ValueError("no shards to featurize")
    total = _check_shards(shard_paths)
    parts = []
    with tqdm(total=total, desc="featurize", unit="interaction", file=sys.stderr) as bar:
        for path in shard_paths:
            parts.append(_featurize_shard(Path(path), params, batch_size, bar))
    columns = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    columns["split"] = split_labels(columns["interaction_id"], columns["action"], columns["object_type"],
                                    test_fraction, seed)
    schema = features_schema(params.n_bins).with_metadata(
        {META_PERCEPTION: json.dumps(asdict(params), sort_keys=True).encode()})
    table = pa.table({f.name: pa.array(columns[f.name], type=f.type) for f in schema}, schema=schema)
    write_parquet(table, features_path)
    return table


def _check_shards(shard_paths) -> int:
    """Everything about the shards that can be checked without their range images;
    returns the number of interactions."""
    ids = []
    for path in shard_paths:
        validate_shard(path)
        table, _ = read_shard(path, columns=["interaction_id", "action", "object_type"])
        _check_values(table, "action", ACTIONS, path)
        _check_values(table, "object_type", OBJECT_TYPES, path)
        ids.append(table["interaction_id"].to_numpy())
    unique, counts = np.unique(np.concatenate(ids), return_counts=True)
    if (counts > 1).any():
        raise ShardError(f"interaction_id {int(unique[counts > 1][0])} occurs more than once "
                         f"across the shards {[str(p) for p in shard_paths]}")
    return int(counts.sum())


def _featurize_shard(path: Path, params: PerceptionParams, batch_size: int, bar: tqdm) -> dict[str, np.ndarray]:
    table, camera = read_shard(path)
    featurizer = ObjectFeaturizer(camera, params)
    n = table.num_rows
    init = np.empty((n, featurizer.n_features), dtype=np.float32)
    final = np.empty_like(init)
    for lo in range(0, n, batch_size):
        hi = min(n, lo + batch_size)
        init[lo:hi] = featurizer(_decode(table, "range_before", lo, hi, camera, path))
        final[lo:hi] = featurizer(_decode(table, "range_after", lo, hi, camera, path))
        bar.update(hi - lo)
    out = {"interaction_id": table["interaction_id"].to_numpy(),
           "action": np.asarray(table["action"].to_pylist(), dtype=object),
           "object_type": np.asarray(table["object_type"].to_pylist(), dtype=object),
           "object_mass": table["object_mass"].to_numpy(),
           "shard": table["shard"].to_numpy(), "seed": table["seed"].to_numpy()}
    names = feature_names(params.n_bins)
    for state, values in zip(STATES, (init, final, final - init)):
        for k, name in enumerate(names):
            out[f"{state}_{name}"] = values[:, k]
    size = _fixed_list(table, "object_size", 3)
    for i in range(3):
        out[f"object_size_{i}"] = size[:, i]
    for when in ("before", "after"):
        pose = _fixed_list(table, f"pose_{when}", len(POSE_PARTS))
        for i, part in enumerate(POSE_PARTS):
            out[f"pose_{when}_{part}"] = pose[:, i]
    return out


def _decode(table: pa.Table, column: str, lo: int, hi: int, camera, path: Path) -> np.ndarray:
    blobs = table[column].slice(lo, hi - lo).to_pylist()
    try:
        return range_codec.decode_many(blobs, camera)
    except ValueError as exc:
        raise ShardError(f"{path}: column {column!r}, rows {lo}..{hi - 1}: {exc}") from exc


def _fixed_list(table: pa.Table, column: str, width: int) -> np.ndarray:
    values = table[column].combine_chunks()
    return values.flatten().to_numpy(zero_copy_only=False).reshape(-1, width)


def _check_values(table: pa.Table, column: str, allowed: tuple[str, ...], path: Path) -> None:
    bad = sorted(set(table[column].unique().to_pylist()) - set(allowed))
    if bad:
        raise ShardError(f"{path}: column {column!r} has values {bad}, expected one of {list(allowed)}")
