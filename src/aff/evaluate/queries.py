"""The network's questions of the paper, asked on every test row.

A network here is anything with ``query(target, evidence) -> ndarray`` (rows first,
then one axis per target variable) and ``cardinality`` (variable -> number of states),
as :class:`aff.learn.bayesnet.AffordanceNetwork` provides. A row whose evidence has
probability 0 under the network (possible with a maximum-likelihood fit) has no defined
answer: it is scored as a uniform guess, and counted in ``Answer.n_undefined``.
Ground truth per question:
the object and effect "labels" are the learned categories of the test row (the paper
has no others); the action is the executed one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from aff.learn.bayesnet import VARIABLES

# name -> (target, evidence variables); Table 1 and 2 ask the first three, Tables 4 and 5 the last two.
QUESTIONS = {
    "effect": ("effect", ("object", "action")),
    "object": ("object", ("action", "effect")),
    "action": ("action", ("object", "effect")),
    "effect_from_action": ("effect", ("action",)),
    "effect_from_object": ("effect", ("object",)),
}
FULL_QUESTIONS = ("effect", "object", "action")
MISSING_QUESTIONS = ("effect_from_action", "effect_from_object")


@dataclass(frozen=True)
class Answer:
    """One question over the test rows: distributions and the true states."""

    proba: np.ndarray  # (n_rows, n_states)
    y_true: np.ndarray  # (n_rows,)
    n_undefined: int = 0

    @property
    def y_pred(self) -> np.ndarray:
        return self.proba.argmax(axis=1)


def _check_rows(rows: Mapping[str, np.ndarray], cardinality: Mapping[str, int]) -> int:
    lengths = set()
    for name in VARIABLES:
        if name not in rows:
            raise KeyError(f"test rows lack the variable {name!r}; expected {VARIABLES}")
        values = np.asarray(rows[name])
        if values.size and (values.min() < 0 or values.max() >= cardinality[name]):
            raise ValueError(f"{name} states must lie in [0, {cardinality[name]}), "
                             f"got [{values.min()}, {values.max()}]")
        lengths.add(len(values))
    if len(lengths) != 1:
        raise ValueError(f"test rows have unequal lengths per variable: {sorted(lengths)}")
    return lengths.pop()


def _defined(proba: np.ndarray, y_true: np.ndarray) -> Answer:
    flat = proba.reshape(len(proba), -1)
    undefined = ~np.isfinite(flat).all(axis=1)
    flat = flat.copy()
    flat[undefined] = 1.0 / flat.shape[1]
    return Answer(flat, np.asarray(y_true), int(undefined.sum()))


def ask(network, rows: Mapping[str, np.ndarray]) -> dict[str, Answer]:
    """Every question of :data:`QUESTIONS` on ``rows`` (variable -> int array of states)."""
    n_rows = _check_rows(rows, network.cardinality)
    answers = {}
    for name, (target, evidence) in QUESTIONS.items():
        proba = np.asarray(network.query(target, {v: np.asarray(rows[v]) for v in evidence}), dtype=float)
        expected = (n_rows, network.cardinality[target])
        if proba.shape != expected:
            raise ValueError(f"network.query({target!r}, {evidence}) gave shape {proba.shape}, expected {expected}")
        answers[name] = _defined(proba, rows[target])
    return answers


def ask_tuples(network, rows: Mapping[str, np.ndarray]) -> Answer:
    """Table 3: p(action, object | effect), flattened to states ``action * K + object``."""
    n_rows = _check_rows(rows, network.cardinality)
    n_actions, n_objects = network.cardinality["action"], network.cardinality["object"]
    proba = np.asarray(network.query(("action", "object"), {"effect": np.asarray(rows["effect"])}), dtype=float)
    if proba.shape != (n_rows, n_actions, n_objects):
        raise ValueError(f"network.query(('action', 'object'), effect) gave shape {proba.shape}, "
                         f"expected {(n_rows, n_actions, n_objects)}")
    y_true = np.asarray(rows["action"]) * n_objects + np.asarray(rows["object"])
    return _defined(proba.reshape(n_rows, n_actions * n_objects), y_true)
