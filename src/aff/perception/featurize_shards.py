"""The featurize stage: shards -> ``features.parquet`` (contract in aff.data.features).

Two steps, so that the work that grows with the data runs one job per shard:

- :func:`featurize_shard`: one shard's range images -> its rows of the features table
  without ``split`` (``features/<i>.parquet``). A shard is checked (readable Parquet,
  contract columns and types, camera model, known actions and object types, unique
  interaction ids) before any image is featurized; its images are featurized in batches.
- :func:`gather_features`: every shard's rows -> ``features.parquet``, with the split. The
  split is assigned over all rows at once (its test places are apportioned among the strata
  of the whole data set, aff.perception.split), which is why no shard can assign its own.
  Reading, concatenating and splitting only: no image is decoded.

:func:`featurize_shards` does both in one process (all shards checked before the first is
featurized), for tools that featurize outside the workflow; its table is the gathered one.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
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
SPLIT = "split"


def features_schema(n_bins: int) -> pa.Schema:
    """Column names and types of the features file, in order."""
    fields = [pa.field("interaction_id", pa.int64(), nullable=False),
              pa.field("action", pa.string(), nullable=False),
              pa.field(SPLIT, pa.string(), nullable=False)]
    names = feature_names(n_bins)
    fields += [pa.field(f"{state}_{f}", FEATURE_DTYPE, nullable=False) for state in STATES for f in names]
    fields += [pa.field("object_type", pa.string(), nullable=False)]
    fields += [pa.field(f"object_size_{i}", pa.float32(), nullable=False) for i in range(3)]
    fields += [pa.field("object_mass", pa.float32(), nullable=False)]
    fields += [pa.field(f"pose_{when}_{part}", pa.float64(), nullable=False)
               for when in ("before", "after") for part in POSE_PARTS]
    fields += [pa.field("shard", pa.int32(), nullable=False), pa.field("seed", pa.int64(), nullable=False)]
    return pa.schema(fields)


def shard_features_schema(n_bins: int) -> pa.Schema:
    """One shard's features file: the features file's columns but ``split``."""
    schema = features_schema(n_bins)
    return schema.remove(schema.get_field_index(SPLIT))


def _with_params(schema: pa.Schema, params: PerceptionParams) -> pa.Schema:
    return schema.with_metadata({META_PERCEPTION: json.dumps(asdict(params), sort_keys=True).encode()})


def featurize_shard(shard_path: str | os.PathLike, out_path: str | os.PathLike, params: PerceptionParams,
                    batch_size: int = 512) -> pa.Table:
    """Featurize one shard and write its rows (no split) to ``out_path`` atomically."""
    n = _check_shard(Path(shard_path)).size
    with tqdm(total=n, desc=f"featurize {Path(shard_path).name}", unit="interaction", file=sys.stderr) as bar:
        table = _shard_table(Path(shard_path), params, batch_size, bar)
    write_parquet(table, out_path)
    return table


def gather_features(shard_feature_paths: list[str | os.PathLike], features_path: str | os.PathLike,
                    test_fraction: float, seed: int) -> pa.Table:
    """Every shard's features (``featurize_shard``), in the given order, with the split over
    all of them -> ``features_path``, atomically. The shards must have been featurized with
    the same perception settings."""
    if not shard_feature_paths:
        raise ValueError("no shard features to gather")
    tables, first = [], None
    for path in shard_feature_paths:
        if not Path(path).is_file():
            raise ShardError(f"{path}: shard features file does not exist; run the featurize stage first")
        try:
            table = pq.read_table(path)
        except (OSError, pa.ArrowException) as exc:
            raise ShardError(f"{path}: not a readable shard features file ({exc})") from exc
        params = (table.schema.metadata or {}).get(META_PERCEPTION)
        if params is None:
            raise ShardError(f"{path}: no perception settings in its metadata (not written by featurize_shard)")
        if first is None:
            first = (path, params)
        elif params != first[1]:
            raise ShardError(f"{path}: featurized with the perception settings {params.decode()}, but {first[0]} "
                             f"with {first[1].decode()}; every shard must be featurized alike (featurize them again)")
        expected = shard_features_schema(json.loads(params)["n_bins"])
        if not table.schema.equals(expected, check_metadata=False):
            raise ShardError(f"{path}: columns {table.schema.names} are not the shard features contract "
                             f"{expected.names} (not written by featurize_shard)")
        tables.append(table)
    return _write_gathered(tables, features_path, test_fraction, seed)


def featurize_shards(shard_paths: list[str | os.PathLike], features_path: str | os.PathLike,
                     params: PerceptionParams, test_fraction: float, seed: int,
                     batch_size: int = 512) -> pa.Table:
    """Featurize every interaction of ``shard_paths`` and write ``features_path`` atomically:
    the table :func:`featurize_shard` and :func:`gather_features` write, in one process."""
    if not shard_paths:
        raise ValueError("no shards to featurize")
    total = _check_shards(shard_paths)
    with tqdm(total=total, desc="featurize", unit="interaction", file=sys.stderr) as bar:
        tables = [_shard_table(Path(path), params, batch_size, bar) for path in shard_paths]
    return _write_gathered(tables, features_path, test_fraction, seed)


def _write_gathered(tables: list[pa.Table], features_path, test_fraction: float, seed: int) -> pa.Table:
    """The shards' rows in order, the split assigned over all of them, as one table (one chunk
    per column, so the file is the same whatever the number of shards)."""
    schema = tables[0].schema
    rows = pa.concat_tables(tables).combine_chunks()
    _check_unique(rows["interaction_id"].to_numpy(), "across the shards")
    split = split_labels(rows["interaction_id"].to_numpy(), _strings(rows, "action"), _strings(rows, "object_type"),
                         test_fraction, seed)
    n_test = int((split == "test").sum())
    if n_test in (0, len(split)):
        raise ValueError(f"perception.test_fraction = {test_fraction} of {len(split)} interactions makes "
                         f"{len(split) - n_test} train and {n_test} test rows; expected a fraction that leaves "
                         "rows in both")
    n_bins = json.loads(schema.metadata[META_PERCEPTION])["n_bins"]
    out_schema = features_schema(n_bins).with_metadata(schema.metadata)
    table = pa.table({f.name: pa.array(split, type=f.type) if f.name == SPLIT else rows[f.name]
                      for f in out_schema}, schema=out_schema)
    write_parquet(table, features_path)
    return table


def _strings(table: pa.Table, column: str) -> np.ndarray:
    return np.asarray(table[column].to_pylist(), dtype=object)


def _check_shard(path: Path) -> np.ndarray:
    """Everything about one shard that can be checked without its range images; returns its
    interaction ids."""
    validate_shard(path)
    table, _ = read_shard(path, columns=["interaction_id", "action", "object_type"])
    if table.num_rows == 0:
        raise ShardError(f"{path}: no interactions (0 rows); a shard holds at least one")
    _check_values(table, "action", ACTIONS, path)
    _check_values(table, "object_type", OBJECT_TYPES, path)
    ids = table["interaction_id"].to_numpy()
    _check_unique(ids, f"in {path}")
    return ids


def _check_shards(shard_paths) -> int:
    """:func:`_check_shard` of every shard, and their interaction ids unique across them;
    returns the number of interactions."""
    ids = np.concatenate([_check_shard(Path(path)) for path in shard_paths])
    _check_unique(ids, f"across the shards {[str(p) for p in shard_paths]}")
    return ids.size


def _check_unique(ids: np.ndarray, where: str) -> None:
    unique, counts = np.unique(ids, return_counts=True)
    if (counts > 1).any():
        raise ShardError(f"interaction_id {int(unique[counts > 1][0])} occurs more than once {where}")


def _shard_table(path: Path, params: PerceptionParams, batch_size: int, bar: tqdm) -> pa.Table:
    """One shard's rows of the features table, without the split."""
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
    schema = _with_params(shard_features_schema(params.n_bins), params)
    return pa.table({f.name: pa.array(out[f.name], type=f.type) for f in schema}, schema=schema)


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
