"""The evaluation's MLflow runs: what of a point or a sweep goes into ``aff.track``."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Mapping

import pandas as pd
from omegaconf import DictConfig

import aff.config
from aff import track
from aff.evaluate.files import FIGURES_DIR, TABLES_DIR


def point_name(object_k: int, bottleneck: int) -> str:
    """The run name and ``aff.point`` tag of a sweep point (its folder below ``sweep/``)."""
    return f"object_k~{object_k}/bottleneck~{bottleneck}"


def _mlflow_tables(tables: Mapping[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
    """Tables with plain string column names; the confusion matrices keep their true class."""
    out = {}
    for name, table in tables.items():
        table = table.reset_index() if name.startswith("confusion_") else table
        out[name] = table.set_axis([str(c) for c in table.columns], axis=1)
    return out


def track_point(cfg: DictConfig, point_dir: Path, values: Mapping[str, float], tables: Mapping[str, pd.DataFrame],
                models: Iterable[tuple[Path, str]]) -> str:
    uri, artifacts = track.configured_store(cfg.tracking)
    params = track.flatten(aff.config.to_container(cfg))
    files = [(Path(point_dir) / FIGURES_DIR, "figures"), (Path(point_dir) / TABLES_DIR, "tables_csv"), *models]
    return track.log_point(cfg.exp_name, point_name(cfg.cluster.object_k, cfg.ae.bottleneck), params, values,
                           _mlflow_tables(tables), files, uri=uri, artifact_location=artifacts)


def track_sweep(cfg: DictConfig, points: Iterable[str], values: Mapping[str, float],
                tables: Mapping[str, pd.DataFrame], files: Iterable[tuple[Path, str]]) -> str:
    uri, artifacts = track.configured_store(cfg.tracking)
    params = track.flatten(aff.config.to_container(cfg))
    return track.log_sweep(cfg.exp_name, points, params, values, _mlflow_tables(tables), files, uri=uri,
                           artifact_location=artifacts)


def create_store(cfg: DictConfig) -> tuple[str, str]:
    """Create the store and the experiment once, before parallel jobs log; (uri, experiment id)."""
    uri, artifacts = track.configured_store(cfg.tracking)
    _, experiment_id = track.ensure_experiment(cfg.exp_name, uri, artifacts)
    return uri, experiment_id
