"""The SVM baselines of [29] (paper section 4.3 and Table 4).

``BASELINES`` maps each baseline's name to its inputs and target:

==============================  ===========================  =================
name                            inputs                       target
==============================  ===========================  =================
``effect_from_object_action``   object + action              effect_category
``object_from_effect_action``   effect + action              object_category
``action_from_object_effect``   object + effect              action
``effect_from_action``          action                       effect_category
``effect_from_object``          object                       effect_category
==============================  ===========================  =================

where *object* = the ``init_*`` features ``object_set`` (``inputs.object_set``) selects (all 43
by default; ``aff.learn.inputs.object_view``), *effect* = all ``effect_*`` features (43; the
caller applies ``inputs.vanished_effect`` with ``aff.learn.inputs.effect_view``),
*action* = one-hot over ``aff.data.shards.ACTIONS`` (4 columns, that order), and *action*
as a target is its index 0..3 in that order. ``baseline_xy(name, features_df,
categories_df)`` assembles (X, y) for any rows, in ``features_df`` row order, so that
training and evaluation build inputs identically; ``categories_df`` (``interaction_id``,
``effect_category`` and, for ``object_from_effect_action``, ``object_category``) is
matched on ``interaction_id``.

``BaselineSVM`` standardises the inputs (statistics of the fitted rows) and trains an exact
scikit-learn ``SVC`` on a stratified subsample of at most ``max_train_rows`` rows (exact
RBF SVC on all ~38,000 paper-scale rows takes 10 s to 4 min per model here;
``benchmarks/bench_svm.py`` prints time and test accuracy of both). Models are persisted with
joblib (``save_baseline`` / ``load_baseline``); ``save_baseline(model, path, inputs)`` records
the ``inputs`` section the model was trained with (``inputs_``), and ``load_baseline(path,
inputs)`` refuses a model trained with other inputs.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from itertools import combinations
from typing import Mapping

import joblib
import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.metrics.pairwise import pairwise_kernels
from sklearn.model_selection import train_test_split
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from aff.config import ConfigError
from aff.data.atomic import atomic_path
from aff.data.shards import ACTIONS
from aff.learn.inputs import action_index, effect_columns, object_inputs


@dataclass(frozen=True)
class Baseline:
    inputs: tuple[str, ...]  # blocks among "object", "effect", "action"
    target: str  # "effect_category", "object_category" or "action"


BASELINES = {
    "effect_from_object_action": Baseline(("object", "action"), "effect_category"),
    "object_from_effect_action": Baseline(("effect", "action"), "object_category"),
    "action_from_object_effect": Baseline(("object", "effect"), "action"),
    "effect_from_action": Baseline(("action",), "effect_category"),
    "effect_from_object": Baseline(("object",), "effect_category"),
}


def one_hot_actions(df: pd.DataFrame) -> np.ndarray:
    """(n, 4) one-hot of ``df.action`` in ``ACTIONS`` order."""
    return np.eye(len(ACTIONS))[action_index(df)]


def baseline_xy(name: str, features_df: pd.DataFrame, categories_df: pd.DataFrame | None = None, *,
                object_set: str = "all") -> tuple[np.ndarray, np.ndarray]:
    """Inputs and targets of baseline ``name`` for the rows of ``features_df``."""
    if name not in BASELINES:
        raise ValueError(f"SVM baseline {name!r} unknown; expected one of {list(BASELINES)}")
    spec = BASELINES[name]
    blocks = {
        "object": lambda: object_inputs(features_df, object_set),
        "effect": lambda: features_df[effect_columns(features_df)].to_numpy(dtype=np.float64),
        "action": lambda: one_hot_actions(features_df),
    }
    X = np.hstack([blocks[b]() for b in spec.inputs])
    if spec.target == "action":
        return X, action_index(features_df)
    if categories_df is None or spec.target not in categories_df.columns:
        raise ValueError(f"SVM baseline {name!r} needs a categories table with column {spec.target!r}")
    y = categories_df.set_index("interaction_id")[spec.target].reindex(features_df["interaction_id"])
    if y.isna().any():
        missing = features_df["interaction_id"].to_numpy()[y.isna().to_numpy()]
        raise ValueError(f"SVM baseline {name!r}: no {spec.target} for interaction_id {missing[0]} "
                         f"({len(missing)} rows missing from the categories table)")
    return X, y.to_numpy(dtype=np.int64)


# rows per kernel matrix in predict: 2,048 x 5,000 support vectors is 80 MB
_PREDICT_CHUNK = 2048


class BaselineSVM(ClassifierMixin, BaseEstimator):
    """Standardised inputs + exact ``SVC``, trained on at most ``max_train_rows`` rows.

    Exact RBF SVC costs about quadratic time in the rows, so by default it is trained on a stratified random subsample of the rows
    (``max_train_rows``; ``None`` = all of them); ``benchmarks/bench_svm.py`` measures
    its test accuracy against SVC on every row. The scaler sees every row.
    """

    def __init__(self, kernel: str = "rbf", C: float = 1.0, gamma: float | str = "scale",
                 max_train_rows: int | None = 16000, random_state: int = 0):
        self.kernel = kernel
        self.C = C
        self.gamma = gamma
        self.max_train_rows = max_train_rows
        self.random_state = random_state

    def fit(self, X: np.ndarray, y: np.ndarray) -> "BaselineSVM":
        X, y = np.asarray(X, dtype=np.float64), np.asarray(y)
        self.scaler_ = StandardScaler().fit(X)
        Xs = self.scaler_.transform(X)
        if self.max_train_rows is not None and len(X) > self.max_train_rows:
            # stratified, so that rare categories keep their share of the subsample: that needs two
            # rows of each and room for one of each on both sides of the split, else a plain draw
            _, counts = np.unique(y, return_counts=True)
            room = min(self.max_train_rows, len(X) - self.max_train_rows)
            stratify = y if counts.min() >= 2 and len(counts) <= room else None
            Xs, _, y, _ = train_test_split(Xs, y, train_size=self.max_train_rows, stratify=stratify,
                                           random_state=self.random_state)
        # kernel cache of 1 GB (default 200 MB): fewer kernel recomputations on ~10^4 rows
        self.svc_ = SVC(kernel=self.kernel, C=self.C, gamma=self.gamma, cache_size=1000,
                        random_state=self.random_state).fit(Xs, y)
        self.classes_ = self.svc_.classes_
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        """``svc_.predict`` of the standardised rows: libsvm's one-against-one vote, each pair's
        decision summed over the support vectors of its two classes, ties to the lower class.

        libsvm computes the kernel one row and support vector at a time; here each chunk of
        rows gets its kernel matrix from one BLAS product (``pairwise_kernels``): eight times
        faster on 20,000 rows of the paper run's SVM, and the planner asks for thousands of
        states per search (docs/planning-measurements.md, "The SVM's predictions"). The sums
        differ from libsvm's in their last bits only (tests/test_learn_svm.py compares the two).
        """
        svc = self.svc_
        X = np.asarray(X, dtype=np.float64)
        if len(X) == 0:  # no rows to ask about (a split without test rows): no answers, as sklearn's scaler refuses
            return svc.classes_[:0]
        Xs = self.scaler_.transform(X)
        # libsvm's own coefficients and intercepts (-rho): for two classes sklearn shows them negated
        coef, intercept = svc._dual_coef_, svc._intercept_
        bounds = np.concatenate([[0], np.cumsum(svc.n_support_)])
        own = [slice(bounds[c], bounds[c + 1]) for c in range(len(svc.classes_))]
        votes = np.zeros((len(Xs), len(svc.classes_)), dtype=np.int64)
        for lo in range(0, len(Xs), _PREDICT_CHUNK):
            K = pairwise_kernels(Xs[lo:lo + _PREDICT_CHUNK], svc.support_vectors_, metric=svc.kernel,
                                 filter_params=True, gamma=svc._gamma, degree=svc.degree, coef0=svc.coef0)
            for pair, (i, j) in enumerate(combinations(range(len(svc.classes_)), 2)):
                decision = K[:, own[i]] @ coef[j - 1, own[i]] + K[:, own[j]] @ coef[i, own[j]] + intercept[pair]
                votes[lo:lo + len(K), i] += decision > 0
                votes[lo:lo + len(K), j] += decision <= 0
        return svc.classes_[np.argmax(votes, axis=1)]  # argmax: the first class of the most votes


# the inputs keys a baseline depends on, and their defaults (a model saved without inputs_ had these)
INPUT_DEFAULTS = {"object_set": "all", "vanished_effect": "zeros"}


def save_baseline(model: BaselineSVM, path: str | os.PathLike, inputs: Mapping | None = None) -> None:
    """Persist ``model``, recording the ``inputs`` section (default: the contract's) as ``inputs_``."""
    model.inputs_ = {k: (inputs or {}).get(k, default) for k, default in INPUT_DEFAULTS.items()}
    with atomic_path(path) as tmp:
        joblib.dump(model, tmp)


def load_baseline(path: str | os.PathLike, inputs: Mapping | None = None) -> BaselineSVM:
    """A baseline written by :func:`save_baseline` (joblib: only load trusted files); with
    ``inputs``, a ConfigError unless it was trained with those ``inputs`` keys."""
    model = joblib.load(path)
    if not isinstance(model, BaselineSVM):
        raise ValueError(f"{path}: not a BaselineSVM (found {type(model).__name__})")
    if inputs is not None:
        saved = getattr(model, "inputs_", INPUT_DEFAULTS)
        for key in INPUT_DEFAULTS:
            if saved.get(key) != inputs[key]:
                raise ConfigError(f"inputs.{key}", inputs[key],
                                  f"{saved.get(key)!r}, what the SVM {path} was trained with; rerun its learning stage")
    return model
