"""A fitted ``HistGradientBoostingClassifier``'s trees as flat arrays, for a few states at a time.

The planner asks the lift's trees about 5-20 states per call, thousands of times per closed
loop. scikit-learn walks its 200 iterations x 5 classes of trees one by one in Python, 11-14 ms
a call for 1-20 states; here every (state, tree) pair steps down its tree at once in numpy,
0.4 ms for one state and 4.7 ms for 20, though slower from about 80 states on (17 against 15 ms
for 100; ``benchmarks/bench_forest.py``, the paper run's lift trees). The answer is
scikit-learn's to the bit: the same comparisons (a missing value goes where the split sends
missing values), the leaves' values added to the baseline in the order of the iterations, and
scikit-learn's own loss turning the sums into probabilities.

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
    left: np.ndarray
    right: np.ndarray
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
                   left=np.where(leaf, own, nodes["left"] + offset).astype(np.intp),
                   right=np.where(leaf, own, nodes["right"] + offset).astype(np.intp),
                   value=nodes["value"].astype(np.float64),
                   baseline=np.asarray(model._baseline_prediction, dtype=np.float64), loss=model._loss)

    def raw(self, states: np.ndarray) -> np.ndarray:
        """(n, trees per iteration): the baseline plus every iteration's leaf value, in order."""
        states = np.asarray(states, dtype=np.float64)  # scikit-learn compares in float64 too
        n, per_iteration = len(states), self.baseline.shape[1]
        node = np.tile(self.roots, n)
        row = np.repeat(np.arange(n), len(self.roots))
        walking = np.arange(len(node))  # the pairs not yet at a leaf
        while len(walking):
            at = node[walking]
            x = states[row[walking], self.feature[at]]
            go_left = (x <= self.threshold[at]) | (np.isnan(x) & self.missing_left[at])
            step = np.where(go_left, self.left[at], self.right[at])
            node[walking] = step
            walking = walking[step != at]
        leaves = self.value[node].reshape(n, len(self.roots) // per_iteration, per_iteration)
        # a cumulative sum adds one iteration after the other, as scikit-learn does
        terms = np.concatenate([np.broadcast_to(self.baseline[None], (n, 1, per_iteration)), leaves], axis=1)
        return np.cumsum(terms, axis=1)[:, -1]

    def predict_proba(self, states: np.ndarray) -> np.ndarray:
        return self.loss.predict_proba(self.raw(states))
