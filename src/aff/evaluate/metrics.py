"""Scores of predictions on arrays: probability matrices, true labels, candidate sets.

Every function takes ``proba`` of shape (n_rows, n_classes) whose rows are distributions
over the classes ``0..n_classes-1`` and ``y_true`` of shape (n_rows,) with integer labels.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.metrics import adjusted_rand_score, normalized_mutual_info_score


def _check(proba: np.ndarray, y_true: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    proba = np.asarray(proba, dtype=float)
    y_true = np.asarray(y_true)
    if proba.ndim != 2:
        raise ValueError(f"proba must be 2-d (rows, classes), got shape {proba.shape}")
    if y_true.shape != (proba.shape[0],):
        raise ValueError(f"y_true shape {y_true.shape} does not match proba rows {proba.shape[0]}")
    if not np.issubdtype(y_true.dtype, np.integer):
        raise ValueError(f"y_true must hold integer labels, got dtype {y_true.dtype}")
    if y_true.size and (y_true.min() < 0 or y_true.max() >= proba.shape[1]):
        raise ValueError(f"y_true labels must lie in [0, {proba.shape[1]}), got [{y_true.min()}, {y_true.max()}]")
    return proba, y_true


def accuracy(y_true: np.ndarray, y_pred: np.ndarray) -> float:
    y_true, y_pred = np.asarray(y_true), np.asarray(y_pred)
    if y_true.shape != y_pred.shape or y_true.ndim != 1:
        raise ValueError(f"y_true {y_true.shape} and y_pred {y_pred.shape} must be equal 1-d shapes")
    return float(np.mean(y_true == y_pred)) if y_true.size else float("nan")


def argmax_accuracy(proba: np.ndarray, y_true: np.ndarray) -> float:
    """Winner-take-all accuracy (the paper's Table 1 and 4); ties go to the lowest class."""
    proba, y_true = _check(proba, y_true)
    return accuracy(y_true, proba.argmax(axis=1))


def threshold_sets(proba: np.ndarray, y_true: np.ndarray, thresholds) -> pd.DataFrame:
    """Candidate sets {x : p(x) > t} for each threshold t (the paper's Tables 2, 3 and 5).

    Columns: ``threshold``, ``hit_rate`` (fraction of rows whose true class is in its
    set), ``mean_set_size`` and ``total_set_size`` (the summed set sizes: the branching
    factor of Table 3), ``exhaustive`` (rows x classes), ``n_rows``.
    """
    proba, y_true = _check(proba, y_true)
    n_rows, n_classes = proba.shape
    true_p = proba[np.arange(n_rows), y_true]
    rows = []
    for t in thresholds:
        sizes = (proba > t).sum(axis=1)
        rows.append({
            "threshold": float(t),
            "hit_rate": float(np.mean(true_p > t)) if n_rows else float("nan"),
            "mean_set_size": float(sizes.mean()) if n_rows else float("nan"),
            "total_set_size": int(sizes.sum()),
            "exhaustive": int(n_rows * n_classes),
            "n_rows": int(n_rows),
        })
    return pd.DataFrame(rows)


def log_loss(proba: np.ndarray, y_true: np.ndarray, eps: float = 1e-12) -> float:
    """Mean negative log-probability of the true class (nats), probabilities clipped at ``eps``."""
    proba, y_true = _check(proba, y_true)
    true_p = np.clip(proba[np.arange(len(y_true)), y_true], eps, 1.0)
    return float(-np.mean(np.log(true_p)))


def calibration_bins(proba: np.ndarray, y_true: np.ndarray, n_bins: int = 10) -> pd.DataFrame:
    """Top-1 reliability table: equal-width confidence bins (the last one closed at 1).

    Columns: ``bin_low``, ``bin_high``, ``count``, ``confidence`` (mean top-1 probability),
    ``accuracy`` (fraction of rows whose argmax is right); empty bins have NaN means.
    """
    proba, y_true = _check(proba, y_true)
    confidence = proba.max(axis=1)
    correct = proba.argmax(axis=1) == y_true
    edges = np.linspace(0.0, 1.0, n_bins + 1)
    index = np.clip(np.digitize(confidence, edges[1:-1], right=True), 0, n_bins - 1)
    rows = []
    for b in range(n_bins):
        in_bin = index == b
        count = int(in_bin.sum())
        rows.append({
            "bin_low": float(edges[b]), "bin_high": float(edges[b + 1]), "count": count,
            "confidence": float(confidence[in_bin].mean()) if count else float("nan"),
            "accuracy": float(correct[in_bin].mean()) if count else float("nan"),
        })
    return pd.DataFrame(rows)


def expected_calibration_error(proba: np.ndarray, y_true: np.ndarray, n_bins: int = 10) -> float:
    """ECE: sum over bins of (bin share of rows) x |accuracy - confidence|."""
    table = calibration_bins(proba, y_true, n_bins)
    filled = table[table["count"] > 0]
    if filled.empty:
        return float("nan")
    weights = filled["count"] / filled["count"].sum()
    return float((weights * (filled["accuracy"] - filled["confidence"]).abs()).sum())


def confusion_matrix(y_true: np.ndarray, y_pred: np.ndarray, n_classes: int) -> pd.DataFrame:
    """Counts with true classes as rows and predicted classes as columns, all classes shown."""
    y_true, y_pred = np.asarray(y_true), np.asarray(y_pred)
    for name, y in (("y_true", y_true), ("y_pred", y_pred)):
        if y.size and (y.min() < 0 or y.max() >= n_classes):
            raise ValueError(f"{name} labels must lie in [0, {n_classes}), got [{y.min()}, {y.max()}]")
    counts = np.zeros((n_classes, n_classes), dtype=np.int64)
    np.add.at(counts, (y_true, y_pred), 1)
    labels = list(range(n_classes))
    return pd.DataFrame(counts, index=pd.Index(labels, name="true"), columns=pd.Index(labels, name="predicted"))


def purity(categories: np.ndarray, truth: np.ndarray) -> float:
    """Fraction of rows whose category's most common true label is their own."""
    table = pd.crosstab(np.asarray(categories), np.asarray(truth))
    return float(table.max(axis=1).sum() / table.values.sum()) if table.size else float("nan")


def cluster_quality(categories: np.ndarray, truth: np.ndarray) -> dict[str, float]:
    """Learned categories against true labels: NMI (arithmetic mean), ARI, purity."""
    categories, truth = np.asarray(categories), np.asarray(truth)
    if categories.shape != truth.shape:
        raise ValueError(f"categories {categories.shape} and truth {truth.shape} must have one shape")
    return {
        "nmi": float(normalized_mutual_info_score(truth, categories)),
        "ari": float(adjusted_rand_score(truth, categories)),
        "purity": purity(categories, truth),
    }
