"""Names of everything evaluation writes (light: the Snakefile may import it at parse time).

Per sweep point ``<exp>/sweep/object_k~K/bottleneck~B/``: ``tables/<TABLES>.csv``,
``figures/<FIGURES>``, ``metrics.json`` (written last). Per experiment ``<exp>/``:
``sweep_summary.csv``, ``report.md`` (written last), ``tracking/store.json``.
"""

from __future__ import annotations

import os
from pathlib import Path

METRICS_FILE = "metrics.json"
TABLES_DIR = "tables"
FIGURES_DIR = "figures"
SUMMARY_FILE = "sweep_summary.csv"
REPORT_FILE = "report.md"
STORE_FILE = "tracking/store.json"

_QUESTIONS = ("effect", "object", "action", "effect_from_action", "effect_from_object")
TABLES = (
    "table1_argmax", "table2_threshold_sets", "table3_action_object_tuples", "table4_missing_argmax",
    "table5_missing_threshold_sets", "network_scores", "calibration",
    *(f"confusion_{method}_{q}" for q in _QUESTIONS for method in ("bn", "svm")),
    "cluster_quality", "object_contingency", "effects_by_type_action",
)
FIGURES = {
    "latent_space.png": "Fig. 5: object categories in the latent space, several views; bottom row by true object type",
    "effect_prototypes.png": "effect category prototypes (mean non-shape effect per category)",
    "threshold_curves.png": "threshold sets: hit rate and set size against the threshold, SVM as a point",
    "confusion_matrices.png": "confusion matrices, network and SVM",
    "p_effect_given_object_action.png": "p(e | o, a) of the network",
}


def point_outputs(point_dir: str | os.PathLike) -> list[Path]:
    """Every file ``evaluate_point`` writes into ``point_dir`` (for Snakemake's ``output:``)."""
    point_dir = Path(point_dir)
    return ([point_dir / TABLES_DIR / f"{name}.csv" for name in TABLES]
            + [point_dir / FIGURES_DIR / name for name in FIGURES] + [point_dir / METRICS_FILE])
