"""The sweep summary: one row per (object K, bottleneck) point of the grid, from each
point's ``metrics.json``."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Sequence

import pandas as pd

from aff.evaluate.files import METRICS_FILE
from aff.learn import layout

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


def metrics_path(exp_dir: str | os.PathLike, object_k: int, bottleneck: int) -> Path:
    return layout.point_dir(exp_dir, object_k, bottleneck) / METRICS_FILE


def read_point_metrics(exp_dir: str | os.PathLike, object_k: int, bottleneck: int) -> dict[str, float]:
    path = metrics_path(exp_dir, object_k, bottleneck)
    with open(path) as fh:
        return json.load(fh)


def sweep_summary(exp_dir: str | os.PathLike, points: Sequence[tuple[int, int]]) -> pd.DataFrame:
    """The summary table; every point must have been evaluated (names the missing ones)."""
    missing = [str(metrics_path(exp_dir, k, b)) for k, b in points if not metrics_path(exp_dir, k, b).is_file()]
    if missing:
        raise FileNotFoundError(f"sweep points not evaluated yet (run evaluate_point for them): {missing}")
    rows = []
    for k, b in points:
        values = read_point_metrics(exp_dir, k, b)
        rows.append({"object_k": k, "bottleneck": b, **{m: values.get(m, float("nan")) for m in SUMMARY_METRICS}})
    return pd.DataFrame(rows)
