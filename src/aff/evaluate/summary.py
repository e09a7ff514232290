"""The sweep summary: one row per (object K, bottleneck) point of the grid, from each
point's ``metrics.json``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import pandas as pd

from aff.paths import ExperimentPaths

# the columns a reader compares across the grid, in this order (all from metrics.json)
SUMMARY_METRICS = (
    "bn_effect_acc", "svm_effect_acc", "bn_object_acc", "svm_object_acc", "bn_action_acc", "svm_action_acc",
    "bn_effect_from_action_acc", "svm_effect_from_action_acc", "bn_effect_from_object_acc",
    "svm_effect_from_object_acc", "tuple_acc_p0.25", "tuple_searched_p0.25", "tuple_exhaustive",
    "bn_effect_log_loss", "bn_object_log_loss", "bn_action_log_loss", "bn_effect_ece",
    "object_nmi", "object_ari", "object_purity", "n_test",
)


def grid(object_ks: Sequence[int], bottlenecks: Sequence[int]) -> list[tuple[int, int]]:
    return [(k, b) for k in object_ks for b in bottlenecks]


def read_point_metrics(exp: ExperimentPaths, object_k: int, bottleneck: int) -> dict[str, float]:
    with open(exp.point(object_k, bottleneck).metrics) as fh:
        return json.load(fh)


def sweep_summary(exp: ExperimentPaths, points: Sequence[tuple[int, int]]) -> pd.DataFrame:
    """The summary table; every point must have been evaluated (names the missing ones)."""
    metrics: list[Path] = [exp.point(k, b).metrics for k, b in points]
    missing = [str(path) for path in metrics if not path.is_file()]
    if missing:
        raise FileNotFoundError(f"sweep points not evaluated yet (run evaluate_point for them): {missing}")
    rows = []
    for k, b in points:
        values = read_point_metrics(exp, k, b)
        rows.append({"object_k": k, "bottleneck": b, **{m: values.get(m, float("nan")) for m in SUMMARY_METRICS}})
    return pd.DataFrame(rows)
