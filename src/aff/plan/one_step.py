"""One step: which action (and which object) for a desired effect category.

Works on any network with the ``aff.learn.bayesnet.AffordanceNetwork`` query interface:
``query(target, evidence) -> ndarray (n_rows, *cardinalities)``, evidence name -> int array.
Actions and objects are the network's integer states; ``actions`` names the former.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np


def check_threshold(threshold: float) -> None:
    if not 0.0 <= threshold <= 1.0:
        raise ValueError(f"threshold must be in [0, 1], got {threshold!r}")


def rank_actions(network, object_category: int, effect: int, actions: Sequence[str]) -> list[tuple[str, float]]:
    """Actions by decreasing p(effect | object, action), ties in action order."""
    n = len(actions)
    proba = np.asarray(network.query("effect", {"object": np.full(n, int(object_category)),
                                                 "action": np.arange(n)}), dtype=float)
    if not 0 <= effect < proba.shape[1]:
        raise ValueError(f"effect category {effect} out of range: the network has {proba.shape[1]}")
    p = proba[:, effect]
    order = np.argsort(-p, kind="stable")
    return [(actions[i], float(p[i])) for i in order]


def rank_actions_for_features(network, categorize, features: np.ndarray, effect: int,
                              actions: Sequence[str]) -> list[tuple[str, float]]:
    """:func:`rank_actions` for an object given by its feature vector; ``categorize`` maps
    (n, n_features) states to object categories (``aff.plan.learned.object_categorizer``)."""
    category = int(np.asarray(categorize(np.asarray(features, dtype=float)[None, :]))[0])
    return rank_actions(network, category, effect, actions)


def rank_tuples(network, effect: int, actions: Sequence[str]) -> list[tuple[tuple[str, int], float]]:
    """(action, object category) tuples by decreasing p(action, object | effect)."""
    joint = np.asarray(network.query(("action", "object"), {"effect": np.array([int(effect)])}), dtype=float)[0]
    if joint.shape[0] != len(actions):
        raise ValueError(f"network has {joint.shape[0]} actions but {len(actions)} action names were given")
    flat = joint.ravel()
    order = np.argsort(-flat, kind="stable")
    return [((actions[i // joint.shape[1]], int(i % joint.shape[1])), float(flat[i])) for i in order]


def candidates(ranking: list[tuple[object, float]], threshold: float) -> list[tuple[object, float]]:
    """The ranked choices with p > threshold (the paper's Table 2/3 sets)."""
    check_threshold(threshold)
    return [(choice, p) for choice, p in ranking if p > threshold]
