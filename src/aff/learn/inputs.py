"""Reading ``features.parquet`` for learning, checking the part of the contract it needs,
and the views of it that the ``inputs`` config section chooses.

Learning reads ``interaction_id``, ``action``, ``split`` and the ``init_*`` / ``effect_*``
columns; it never reads the ground truth (``object_type`` ...). Errors name the file, the
column and what was expected, before any training starts.

Views (pure functions; learning, evaluation and planning all use these):

- ``object_view(X, names, object_set)``: which object features learning sees
  (``inputs.object_set``). The fitted object-space models (``AutoencoderEmbedding``, the
  pca/raw pipelines of ``aff.learn.categories``) apply it themselves, so 43-d states go in
  everywhere and a saved model says which set it was fitted on.
- ``effect_view(df, vanished_effect)``: the effect of an object the final image does not
  see (``inputs.vanished_effect``), applied right after ``read_features`` (``read_inputs``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Mapping, get_args

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from aff.config import ConfigError, require
from aff.data.features import (
    NON_SHAPE_FEATURES,
    POSITION_FEATURES,
    SPLITS,
    VISIBILITY_FEATURE,
    columns,
    feature_names,
    n_bins_of,
)
from aff.data.shards import ACTIONS
from aff.schema import Inputs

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
        raise FeaturesError(f"{path}: features file does not exist; run the gather_features stage first")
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


# --- what learning sees of each interaction (config section ``inputs``) ----------------------

OBJECT_SETS = get_args(Inputs.model_fields["object_set"].annotation)
VANISHED_EFFECTS = get_args(Inputs.model_fields["vanished_effect"].annotation)
SIZE_FEATURES = ("size_x", "size_y", "size_z")


def _choice(key: str, value: str, options: tuple[str, ...]) -> None:
    require(value in options, key, value, f"one of {list(options)}")


def n_bins_of_width(width: int) -> int:
    """Histogram bins of a state vector in contract order (7 + 2 * n_bins features)."""
    n_bins, odd = divmod(width - len(NON_SHAPE_FEATURES), 2)
    if width <= len(NON_SHAPE_FEATURES) or odd:
        raise ValueError(f"{width} features: expected 7 + 2 * n_bins object features in contract order")
    return n_bins


def object_view(X: np.ndarray, names: tuple[str, ...] | list[str], object_set: str) -> tuple[np.ndarray, tuple[str, ...]]:
    """The object features of ``inputs.object_set`` from states ``X`` (n, len(names)) named by
    ``names`` (bare feature names, e.g. ``feature_names()``): all = unchanged; shape = visibility
    and the angle histograms; no_position = visibility, ``size_x/y/z`` (x_max - x_min, ...) and the
    histograms. Returns (X', names'); X is not modified."""
    _choice("inputs.object_set", object_set, OBJECT_SETS)
    X, names = np.asarray(X, dtype=np.float64), tuple(names)
    if X.ndim != 2 or X.shape[1] != len(names):
        raise ValueError(f"expected an array of shape (n, {len(names)}) for features {names[:3]}..., got {X.shape}")
    if object_set == "all":
        return X, names
    missing = [f for f in (VISIBILITY_FEATURE, *POSITION_FEATURES) if f not in names]
    if missing:
        raise ValueError(f"object_set {object_set!r} needs features {missing}, absent from {names[:3]}...")
    col = {f: i for i, f in enumerate(names)}
    shape = [i for i, f in enumerate(names) if f not in NON_SHAPE_FEATURES]
    blocks, out = [X[:, [col[VISIBILITY_FEATURE]]]], [VISIBILITY_FEATURE]
    if object_set == "no_position":
        blocks.append(np.column_stack([X[:, col[f"{a}_max"]] - X[:, col[f"{a}_min"]] for a in "xyz"]))
        out += SIZE_FEATURES
    blocks.append(X[:, shape])
    return np.hstack(blocks), (*out, *(names[i] for i in shape))


def object_state_view(X: np.ndarray, object_set: str) -> np.ndarray:
    """:func:`object_view` of states in contract order (``feature_names(n_bins)``, n_bins from the width)."""
    X = np.asarray(X, dtype=np.float64)
    if X.ndim != 2:
        raise ValueError(f"expected a 2-d array of states, got shape {X.shape}")
    return object_view(X, feature_names(n_bins_of_width(X.shape[1])), object_set)[0]


def object_inputs(df: pd.DataFrame, object_set: str) -> np.ndarray:
    """The object features learning sees (``inputs.object_set``) of every row of ``df``."""
    cols = object_columns(df)
    return object_view(df[cols].to_numpy(dtype=np.float64), [c.removeprefix("init_") for c in cols], object_set)[0]


def n_object_inputs(df: pd.DataFrame, object_set: str) -> int:
    return object_inputs(df.iloc[:1], object_set).shape[1]


def vanished(df: pd.DataFrame) -> np.ndarray:
    """Rows whose final image does not see the object: init + effect visibility is 0 (it is 0 or 1)."""
    final = df[f"init_{VISIBILITY_FEATURE}"].to_numpy(dtype=np.float64) + df[f"effect_{VISIBILITY_FEATURE}"].to_numpy(
        dtype=np.float64)
    return final < 0.5


def effect_view(df: pd.DataFrame, vanished_effect: str) -> pd.DataFrame:
    """``df`` with the effects of vanished rows (:func:`vanished`) as ``inputs.vanished_effect``
    says: zeros = unchanged (the contract: minus the initial features); no_shape = the angle
    histogram entries 0; visibility_only = every entry but ``effect_visibility`` 0. A copy
    (``df`` itself when zeros); every other row and column is untouched."""
    _choice("inputs.vanished_effect", vanished_effect, VANISHED_EFFECTS)
    if vanished_effect == "zeros":
        return df
    cols = effect_columns(df)
    keep = {f"effect_{VISIBILITY_FEATURE}"} if vanished_effect == "visibility_only" else set(effect_category_columns())
    zeroed = [c for c in cols if c not in keep]
    out = df.copy()
    out.loc[vanished(df), zeroed] = 0.0
    return out


def read_inputs(path: str | os.PathLike, inputs: Mapping) -> pd.DataFrame:
    """:func:`read_features` with the effect view of ``inputs.vanished_effect`` applied: what
    learning, evaluation and planning read."""
    return effect_view(read_features(path), inputs["vanished_effect"])


def check_object_set(found: str, expected: str, what: str) -> None:
    """A saved object-space model fitted on other object inputs than the config's is stale."""
    if found != expected:
        raise ConfigError("inputs.object_set", expected,
                          f"{found!r}, the object set {what} was fitted on; rerun its learning stage")
