"""Reading ``features.parquet`` for learning, checking the part of the contract it needs.

Learning reads ``interaction_id``, ``action``, ``split`` and the ``init_*`` / ``effect_*``
columns; it never reads the ground truth (``object_type`` ...). Errors name the file, the
column and what was expected, before any training starts.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from aff.config import require
from aff.data.features import NON_SHAPE_FEATURES, SPLITS, columns, feature_names, n_bins_of
from aff.data.shards import ACTIONS

ID_COLUMNS = ("interaction_id", "action", "split")


class FeaturesError(ValueError):
    """A features file that does not honour the contract; the message names file and column."""


def object_columns(df: pd.DataFrame) -> list[str]:
    """The initial object features (43 for 18 bins), in contract order."""
    return columns("init", n_bins_of(list(df.columns)))


def effect_columns(df: pd.DataFrame) -> list[str]:
    """All effect features, in contract order."""
    return columns("effect", n_bins_of(list(df.columns)))


def effect_category_columns() -> list[str]:
    """The 7 non-shape effect features the effect categories are built on (paper 4.2)."""
    return columns("effect", names=NON_SHAPE_FEATURES)


def read_features(path: str | os.PathLike) -> pd.DataFrame:
    """The learning columns of the features file at ``path``, checked."""
    path = Path(path)
    if not path.is_file():
        raise FeaturesError(f"{path}: features file does not exist")
    try:
        names = pq.ParquetFile(path).schema_arrow.names
    except Exception as exc:  # pyarrow raises several types for a bad file
        raise FeaturesError(f"{path}: not a readable Parquet file ({exc})") from exc
    try:
        n_bins = n_bins_of(names)
    except ValueError as exc:
        raise FeaturesError(f"{path}: {exc}") from exc
    wanted = [*ID_COLUMNS, *columns("init", n_bins), *columns("effect", n_bins)]
    missing = [c for c in wanted if c not in names]
    if missing:
        raise FeaturesError(f"{path}: column(s) {missing[:5]}{' ...' if len(missing) > 5 else ''} missing "
                            f"(expected ids {list(ID_COLUMNS)} and init_/effect_ columns for {feature_names(n_bins)[:3]}...)")
    df = pd.read_parquet(path, columns=wanted)
    _check_values(df, path)
    return df


def _check_values(df: pd.DataFrame, path: Path) -> None:
    bad_actions = sorted(set(df["action"]) - set(ACTIONS))
    if bad_actions:
        raise FeaturesError(f"{path}: column 'action' has value {bad_actions[0]!r}; expected one of {list(ACTIONS)}")
    bad_splits = sorted(set(df["split"]) - set(SPLITS))
    if bad_splits:
        raise FeaturesError(f"{path}: column 'split' has value {bad_splits[0]!r}; expected one of {list(SPLITS)}")
    if df["interaction_id"].duplicated().any():
        dup = df.loc[df["interaction_id"].duplicated(), "interaction_id"].iloc[0]
        raise FeaturesError(f"{path}: column 'interaction_id' repeats id {dup}; expected unique ids")
    values = df.drop(columns=list(ID_COLUMNS))
    non_numeric = [c for c in values.columns if not pd.api.types.is_numeric_dtype(values[c])]
    if non_numeric:
        raise FeaturesError(f"{path}: column {non_numeric[0]!r} has dtype {values[non_numeric[0]].dtype}; "
                            "expected a number")
    finite = np.isfinite(values.to_numpy(dtype=float))
    if not finite.all():
        col = values.columns[np.where(~finite.all(axis=0))[0][0]]
        raise FeaturesError(f"{path}: column {col!r} has NaN or infinite values; expected finite numbers")
    if not (df["split"] == "train").any():
        raise FeaturesError(f"{path}: no rows with split == 'train' ({len(df)} rows); learning needs a train split")


def train_mask(df: pd.DataFrame) -> np.ndarray:
    return (df["split"] == "train").to_numpy()


def action_index(df: pd.DataFrame) -> np.ndarray:
    """Actions as integers 0..3 in ``ACTIONS`` order."""
    return df["action"].map({a: i for i, a in enumerate(ACTIONS)}).to_numpy(dtype=np.int64)


def check_k(key: str, k: int, n_train: int) -> None:
    """K-means needs at least K training rows: fail before fitting, naming the key."""
    require(2 <= k <= n_train, key, k, f"an integer in [2, {n_train}] (the number of training rows)")
