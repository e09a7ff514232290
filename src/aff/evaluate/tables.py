"""The paper's Tables 1-5 and the network's scores for one sweep point, as DataFrames.

Inputs are arrays only: the network's :class:`~aff.evaluate.queries.Answer` per question,
the (action, object) tuple answer, and each SVM's (y_true, y_pred) on the same test rows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from aff.evaluate import metrics
from aff.evaluate.queries import FULL_QUESTIONS, MISSING_QUESTIONS, QUESTIONS, Answer

GIVEN = {name: " + ".join(evidence) for name, (_, evidence) in QUESTIONS.items()}


@dataclass(frozen=True)
class Thresholds:
    sets: Sequence[float]  # Table 2
    tuples: Sequence[float]  # Table 3
    missing: Sequence[float]  # Table 5


def _svm_accuracy(svm: Mapping[str, tuple[np.ndarray, np.ndarray]], name: str) -> float:
    y_true, y_pred = svm[name]
    return metrics.accuracy(np.asarray(y_true), np.asarray(y_pred))


def argmax_table(answers: Mapping[str, Answer], svm, names: Sequence[str]) -> pd.DataFrame:
    """Tables 1 and 4: winner-take-all accuracy of the network beside the SVM's."""
    return pd.DataFrame([{
        "prediction": name, "given": GIVEN[name],
        "svm_accuracy": _svm_accuracy(svm, name),
        "bn_accuracy": metrics.argmax_accuracy(answers[name].proba, answers[name].y_true),
        "n_rows": len(answers[name].y_true),
    } for name in names])


def threshold_table(answers: Mapping[str, Answer], svm, names: Sequence[str], thresholds) -> pd.DataFrame:
    """Tables 2 and 5: hit rate and mean set size of {x : p(x) > t}; the SVM as a set of one."""
    parts = []
    for name in names:
        answer = answers[name]
        n_rows, n_states = answer.proba.shape
        sets = metrics.threshold_sets(answer.proba, answer.y_true, thresholds)
        bn = pd.DataFrame({"prediction": name, "method": "bn", "n_states": n_states, "threshold": sets["threshold"],
                           "hit_rate": sets["hit_rate"], "mean_set_size": sets["mean_set_size"], "n_rows": n_rows})
        svm_row = pd.DataFrame([{"prediction": name, "method": "svm", "n_states": n_states, "threshold": np.nan,
                                 "hit_rate": _svm_accuracy(svm, name), "mean_set_size": 1.0, "n_rows": n_rows}])
        parts += [svm_row, bn]
    return pd.concat(parts, ignore_index=True)


def tuple_table(tuples: Answer, thresholds) -> pd.DataFrame:
    """Table 3: (action, object) tuples searched given only the effect, vs exhaustive search."""
    sets = metrics.threshold_sets(tuples.proba, tuples.y_true, thresholds)
    return pd.DataFrame({
        "threshold": sets["threshold"], "n_test": sets["n_rows"],
        "tuples_searched": sets["total_set_size"], "exhaustive": sets["exhaustive"],
        "fraction_searched": sets["total_set_size"] / sets["exhaustive"].clip(lower=1),
        "mean_tuples_per_row": sets["mean_set_size"], "accuracy": sets["hit_rate"],
    })


def network_scores(answers: Mapping[str, Answer], tuples: Answer, n_bins: int, eps: float) -> pd.DataFrame:
    """Log-loss (nats), expected calibration error and argmax accuracy per question."""
    rows = []
    for name, answer in [*answers.items(), ("action_object_tuple", tuples)]:
        rows.append({
            "question": name,
            "log_loss": metrics.log_loss(answer.proba, answer.y_true, eps),
            "ece": metrics.expected_calibration_error(answer.proba, answer.y_true, n_bins),
            "accuracy": metrics.argmax_accuracy(answer.proba, answer.y_true),
            # log(n_states) is the log-loss of a uniform guess: the scale to read log_loss against
            "uniform_log_loss": float(np.log(answer.proba.shape[1])),
            "n_rows": len(answer.y_true),
            "n_undefined": answer.n_undefined,
        })
    return pd.DataFrame(rows)


def calibration_table(answers: Mapping[str, Answer], n_bins: int) -> pd.DataFrame:
    parts = []
    for name in FULL_QUESTIONS:
        table = metrics.calibration_bins(answers[name].proba, answers[name].y_true, n_bins)
        table.insert(0, "question", name)
        parts.append(table)
    return pd.concat(parts, ignore_index=True)


def confusion_tables(answers: Mapping[str, Answer], svm) -> dict[str, pd.DataFrame]:
    """``confusion_<method>_<question>``: true states as rows, predictions as columns."""
    tables = {}
    for name in (*FULL_QUESTIONS, *MISSING_QUESTIONS):
        n_states = answers[name].proba.shape[1]
        tables[f"confusion_bn_{name}"] = metrics.confusion_matrix(answers[name].y_true, answers[name].y_pred, n_states)
        y_true, y_pred = svm[name]
        tables[f"confusion_svm_{name}"] = metrics.confusion_matrix(np.asarray(y_true), np.asarray(y_pred), n_states)
    return tables


def point_tables(answers: Mapping[str, Answer], tuples: Answer, svm, thresholds: Thresholds,
                 calibration_bins: int, log_loss_eps: float) -> dict[str, pd.DataFrame]:
    """Every table of one sweep point, keyed by its file stem."""
    missing = [name for name in QUESTIONS if name not in svm]
    if missing:
        raise KeyError(f"SVM predictions missing for {missing}; expected one per question {list(QUESTIONS)}")
    for name in QUESTIONS:
        y_true, y_pred = svm[name]
        if len(y_true) != len(answers[name].y_true) or len(y_pred) != len(y_true):
            raise ValueError(f"SVM {name!r} has {len(y_pred)} predictions for {len(answers[name].y_true)} test rows")
    return {
        "table1_argmax": argmax_table(answers, svm, FULL_QUESTIONS),
        "table2_threshold_sets": threshold_table(answers, svm, FULL_QUESTIONS, thresholds.sets),
        "table3_action_object_tuples": tuple_table(tuples, thresholds.tuples),
        "table4_missing_argmax": argmax_table(answers, svm, MISSING_QUESTIONS),
        "table5_missing_threshold_sets": threshold_table(answers, svm, MISSING_QUESTIONS, thresholds.missing),
        "network_scores": network_scores(answers, tuples, calibration_bins, log_loss_eps),
        "calibration": calibration_table(answers, calibration_bins),
        **confusion_tables(answers, svm),
    }


def flat_metrics(tables: Mapping[str, pd.DataFrame]) -> dict[str, float]:
    """metrics.json: one number per name, accuracies as fractions in [0, 1]."""
    out: dict[str, float] = {}
    for table_name in ("table1_argmax", "table4_missing_argmax"):
        for row in tables[table_name].itertuples():
            out[f"bn_{row.prediction}_acc"] = float(row.bn_accuracy)
            out[f"svm_{row.prediction}_acc"] = float(row.svm_accuracy)
    for table_name in ("table2_threshold_sets", "table5_missing_threshold_sets"):
        for row in tables[table_name][lambda t: t["method"] == "bn"].itertuples():
            out[f"bn_{row.prediction}_hit_p{row.threshold:g}"] = float(row.hit_rate)
            out[f"bn_{row.prediction}_setsize_p{row.threshold:g}"] = float(row.mean_set_size)
    for row in tables["table3_action_object_tuples"].itertuples():
        out[f"tuple_acc_p{row.threshold:g}"] = float(row.accuracy)
        out[f"tuple_searched_p{row.threshold:g}"] = float(row.tuples_searched)
    out["tuple_exhaustive"] = float(tables["table3_action_object_tuples"]["exhaustive"].iloc[0])
    for row in tables["network_scores"].itertuples():
        out[f"bn_{row.question}_log_loss"] = float(row.log_loss)
        out[f"bn_{row.question}_ece"] = float(row.ece)
    return out
