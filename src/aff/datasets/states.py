"""Each network node's states from the canonical table's columns (``dataset.nodes``), fitted on a
fold's train rows and applied to every row.

- ``categorical``: the one column's distinct values over the whole table, sorted, are the states
  (the values a column can take are no information about the test rows' answers);
- ``kmeans``: K-means on the columns standardised with the train rows' mean and sd;
- ``pca_bins``: PCA of the standardised columns, each component cut at the train rows' quantiles
  into equal-frequency bins, a state per combination of the components' bins;
- ``bins``: fixed edges for every column, a state per combination of the columns' bins.

The action is a node too: its states are the declared actions, in their order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
from sklearn.decomposition import PCA
from sklearn.preprocessing import StandardScaler

from aff.datasets.importer import node_columns
from aff.learn.categories import kmeans


def _radix(digits: Sequence[np.ndarray], base: Sequence[int]) -> np.ndarray:
    return np.ravel_multi_index(tuple(np.asarray(d, dtype=np.int64) for d in digits), tuple(base))


def _interval(edges: Sequence[float], i: int) -> str:
    low = "-inf" if i == 0 else f"{edges[i - 1]:g}"
    high = "inf" if i == len(edges) else f"{edges[i]:g}"
    return f"[{low}, {high})"


@dataclass
class NodeStates:
    """One node's states: ``fit`` on the train rows (and the whole table, for categorical
    values), ``transform`` any rows to state ids 0..n_states-1, ``meanings`` say what each is."""

    name: str
    spec: Mapping
    columns: list[str]
    n_init: int = 10
    max_iter: int = 300
    seed: int = 0
    meanings: list[str] = field(default_factory=list)

    @property
    def n_states(self) -> int:
        return len(self.meanings)

    def fit(self, train: pd.DataFrame, every_row: pd.DataFrame) -> "NodeStates":
        method = self.spec["method"]
        if method == "categorical":
            self.values_ = sorted(every_row[self.columns[0]].astype(str).unique())
            self.meanings = list(self.values_)
        elif method == "kmeans":
            x = self._x(train)
            self.scaler_ = StandardScaler().fit(x)
            k = self.spec["k"]
            # counted as distinct rows: K-means on fewer would leave clusters of no train row as states
            distinct = len(np.unique(x, axis=0))
            if distinct < k:
                raise ValueError(f"node {self.name!r}: its {len(train)} train rows hold {distinct} distinct values of "
                                 f"{self.columns}, too few for k = {k} K-means clusters; expected "
                                 f"dataset.nodes[{self.name}].k <= {distinct}")
            self.model_ = kmeans(k, self.n_init, self.max_iter, self.seed).fit(self.scaler_.transform(x))
            counts = np.bincount(self.model_.labels_, minlength=k)
            self.meanings = [f"cluster {i} ({counts[i]} train rows)" for i in range(k)]
        elif method == "pca_bins":
            x = self._x(train)
            self.scaler_ = StandardScaler().fit(x)
            scaled = self.scaler_.transform(x)
            self.pca_ = PCA(n_components=self.spec["components"], random_state=self.seed).fit(scaled)
            z = self.pca_.transform(scaled)
            inner = np.linspace(0, 1, self.spec["bins"] + 1)[1:-1]
            self.edges_ = [np.quantile(z[:, c], inner) for c in range(z.shape[1])]
            self.meanings = [", ".join(f"pc{c + 1} bin {b}" for c, b in enumerate(digits))
                             for digits in np.ndindex(*[self.spec["bins"]] * len(self.edges_))]
        elif method == "bins":
            edges = list(self.spec["edges"])
            self.meanings = [", ".join(f"{col.split('.', 1)[1]} in {_interval(edges, b)}"
                                       for col, b in zip(self.columns, digits))
                             for digits in np.ndindex(*[len(edges) + 1] * len(self.columns))]
        else:
            raise ValueError(f"node {self.name!r}: method {method!r} unknown")
        return self

    def _x(self, rows: pd.DataFrame) -> np.ndarray:
        return rows[self.columns].to_numpy(dtype=np.float64)

    def transform(self, rows: pd.DataFrame) -> np.ndarray:
        method = self.spec["method"]
        if method == "categorical":
            index = {v: i for i, v in enumerate(self.values_)}
            return rows[self.columns[0]].astype(str).map(index).to_numpy(dtype=np.int64)
        if method == "kmeans":
            return self.model_.predict(self.scaler_.transform(self._x(rows))).astype(np.int64)
        if method == "pca_bins":
            z = self.pca_.transform(self.scaler_.transform(self._x(rows)))
            digits = [np.searchsorted(e, z[:, c], side="right") for c, e in enumerate(self.edges_)]
            return _radix(digits, [self.spec["bins"]] * len(digits))
        edges = np.asarray(self.spec["edges"], dtype=float)
        digits = [np.searchsorted(edges, rows[c].to_numpy(dtype=float), side="right") for c in self.columns]
        return _radix(digits, [len(edges) + 1] * len(digits))


def n_states(spec: Mapping, columns: Sequence[str], every_row: pd.DataFrame) -> int:
    """How many states :meth:`NodeStates.fit` gives a node of ``spec`` over ``columns``, known
    before any fold: a categorical node's distinct values, ``k`` clusters, ``bins`` per PCA
    component, a bin per edge and one more per column."""
    method = spec["method"]
    if method == "categorical":
        return int(every_row[columns[0]].astype(str).nunique())
    if method == "kmeans":
        return int(spec["k"])
    if method == "pca_bins":
        return int(spec["bins"]) ** int(spec["components"])
    return (len(spec["edges"]) + 1) ** len(columns)


def check_joint_states(frame: pd.DataFrame, dataset: Mapping, path) -> None:
    """Refuse at the import (``DatasetError`` on ``path``, the trial table) what a fold would find
    only after its structure searches: more joint states of all the nodes than the network's
    questions can be answered from (``MAX_JOINT_STATES``)."""
    from aff.datasets.files import DatasetError
    from aff.learn.structure import MAX_JOINT_STATES

    counts = {"action": len(dataset["action"]["values"])}
    counts.update({node: n_states(spec, node_columns(dataset, node), frame) for node, spec in dataset["nodes"].items()})
    joint = int(np.prod(list(counts.values()), dtype=object))
    if joint > MAX_JOINT_STATES:
        raise DatasetError(path, f"{joint} joint states of the nodes ({counts}), above the {MAX_JOINT_STATES} the "
                                 "network's questions can be answered from; expected fewer states per node "
                                 "(fewer categories, a smaller k or fewer bins)")


@dataclass(frozen=True)
class FoldStates:
    """Every node's states of one fold: the integer table (one column per node, ``fold``),
    each node's role, number of states and meanings."""

    table: pd.DataFrame
    roles: Mapping[str, str]
    cardinality: Mapping[str, int]
    meanings: Mapping[str, list[str]]


def fold_states(frame: pd.DataFrame, dataset: Mapping, roles: Mapping[str, str], fold: int,
                n_init: int, max_iter: int, seed: int) -> FoldStates:
    """Fit every node's states on the rows outside ``fold`` and give every row its states."""
    train = frame[frame["fold"] != fold]
    actions = list(dataset["action"]["values"])
    table = pd.DataFrame({"fold": frame["fold"].to_numpy()})
    cardinality, meanings = {}, {}
    for node in roles:
        if node == "action":
            table[node] = frame["action"].map({a: i for i, a in enumerate(actions)}).to_numpy(dtype=np.int64)
            cardinality[node], meanings[node] = len(actions), actions
            continue
        states = NodeStates(node, dataset["nodes"][node], node_columns(dataset, node), n_init, max_iter,
                            seed).fit(train, frame)
        table[node] = states.transform(frame)
        cardinality[node], meanings[node] = states.n_states, states.meanings
    return FoldStates(table, dict(roles), cardinality, meanings)
