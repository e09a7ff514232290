"""A fitted ``HistGradientBoostingClassifier``'s trees as flat arrays, for a few states at a time.

The planner asks the lift's trees about 5-20 states per call, thousands of times per closed
loop. scikit-learn walks its 200 iterations x 5 classes of trees one by one in Python, 6-11 ms
a call for 1-20 states; here every (state, tree) pair steps down its tree at once in numpy,
0.2 ms for one state and 1.8 ms for 20, and for 100 about as long as scikit-learn (11-13 ms
each; ``benchmarks/bench_forest.py``, the paper run's lift trees, docs/planning-measurements.md).
The answer is scikit-learn's to the bit: the same comparisons (a missing value goes where the
split sends missing values), the leaves' values added to the baseline in the order of the
iterations, and scikit-learn's own loss turning the sums into probabilities.

It reads the classifier's fitted trees (``_predictors``, ``_baseline_prediction``, ``_loss``),
which scikit-learn does not promise to keep: ``tests/test_plan_forest.py`` checks the answer
against ``predict_proba`` for the scikit-learn of ``requirements.lock``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FlatForest:
    """Every node of every tree, in arrays indexed by one node number; a leaf's children are itself."""

    classes_: np.ndarray
    roots: np.ndarray  # the first node of each tree, iteration by iteration, class by class
    feature: np.ndarray
    threshold: np.ndarray
    missing_left: np.ndarray
    children: np.ndarray  # (nodes, 2): left, right; one gather finds either
    value: np.ndarray
    baseline: np.ndarray  # (1, trees per iteration)
    loss: object  # the classifier's, raw sums -> probabilities

    @classmethod
    def of(cls, model) -> "FlatForest":
        trees = [tree.nodes for iteration in model._predictors for tree in iteration]
        nodes = np.concatenate(trees)
        if nodes["is_categorical"].any():
            raise ValueError("FlatForest: categorical splits are not supported; the planner's states are numeric")
        sizes = [len(t) for t in trees]
        roots = np.concatenate([[0], np.cumsum(sizes[:-1])]).astype(np.intp)
        offset = np.repeat(roots, sizes)
        own = np.arange(len(nodes))
        leaf = nodes["is_leaf"].astype(bool)
        return cls(classes_=model.classes_, roots=roots, feature=nodes["feature_idx"].astype(np.intp),
                   threshold=nodes["num_threshold"].astype(np.float64),
                   missing_left=nodes["missing_go_to_left"].astype(bool),
                   children=np.stack([np.where(leaf, own, nodes["left"] + offset),
                                      np.where(leaf, own, nodes["right"] + offset)], axis=1).astype(np.intp),
                   value=nodes["value"].astype(np.float64),
                   baseline=np.asarray(model._baseline_prediction, dtype=np.float64), loss=model._loss)

    def raw(self, states: np.ndarray) -> np.ndarray:
        """(n, trees per iteration): the baseline plus every iteration's leaf value, in order."""
        states = np.asarray(states, dtype=np.float64)  # scikit-learn compares in float64 too
        n, per_iteration = len(states), self.baseline.shape[1]
        flat, children = states.ravel(), self.children.ravel()
        node = np.tile(self.roots, n)
        row_start = np.repeat(np.arange(n) * states.shape[1], len(self.roots))  # of each pair's state in flat
        walking = np.arange(len(node))  # the pairs not yet at a leaf
        while len(walking):
            at = node[walking]
            x = flat[row_start[walking] + self.feature[at]]
            go_right = ~((x <= self.threshold[at]) | (np.isnan(x) & self.missing_left[at]))
            step = children[2 * at + go_right]
            node[walking] = step
            walking = walking[step != at]
        leaves = self.value[node].reshape(n, len(self.roots) // per_iteration, per_iteration)
        # a cumulative sum adds one iteration after the other, as scikit-learn does
        terms = np.concatenate([np.broadcast_to(self.baseline[None], (n, 1, per_iteration)), leaves], axis=1)
        return np.cumsum(terms, axis=1)[:, -1]

    def predict_proba(self, states: np.ndarray) -> np.ndarray:
        return self.loss.predict_proba(self.raw(states))
