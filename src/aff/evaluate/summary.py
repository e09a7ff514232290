"""The sweep summary: one row per (object K, bottleneck) point of the grid, from each
point's ``metrics.json``; and its heat maps, one headline number each over the grid."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import pandas as pd

from aff.evaluate import paper_numbers as paper
from aff.paths import SWEEP_HEATMAPS, ExperimentPaths

# the columns a reader compares across the grid, in this order (all from metrics.json)
SUMMARY_METRICS = (
    "bn_effect_acc", "svm_effect_acc", "bn_object_acc", "svm_object_acc", "bn_action_acc", "svm_action_acc",
    "bn_effect_from_action_acc", "svm_effect_from_action_acc", "bn_effect_from_object_acc",
    "svm_effect_from_object_acc", "tuple_acc_p0.25", "tuple_searched_p0.25", "tuple_exhaustive",
    "bn_effect_log_loss", "bn_object_log_loss", "bn_action_log_loss", "bn_effect_ece",
    "object_nmi", "object_ari", "object_purity", "n_test",
)


# the paper's value of each heat map's number at its own point (K = 7, a 3-d latent space);
# it gives no NMI
PAPER_AT_REFERENCE = {
    "bn_effect_acc": paper.TABLE1["bn"]["effect"],
    "bn_object_acc": paper.TABLE1["bn"]["object"],
    "bn_action_acc": paper.TABLE1["bn"]["action"],
    "tuple_acc_p0.25": paper.TABLE3[0.25]["accuracy"],
}
# numbers shown as a fraction, not a percentage
FRACTIONS = ("object_nmi",)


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


def sweep_heatmaps(summary: pd.DataFrame, reference: tuple[int, int], exp: ExperimentPaths) -> list[Path]:
    """Draw every SWEEP_HEATMAPS figure of the summary; returns their paths."""
    from aff.evaluate.figures import sweep_heatmap

    for metric, title in SWEEP_HEATMAPS.items():
        values = summary[["object_k", "bottleneck", metric]].rename(columns={metric: "value"})
        sweep_heatmap(values, f"{title}, test split", reference, exp.sweep_heatmap(metric),
                      paper_value=PAPER_AT_REFERENCE.get(metric), percent=metric not in FRACTIONS)
    return exp.sweep_heatmaps
