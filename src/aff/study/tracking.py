"""A study's MLflow run: one parent run ``study/<name>`` per study in the experiment's
MLflow experiment (tag ``aff.role`` = study, ``aff.study`` = the name; a rerun replaces it).

It holds the comparison's numbers as metrics, ``<label>.<metric>_mean`` and ``_sd`` (and
``<label>.n_seeds``), with ``<label>`` the study's name for a variant (``pca``, or
``pca@object_k~7/bottleneck~3`` when the study has several points); ``comparison.csv``,
``.md`` and ``.png`` as artifacts; and the table ``members``: label, seed, variant folder,
point and MLflow run id of every variant x seed.

Members. A study's runs are point runs that ``evaluate_point`` logged, found by their tags
``aff.point`` and ``aff.variant``; both come from the ``metrics.json`` path of each
:class:`~aff.study.compare.StudyRun`, which lies at ``<exp>/[variants/<variant>/]sweep/
object_k~K/bottleneck~B/``. An MLflow run has one parent and a base point run is usually
already a child of its sweep run, so membership is the tag ``aff.study.<name>`` = label on
every member (filter the runs table on it), and the study run becomes the parent
(``mlflow.parentRunId``) only of members with no parent yet (the variants' runs: no sweep
summarises them) or whose parent was the study run being replaced. A point rerun keeps both
(``aff.track.log_point``).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Sequence

import pandas as pd
from omegaconf import DictConfig

from aff import track
from aff.study.compare import Comparison, StudyRun
from aff.variants import BASE, VARIANTS_DIR

_SWEEP_DIR = "sweep"
_NOT_IN_A_NAME = re.compile(r"[^/\w.\- ]")  # what MLflow refuses in metric names


def member(run: StudyRun) -> tuple[str, str]:
    """(variant folder name, point) of a study run, read from its ``metrics.json`` path."""
    point_dir = Path(run.metrics).parent
    up = point_dir.parents
    if len(up) < 3 or up[1].name != _SWEEP_DIR or not up[0].name.startswith("object_k~") \
            or not point_dir.name.startswith("bottleneck~"):
        raise ValueError(f"variant {run.variant!r} seed {run.seed}: {run.metrics} is not a sweep point's metrics.json; "
                         f"expected <exp>/[{VARIANTS_DIR}/<variant>/]{_SWEEP_DIR}/object_k~K/bottleneck~B/metrics.json")
    root = up[2]
    variant = root.name if root.parent.name == VARIANTS_DIR else BASE
    return variant, f"{up[0].name}/{point_dir.name}"


def members(runs: Sequence[StudyRun]) -> pd.DataFrame:
    """One row per study run: label, seed, variant (folder name), point, metrics path."""
    rows = []
    for run in runs:
        variant, point = member(run)
        rows.append({"label": run.variant, "seed": int(run.seed), "variant": variant, "point": point,
                     "metrics": str(run.metrics)})
    return pd.DataFrame(rows, columns=["label", "seed", "variant", "point", "metrics"])


def study_metrics(comparison: Comparison) -> dict[str, float]:
    """``<label>.<metric>_mean`` and ``_sd`` of every variant and metric, and ``<label>.n_seeds``."""
    values: dict[str, float] = {}
    for row in comparison.table.to_dict("records"):
        label = _NOT_IN_A_NAME.sub("_", str(row["variant"]))
        values[f"{label}.n_seeds"] = float(row["n_seeds"])
        for m in comparison.metrics:
            for stat in ("mean", "sd"):
                values[f"{label}.{m.key}_{stat}"] = float(row[f"{m.key}_{stat}"])
    return values


def track_study(cfg: DictConfig, study: str, runs: Sequence[StudyRun], comparison: Comparison) -> str:
    """Log study ``study``'s parent run (see the module doc); return its run id."""
    uri, artifacts = track.configured_store(cfg.tracking)
    table = members(runs)
    labels = comparison.table["variant"].tolist()
    params = {"study": study, "reference": comparison.reference, "variants": " ".join(labels),
              "seeds": " ".join(map(str, sorted(table["seed"].unique())))}
    return track.log_study(cfg.exp_name, study, table, params, study_metrics(comparison),
                           [(path, "") for path in comparison.paths], uri=uri, artifact_location=artifacts)
