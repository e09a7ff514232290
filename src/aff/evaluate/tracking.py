"""The evaluation's MLflow runs: what of a point or a sweep goes into ``aff.track``."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Mapping

import pandas as pd
from omegaconf import DictConfig

from aff import track
from aff.paths import POINT_FIGURES, POINT_TABLES, STRUCTURE_FILES, ExperimentPaths, point_name, structure_stage


def _mlflow_tables(tables: Mapping[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
    """Tables with plain string column names; the confusion matrices keep their true class."""
    out = {}
    for name, table in tables.items():
        table = table.reset_index() if name.startswith("confusion_") else table
        out[name] = table.set_axis([str(c) for c in table.columns], axis=1)
    return out


def track_point(cfg: DictConfig, exp: ExperimentPaths, values: Mapping[str, float],
                tables: Mapping[str, pd.DataFrame], models: Iterable[tuple[Path, str]]) -> str:
    """The point's run in its evaluation's variant (``exp.variant("evaluate_point")``)."""
    uri, artifacts = track.configured_store(cfg.tracking)
    k, b = cfg.cluster.object_k, cfg.ae.bottleneck
    point = exp.point(k, b)
    files = [*((point.table(name), "tables_csv") for name in POINT_TABLES),
             *((point.figures_dir / name, "figures") for name in POINT_FIGURES), *models]
    # the run's ``aff.point`` tag: the point's folder below ``sweep/``
    return track.log_point(cfg.exp_name, point_name(k, b), track.run_params(cfg, exp, "evaluate_point"), values,
                           _mlflow_tables(tables), files, uri=uri, artifact_location=artifacts,
                           variant=exp.variant("evaluate_point"))


def track_sweep(cfg: DictConfig, exp: ExperimentPaths, points: Iterable[str], values: Mapping[str, float],
                tables: Mapping[str, pd.DataFrame], files: Iterable[tuple[Path, str]]) -> str:
    """The summary's parent run in its variant; its children are the runs of ``points``
    evaluated for this run (``exp.variant("evaluate_point")``), never another variant's."""
    uri, artifacts = track.configured_store(cfg.tracking)
    return track.log_sweep(cfg.exp_name, points, track.run_params(cfg, exp, "summarize"), values,
                           _mlflow_tables(tables), files, uri=uri, artifact_location=artifacts,
                           variant=exp.variant("summarize"), points_variant=exp.variant("evaluate_point"))


def create_store(cfg: DictConfig) -> dict:
    """Create the store and the experiment once, before parallel jobs log; the record of
    ``tracking/store.json``: the uri, the experiment's name and id, and when the experiment was
    created (ms), which tells a new store from the old one at the same uri: the jobs that log
    read the record, so a store made anew reruns them (Snakemake compares a small input's
    bytes with those it last ran on), also after a --forcerun that stopped halfway."""
    uri, artifacts = track.configured_store(cfg.tracking)
    client, experiment_id = track.ensure_experiment(cfg.exp_name, uri, artifacts)
    return {"uri": uri, "experiment": cfg.exp_name, "experiment_id": experiment_id,
            "created_ms": client.get_experiment(experiment_id).creation_time}


def track_structure(cfg: DictConfig, exp: ExperimentPaths, name: str, metrics: Mapping,
                    edges: pd.DataFrame) -> str:
    """One structure's run (role ``structure``, point ``structure/<name>``): its numeric
    metrics, the edge list as a table, the DAG figure and the edge list's CSV."""
    uri, artifacts = track.configured_store(cfg.tracking)
    folder = exp.structure_dir(name)
    values = {k: v for k, v in metrics.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    files = [(folder / f, "") for f in STRUCTURE_FILES if f != "metrics.json"]
    stage = structure_stage(name)
    return track.log_point(cfg.exp_name, f"structure/{name}", track.run_params(cfg, exp, stage), values,
                           {"edges": edges}, files, uri=uri, artifact_location=artifacts, role="structure",
                           variant=exp.variant(stage))
