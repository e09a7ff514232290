"""One-step forward models: what an action does to an object, in perceptual space.

The planner sees every model through one small protocol: given a state feature vector it
returns p(effect category | state, action) for every action, and each effect category
has a prototype effect vector (its mean effect on the train split). The predicted next
state of a branch is ``state + prototype``, as in [29]. The Bayesian network gives a full
distribution; the SVM effect predictor of [29] gives a single category (probability 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from aff.learn.bayesnet import effect_table


class OneStepModel(Protocol):
    actions: tuple[str, ...]
    prototypes: np.ndarray  # (n_effects, n_features)

    def effect_proba(self, states: np.ndarray) -> np.ndarray:
        """p(e | state, a) for a batch of states (n, n_features): (n, n_actions, n_effects)."""


def effect_prototypes(effects: np.ndarray, labels: np.ndarray, n_effects: int) -> np.ndarray:
    """Mean effect vector of each effect category, shape (n_effects, n_features)."""
    effects = np.asarray(effects, dtype=float)
    labels = np.asarray(labels)
    if effects.ndim != 2 or labels.shape != (effects.shape[0],):
        raise ValueError(f"effects must be (n, features) with one label each; got {effects.shape} and {labels.shape}")
    counts = np.bincount(labels, minlength=n_effects)
    if len(counts) > n_effects:
        raise ValueError(f"effect label {labels.max()} out of range for {n_effects} effect categories")
    empty = np.flatnonzero(counts == 0)
    if empty.size:
        raise ValueError(f"effect categories {empty.tolist()} have no train interaction: no prototype effect")
    sums = np.zeros((n_effects, effects.shape[1]))
    np.add.at(sums, labels, effects)
    return sums / counts[:, None]


@dataclass
class NetworkModel:
    """p(e | o, a) of the affordance network, o the object category of the state.

    The network has only three discrete nodes, so p(e | o, a) is tabulated once for
    every (o, a) and a batch of states costs one categorisation.
    """

    table: np.ndarray  # (n_objects, n_actions, n_effects)
    categorize: Callable[[np.ndarray], np.ndarray]  # (n, n_features) -> (n,) object categories
    prototypes: np.ndarray
    actions: tuple[str, ...]

    def __post_init__(self) -> None:
        self.table = np.asarray(self.table, dtype=float)
        if self.table.ndim != 3 or self.table.shape[1] != len(self.actions):
            raise ValueError(f"p(e | o, a) table has shape {self.table.shape}; expected (objects, "
                             f"{len(self.actions)} actions, effects)")
        if self.table.shape[2] != len(self.prototypes):
            raise ValueError(f"{self.table.shape[2]} effect categories in the network but "
                             f"{len(self.prototypes)} prototype effects")

    @classmethod
    def from_network(cls, network, n_objects: int, categorize, prototypes, actions) -> "NetworkModel":
        """Tabulate ``network.query("effect", {"object": o, "action": a})`` for all o, a."""
        return cls(effect_table(network, n_objects, len(actions)), categorize, np.asarray(prototypes, float),
                   tuple(actions))

    def effect_proba(self, states: np.ndarray) -> np.ndarray:
        return self.table[np.asarray(self.categorize(np.asarray(states, dtype=float)), dtype=int)]


@dataclass
class DeterministicModel:
    """A single predicted effect category per (state, action), as the SVM of [29] gives."""

    predict: Callable[[np.ndarray, np.ndarray], np.ndarray]  # (states (n, F), action index (n,)) -> (n,)
    prototypes: np.ndarray
    actions: tuple[str, ...]

    def effect_proba(self, states: np.ndarray) -> np.ndarray:
        states = np.asarray(states, dtype=float)
        n, n_actions = len(states), len(self.actions)
        rows = np.repeat(states, n_actions, axis=0)
        effects = np.asarray(self.predict(rows, np.tile(np.arange(n_actions), n)), dtype=int)
        proba = np.zeros((n * n_actions, len(self.prototypes)))
        proba[np.arange(n * n_actions), effects] = 1.0
        return proba.reshape(n, n_actions, -1)
