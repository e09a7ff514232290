"""MLflow tracking: one experiment per Hydra experiment, one run per sweep point,
one parent run per sweep summary grouping the points.

The store defaults to a SQLite file at a fixed absolute path in the project
(``<project root>/mlflow.db``) so that every job logs to the same place whatever its
working directory; ``MLFLOW_TRACKING_URI`` overrides it and ``tracking.uri`` overrides
both. Artifacts go beside the SQLite file (``mlartifacts/``) unless told otherwise.

Creating a fresh SQLite store runs MLflow's schema migrations, and two processes doing
that at once crash; :func:`ensure_store` therefore takes a file lock beside the database.
"""

from __future__ import annotations

import contextlib
import fcntl
import math
import os
from pathlib import Path
from typing import Iterable, Iterator, Mapping
from urllib.parse import unquote, urlparse

import pandas as pd

from aff.config import CONF_DIR

PROJECT_ROOT = CONF_DIR.parent
DEFAULT_URI = f"sqlite:///{PROJECT_ROOT / 'mlflow.db'}"

ROLE_TAG = "aff.role"
POINT_TAG = "aff.point"
PARENT_TAG = "mlflow.parentRunId"


def tracking_uri(configured: str | None = None) -> str:
    """``tracking.uri`` if set, else ``MLFLOW_TRACKING_URI``, else the project's SQLite store."""
    return configured or os.environ.get("MLFLOW_TRACKING_URI") or DEFAULT_URI


def sqlite_path(uri: str) -> Path | None:
    """The database file of a ``sqlite:///`` URI, None for other stores."""
    parsed = urlparse(uri)
    if parsed.scheme != "sqlite":
        return None
    # SQLAlchemy reads sqlite:///rel.db as relative and sqlite:////abs.db as absolute.
    path = unquote(parsed.netloc + parsed.path)
    if not path.startswith("//"):
        raise ValueError(f"tracking URI {uri!r}: expected an absolute SQLite path (sqlite:////abs/file.db)")
    return Path(path[1:])


def artifact_root(uri: str, configured: str | None = None) -> str | None:
    """Artifact location for new experiments: configured, else ``mlartifacts/`` beside the
    SQLite file, else None (the tracking server decides)."""
    if configured:
        return configured if "://" in configured else Path(configured).as_uri()
    db = sqlite_path(uri)
    return (db.parent / "mlartifacts").as_uri() if db is not None else None


def configured_store(tracking: Mapping) -> tuple[str, str | None]:
    """(store URI, artifact root) of the ``tracking`` config group."""
    uri = tracking_uri(tracking["uri"])
    return uri, artifact_root(uri, tracking["artifact_root"])


@contextlib.contextmanager
def _store_lock(uri: str) -> Iterator[None]:
    db = sqlite_path(uri)
    if db is None:
        yield
        return
    db.parent.mkdir(parents=True, exist_ok=True)
    with open(db.with_name(db.name + ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def ensure_experiment(exp_name: str, uri: str, artifact_location: str | None = None):
    """Create the store (once, under a lock) and the MLflow experiment ``exp_name`` if
    missing, its artifacts in ``<artifact_location>/<exp_name>``; return ``(client, experiment_id)``."""
    from mlflow import MlflowClient

    with _store_lock(uri):
        client = MlflowClient(tracking_uri=uri)
        experiment = client.get_experiment_by_name(exp_name)
        if experiment is None:
            # one folder per experiment below the artifact root: runs of two experiments never mix
            location = f"{artifact_location.rstrip('/')}/{exp_name}" if artifact_location else None
            experiment_id = client.create_experiment(exp_name, artifact_location=location)
        else:
            experiment_id = experiment.experiment_id
    return client, experiment_id


def flatten(data: Mapping, prefix: str = "") -> dict[str, str]:
    """Nested config -> ``{"a.b.c": "value"}`` with MLflow-sized string values."""
    from mlflow.utils.validation import MAX_PARAM_VAL_LENGTH

    flat: dict[str, str] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, prefix=f"{name}."))
        else:
            flat[name] = str(value)[:MAX_PARAM_VAL_LENGTH]
    return flat


def _log_batches(client, run_id: str, params: Mapping[str, str], metrics: Mapping[str, float]) -> None:
    import time

    from mlflow.entities import Metric, Param
    from mlflow.utils.validation import MAX_METRICS_PER_BATCH, MAX_PARAMS_TAGS_PER_BATCH

    items = [Param(k, v) for k, v in params.items()]
    for i in range(0, len(items), MAX_PARAMS_TAGS_PER_BATCH):
        client.log_batch(run_id, params=items[i:i + MAX_PARAMS_TAGS_PER_BATCH])
    now = int(time.time() * 1000)
    values = [Metric(k, float(v), now, 0) for k, v in metrics.items()
              if v is not None and not (isinstance(v, float) and math.isnan(v))]
    for i in range(0, len(values), MAX_METRICS_PER_BATCH):
        client.log_batch(run_id, metrics=values[i:i + MAX_METRICS_PER_BATCH])


def _runs_with(client, experiment_id: str, **tags: str):
    from mlflow.entities import ViewType

    filter_string = " and ".join(f"tags.`{k}` = '{v}'" for k, v in tags.items())
    return list(client.search_runs([experiment_id], filter_string, run_view_type=ViewType.ACTIVE_ONLY,
                                   max_results=10000))


def _logged_run(client, experiment_id: str, run_name: str, tags: Mapping[str, str],
                params: Mapping[str, str], metrics: Mapping[str, float],
                tables: Mapping[str, pd.DataFrame], artifacts: Iterable[tuple[Path, str]]) -> str:
    """A fresh FINISHED run holding everything; FAILED (and re-raised) if logging breaks."""
    run = client.create_run(experiment_id, tags=dict(tags), run_name=run_name)
    run_id = run.info.run_id
    try:
        _log_batches(client, run_id, params, metrics)
        for name, table in tables.items():
            client.log_table(run_id, data=table.reset_index(drop=True), artifact_file=f"tables/{name}.json")
        for path, artifact_path in artifacts:
            path = Path(path)
            if path.is_dir():
                client.log_artifacts(run_id, str(path), artifact_path or None)
            elif path.exists():
                client.log_artifact(run_id, str(path), artifact_path or None)
    except BaseException:
        client.set_terminated(run_id, "FAILED")
        raise
    client.set_terminated(run_id, "FINISHED")
    return run_id


def log_point(exp_name: str, point: str, params: Mapping[str, str], metrics: Mapping[str, float],
              tables: Mapping[str, pd.DataFrame], artifacts: Iterable[tuple[Path, str]] = (),
              uri: str | None = None, artifact_location: str | None = None, role: str = "point") -> str:
    """Log one sweep point (or, with another ``role``, one run of another stage, such as
    planning) as a fresh run and delete its earlier runs; return the run id.

    ``log_table`` appends rows when a run logs a table name twice, so a rerun of a point
    never reuses a run: the new run is complete before the old ones go, and keeps their
    parent (sweep) run so the grouping survives a partial rerun.
    """
    uri = tracking_uri(uri)
    client, experiment_id = ensure_experiment(exp_name, uri, artifact_location or artifact_root(uri))
    tags = {ROLE_TAG: role, POINT_TAG: point}
    previous = _runs_with(client, experiment_id, **tags)
    parents = [r.data.tags[PARENT_TAG] for r in previous if PARENT_TAG in r.data.tags]
    if parents:
        tags[PARENT_TAG] = parents[0]
    run_id = _logged_run(client, experiment_id, point, tags, params, metrics, tables, artifacts)
    for old in previous:
        client.delete_run(old.info.run_id)
    return run_id


def log_sweep(exp_name: str, points: Iterable[str], params: Mapping[str, str], metrics: Mapping[str, float],
              tables: Mapping[str, pd.DataFrame], artifacts: Iterable[tuple[Path, str]] = (),
              uri: str | None = None, artifact_location: str | None = None) -> str:
    """Log a sweep summary as a new parent run and make it the parent of ``points``' runs.

    One parent per summary (that is, per pipeline invocation that changed anything);
    earlier parents stay as the record of earlier invocations. Returns the parent run id.
    """
    uri = tracking_uri(uri)
    client, experiment_id = ensure_experiment(exp_name, uri, artifact_location or artifact_root(uri))
    points = list(points)
    children = {}
    for point in points:
        runs = _runs_with(client, experiment_id, **{ROLE_TAG: "point", POINT_TAG: point})
        if not runs:
            raise LookupError(f"MLflow experiment {exp_name!r} at {uri} has no run for sweep point {point!r}; "
                              "evaluate the point first")
        children[point] = runs[0].info.run_id
    parent_id = _logged_run(client, experiment_id, "sweep", {ROLE_TAG: "sweep"}, params, metrics, tables,
                            artifacts)
    for run_id in children.values():
        client.set_tag(run_id, PARENT_TAG, parent_id)
    return parent_id
