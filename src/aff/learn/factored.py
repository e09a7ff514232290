"""The factored network's node table: every interaction as a row of discrete nodes
(``aff.learn.nodes.FACTORED_NODES``), made from the features as ``bn.nodes`` says.

- ``shape``: K-means (standardised) on the initial angle histograms; position is a node of
  its own, so unlike the sweep's object categories this one does not see it.
- ``position_x`` / ``position_y``: the initial centre ((min + max) / 2) in equal-frequency
  bins, edges at train quantiles.
- ``visibility_change``: 1 when the final image does not see the object (``vanished``).
- ``dx`` / ``dy`` / ``dz``: the centre's change binned at ``displacement_edges``;
  ``shape_change``: K-means (standardised) on the effect's angle histograms of the rows whose
  object stays in view. A vanished object has no final centre or shape (the contract's
  final features are 0), so it gets a last state "vanished" in each of these rather than a
  displacement that is minus its initial position.

The table (``nodes.parquet``) holds ``interaction_id``, ``split`` and one int64 column per
node; ``nodes.json`` holds each node's role and state labels. Structure learning reads
nothing else, so another dataset's discrete columns with roles would do as well.
"""

from __future__ import annotations

import json
import os
from typing import Mapping

import numpy as np
import pandas as pd
import pyarrow as pa

from aff.data.atomic import write_parquet, write_text
from aff.data.features import n_bins_of, shape_feature_names
from aff.data.shards import ACTIONS
from aff.learn.categories import effect_model, labels
from aff.learn.inputs import action_index, read_features, train_mask, vanished
from aff.learn.nodes import FACTORED_NODES
from aff.paths import required

VANISHED = "vanished"


def _centre(df: pd.DataFrame, state: str, axis: str) -> np.ndarray:
    return (df[f"{state}_{axis}_min"].to_numpy(dtype=np.float64) + df[f"{state}_{axis}_max"].to_numpy(dtype=np.float64)) / 2


def _shape_columns(df: pd.DataFrame, state: str) -> list[str]:
    return [f"{state}_{f}" for f in shape_feature_names(n_bins_of(list(df.columns)))]


def _interval_labels(edges: list[float], unit: str) -> list[str]:
    bounds = ["-inf", *(f"{e:g}" for e in edges), "inf"]
    return [f"[{lo}, {hi}) {unit}" for lo, hi in zip(bounds, bounds[1:])]


def _kmeans_states(X: np.ndarray, fit_rows: np.ndarray, k: int, cluster: Mapping) -> np.ndarray:
    if fit_rows.sum() < k:
        raise ValueError(f"{int(fit_rows.sum())} train rows to cluster into {k} categories; lower the K of bn.nodes")
    model = effect_model(k, cluster["n_init"], cluster["max_iter"], cluster["seed"]).fit(X[fit_rows])
    return labels(model, X)


def factored_table(df: pd.DataFrame, nodes: Mapping, cluster: Mapping) -> tuple[pd.DataFrame, dict]:
    """(node table, node description) of the features ``df`` (``read_features``)."""
    train = train_mask(df)
    gone = vanished(df)
    table = {"action": action_index(df)}
    states: dict[str, list[str]] = {"action": list(ACTIONS)}

    table["shape"] = _kmeans_states(df[_shape_columns(df, "init")].to_numpy(dtype=np.float64), train,
                                    nodes["shape_k"], cluster)
    states["shape"] = [f"shape category {i}" for i in range(nodes["shape_k"])]
    for axis in "xy":
        centre = _centre(df, "init", axis)
        quantiles = np.arange(1, nodes["position_bins"]) / nodes["position_bins"]
        edges = [float(e) for e in np.quantile(centre[train], quantiles)]
        table[f"position_{axis}"] = np.digitize(centre, edges)
        states[f"position_{axis}"] = _interval_labels(edges, "m")

    table["visibility_change"] = gone.astype(np.int64)
    states["visibility_change"] = ["still in view", VANISHED]
    edges = list(nodes["displacement_edges"])
    for axis in "xyz":
        change = _centre(df, "effect", axis)
        table[f"d{axis}"] = np.where(gone, len(edges) + 1, np.digitize(change, edges))
        states[f"d{axis}"] = [*_interval_labels(edges, "m"), VANISHED]
    k = nodes["shape_change_k"]
    shape_change = _kmeans_states(df[_shape_columns(df, "effect")].to_numpy(dtype=np.float64), train & ~gone, k, cluster)
    table["shape_change"] = np.where(gone, k, shape_change)
    states["shape_change"] = [*(f"shape change {i}" for i in range(k)), VANISHED]

    out = pd.DataFrame({"interaction_id": df["interaction_id"].to_numpy(dtype=np.int64),
                        "split": df["split"].to_numpy(dtype=str),
                        **{name: np.asarray(table[name], dtype=np.int64) for name in FACTORED_NODES}})
    description = {"nodes": {name: {"role": role, "meaning": meaning, "states": states[name]}
                              for name, (role, meaning) in FACTORED_NODES.items()}}
    return out, description


def factor_nodes(features: str | os.PathLike, nodes_path: str | os.PathLike, states_path: str | os.PathLike, *,
                 nodes: Mapping, cluster: Mapping) -> None:
    """The stage: features -> ``nodes.parquet`` and ``nodes.json``."""
    table, description = factored_table(read_features(features), nodes, cluster)
    write_text(json.dumps(description, indent=1), states_path)
    write_parquet(pa.Table.from_pandas(table, preserve_index=False), nodes_path)


def read_node_table(nodes_path: str | os.PathLike, states_path: str | os.PathLike) -> tuple[pd.DataFrame, dict[str, str], dict[str, int]]:
    """(node columns with ``split``, role per node, number of states per node), checked: every
    column named in the description, every value a state of its node."""
    description = json.loads(required(states_path, "factor_nodes").read_text())["nodes"]
    table = pd.read_parquet(required(nodes_path, "factor_nodes"))
    missing = [n for n in description if n not in table.columns]
    if missing or "split" not in table.columns:
        raise ValueError(f"{nodes_path}: column(s) {missing or ['split']} missing; expected split and {list(description)}")
    cardinality = {n: len(d["states"]) for n, d in description.items()}
    for name, n_states in cardinality.items():
        values = table[name].to_numpy()
        if values.size and (values.min() < 0 or values.max() >= n_states):
            raise ValueError(f"{nodes_path}: column {name!r} has states {values.min()}..{values.max()}; "
                             f"{states_path} declares {n_states}")
    return table[["split", *description]], {n: d["role"] for n, d in description.items()}, cardinality
