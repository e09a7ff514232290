"""One fold of a dataset's cross-validation: the nodes' states and the network learned on the
train rows, then every question asked on the test rows of the network and of three baselines.

Questions (target nodes | evidence nodes), for descriptor groups G, the action A and effect nodes E:

- ``effect``: E | G + A; ``<group>``: that group | every other node; ``action``: A | G + E;
- missing information: ``effect_from_action``: E | A, and ``effect_from_descriptors``: E | G.

A target of several effect nodes is their joint state; it is scored jointly (``target`` "all")
and per node. Methods:

- ``bn_<structure>``: the most probable target state of the network of each structure of
  ``bn.structures`` (``fixed``: the descriptor groups and the action parents of every effect node;
  ``hill_climb``, ``pc``: learned on the fold's train rows, ``aff.learn.structure``); per node, the
  most probable state of that node alone. Only the networks give distributions, so log-loss,
  calibration and threshold sets (sets {x : p(x) > t} with their sizes) are theirs;
- ``svm``: the SVM baseline on the evidence's raw columns (numbers standardised; a categorical
  node one-hot; the action one-hot), predicting the target's state;
- ``lookup``: the mode of the target in the train rows with the same evidence states (the
  majority class where the train rows never had them);
- ``majority``: the target's most common state in the train rows.

Per-node scores of ``svm``, ``lookup`` and ``majority`` are their joint prediction's parts.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from aff.data.atomic import write_text
from aff.datasets.importer import node_columns
from aff.datasets.states import FoldStates, fold_states
from aff.evaluate import metrics
from aff.learn.nodes import nodes_with
from aff.learn.structure import fit_network, learn_edges
from aff.learn.svm import BaselineSVM
from aff.paths import FOLD_NODES, FOLD_TABLES, METRICS

BASELINES = ("svm", "lookup", "majority")


@dataclass(frozen=True)
class Question:
    target: tuple[str, ...]
    evidence: tuple[str, ...]
    missing: bool  # a missing-information question (the paper's Tables 4 and 5)


def questions(roles: Mapping[str, str]) -> dict[str, Question]:
    groups, effects = nodes_with("object", roles), nodes_with("effect", roles)
    out = {"effect": Question(tuple(effects), (*groups, "action"), False)}
    out.update({g: Question((g,), tuple(n for n in roles if n != g), False) for g in groups})
    out["action"] = Question(("action",), (*groups, *effects), False)
    out["effect_from_action"] = Question(tuple(effects), ("action",), True)
    out["effect_from_descriptors"] = Question(tuple(effects), tuple(groups), True)
    return out


def joint_state(states: pd.DataFrame, nodes: Sequence[str], cardinality: Mapping[str, int]) -> np.ndarray:
    return np.ravel_multi_index(tuple(states[n].to_numpy(dtype=np.int64) for n in nodes),
                                tuple(cardinality[n] for n in nodes))


def _raw_inputs(frame: pd.DataFrame, states: FoldStates, dataset: Mapping, nodes: Sequence[str]) -> np.ndarray:
    """The SVM's inputs for ``nodes``: their raw columns, a categorical node or the action one-hot."""
    blocks = []
    for node in nodes:
        categorical = node == "action" or dataset["nodes"][node]["method"] == "categorical"
        if categorical:
            blocks.append(np.eye(states.cardinality[node])[states.table[node].to_numpy()])
        else:
            blocks.append(frame[node_columns(dataset, node)].to_numpy(dtype=np.float64))
    return np.hstack(blocks)


def lookup(train_evidence: np.ndarray, train_y: np.ndarray, test_evidence: np.ndarray, n_states: int) -> np.ndarray:
    """The conditional lookup table: for each test row, the most common train target among the
    train rows with its evidence states (lowest state on a tie); the majority class if none."""
    combos, inverse = np.unique(train_evidence, axis=0, return_inverse=True)
    counts = np.zeros((len(combos), n_states), dtype=np.int64)
    np.add.at(counts, (inverse.ravel(), train_y), 1)
    mode = dict(zip(map(tuple, combos), counts.argmax(axis=1)))
    fallback = int(np.bincount(train_y, minlength=n_states).argmax())
    return np.array([mode.get(tuple(row), fallback) for row in test_evidence], dtype=np.int64)


def _svm(X_train: np.ndarray, y_train: np.ndarray, X_test: np.ndarray, svm: Mapping) -> np.ndarray:
    if len(np.unique(y_train)) == 1:  # SVC needs two classes; one class is its own answer
        return np.full(len(X_test), y_train[0], dtype=np.int64)
    model = BaselineSVM(kernel=svm["kernel"], C=svm["C"], gamma=svm["gamma"], max_train_rows=svm["max_train_rows"],
                        random_state=svm["seed"]).fit(X_train, y_train)
    return np.asarray(model.predict(X_test), dtype=np.int64)


def _per_node(joint: np.ndarray, target: Sequence[str], cardinality: Mapping[str, int]) -> list[np.ndarray]:
    return list(np.unravel_index(joint, tuple(cardinality[n] for n in target)))


def network_method(structure: str) -> str:
    """The method name of the network of ``structure`` (``bn_fixed``, ``bn_hill_climb``, ``bn_pc``)."""
    return f"bn_{structure}"


def evaluate_fold(frame: pd.DataFrame, dataset: Mapping, roles: Mapping[str, str], fold: int, *, bn: Mapping,
                  svm: Mapping, eval_cfg: Mapping, n_init: int, max_iter: int,
                  seed: int) -> tuple[dict[str, float], dict[str, pd.DataFrame], FoldStates]:
    """Learn on the rows outside ``fold`` (the network of every structure of ``bn.structures``),
    answer on the rows in it: (metrics, tables, states)."""
    states = fold_states(frame, dataset, roles, fold, n_init, max_iter, seed)
    is_test = (frame["fold"] == fold).to_numpy()
    if not is_test.any() or is_test.all():
        raise ValueError(f"fold {fold}: {int(is_test.sum())} test rows of {len(frame)}; every fold needs train "
                         "and test rows")
    table = states.table
    train, test = table[~is_test], table[is_test]
    flat: dict[str, float] = {"n_train": float(len(train)), "n_test": float(len(test))}
    networks, structures, edges = {}, [], []
    for structure in bn["structures"]:
        found, _ = learn_edges(train, structure, roles, states.cardinality, bn["search"], bn["equivalent_sample_size"])
        network = fit_network(found, train, states.cardinality, bn)
        networks[network_method(structure)] = (network, network.joint())
        structures.append({"structure": structure, "n_edges": len(found), "n_parameters": network.n_parameters(),
                           "test_log_likelihood": float(network.log_likelihood(test).mean())})
        edges += [{"structure": structure, "source": a, "target": b} for a, b in found]

    scores, sets, calibration = [], [], []
    for name, q in questions(roles).items():
        n_states = int(np.prod([states.cardinality[n] for n in q.target]))
        y_train, y_test = joint_state(train, q.target, states.cardinality), joint_state(test, q.target,
                                                                                        states.cardinality)
        evidence = {n: test[n].to_numpy() for n in q.evidence}
        truth = _per_node(y_test, q.target, states.cardinality)
        thresholds = eval_cfg["missing_thresholds"] if q.missing else eval_cfg["thresholds"]

        def score(method: str, y_pred: np.ndarray, parts: list[np.ndarray], **extra) -> None:
            scores.append({"question": name, "target": "all", "method": method,
                           "accuracy": metrics.accuracy(y_test, y_pred), "n_rows": len(test), **extra})
            if len(q.target) > 1:
                scores.extend({"question": name, "target": n, "method": method, "accuracy": metrics.accuracy(t, p),
                               "n_rows": len(test)} for n, t, p in zip(q.target, truth, parts))

        for method, (network, joint) in networks.items():
            proba = network.query(q.target, evidence, joint)
            undefined = ~np.isfinite(proba).all(axis=1)
            proba[undefined] = 1.0 / n_states  # evidence of probability 0 (maximum likelihood only): a uniform guess
            # per node, the most probable state of the node alone
            parts = [network.query([n], evidence, joint).argmax(axis=1) for n in q.target]
            score(method, proba.argmax(axis=1), parts,
                  log_loss=metrics.log_loss(proba, y_test, eval_cfg["log_loss_eps"]),
                  ece=metrics.expected_calibration_error(proba, y_test, eval_cfg["calibration_bins"]),
                  uniform_log_loss=float(np.log(n_states)), n_undefined=int(undefined.sum()))
            sets.append(metrics.threshold_sets(proba, y_test, thresholds).assign(question=name, method=method,
                                                                                 n_states=n_states))
            if not q.missing:
                calibration.append(metrics.calibration_bins(proba, y_test, eval_cfg["calibration_bins"])
                                   .assign(question=name, method=method))
        baselines = {
            "svm": _svm(_raw_inputs(frame[~is_test], _rows(states, ~is_test), dataset, q.evidence), y_train,
                        _raw_inputs(frame[is_test], _rows(states, is_test), dataset, q.evidence), svm),
            "lookup": lookup(train[list(q.evidence)].to_numpy(), y_train, test[list(q.evidence)].to_numpy(), n_states),
            "majority": np.full(len(test), np.bincount(y_train, minlength=n_states).argmax(), dtype=np.int64),
        }
        for method, y_pred in baselines.items():
            score(method, y_pred, _per_node(y_pred, q.target, states.cardinality))
    scores = pd.DataFrame(scores)
    for row in scores.itertuples():
        key = row.question if row.target == "all" else f"{row.question}.{row.target}"
        flat[f"{row.method}_{key}_acc"] = float(row.accuracy)
        if row.method in networks and row.target == "all":
            flat[f"{row.method}_{row.question}_log_loss"] = float(row.log_loss)
            flat[f"{row.method}_{row.question}_ece"] = float(row.ece)
    for row in structures:
        for key in ("n_edges", "n_parameters", "test_log_likelihood"):
            flat[f"{network_method(row['structure'])}_{key}"] = float(row[key])
    tables = {
        "scores": scores,
        "threshold_sets": _first(pd.concat(sets, ignore_index=True), ["question", "method"]),
        "calibration": _first(pd.concat(calibration, ignore_index=True), ["question", "method"]),
        "structures": pd.DataFrame(structures),
        "edges": pd.DataFrame(edges, columns=["structure", "source", "target"]),
    }
    return flat, tables, states


def _rows(states: FoldStates, mask: np.ndarray) -> FoldStates:
    return FoldStates(states.table[mask], states.roles, states.cardinality, states.meanings)


def _first(table: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    return table[[*columns, *[c for c in table.columns if c not in columns]]]


def write_fold(out_dir: str | Path, tables: Mapping[str, pd.DataFrame], states: FoldStates) -> None:
    """The fold's tables and ``nodes.json`` (each node's role and what its states mean)."""
    out_dir = Path(out_dir)
    for name in FOLD_TABLES:
        write_text(tables[name].to_csv(index=False), out_dir / f"{name}.csv")
    nodes = {n: {"role": states.roles[n], "states": states.meanings[n]} for n in states.roles}
    write_text(json.dumps({"nodes": nodes}, indent=1), out_dir / FOLD_NODES)


def write_metrics(values: Mapping[str, float], out_dir: str | Path) -> None:
    """``metrics.json``, written last: its presence says the fold is done."""
    write_text(json.dumps(dict(sorted(values.items())), indent=1, allow_nan=True), Path(out_dir) / METRICS)
