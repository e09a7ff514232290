"""MLflow tracking: one experiment per Hydra experiment, one run per sweep point of each
variant, one parent run per sweep summary grouping a variant's points, one per study.

A run is keyed by its role (``aff.role``: point, planning, sweep, study), its point
(``aff.point``) and its variant (``aff.variant``, the variant folder name, ``base`` for the
experiment's own run; a run without the tag, logged before variants existed, counts as
``base``). A rerun replaces the run with the same key and no other, so a variant never
deletes the runs of the base or of another variant. Run names are the point (base) or
``<variant>/<point>``.

The store defaults to a SQLite file in the working directory (``mlflow.db``), where the
run's ``results/`` are: Snakemake runs every job of an invocation there, the project's root
unless ``--directory`` names another folder, so a scratch run keeps its runs beside its
results and never replaces the project's (runs are replaced by their key, above).
``MLFLOW_TRACKING_URI`` overrides it and ``tracking.uri`` overrides both. Artifacts go beside
the SQLite file (``mlartifacts/``) unless told otherwise.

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

from aff.schema import absolute_store
from aff.variants import BASE

ROLE_TAG = "aff.role"
POINT_TAG = "aff.point"
VARIANT_TAG = "aff.variant"
STUDY_TAG = "aff.study"  # on a study's parent run: the study's name; ``aff.study.<name>`` on its members
PARENT_TAG = "mlflow.parentRunId"
FINISHED = "FINISHED"  # the status of a run that logged everything (aff.track._logged_run)
# MLflow 3's first UIs open an experiment without this kind on their GenAI (traces) page (see experiment_page)
EXPERIMENT_KIND_TAG, EXPERIMENT_KIND = "mlflow.experimentKind", "custom_model_development"


def tracking_uri(configured: str | None = None) -> str:
    """``tracking.uri`` if set, else ``MLFLOW_TRACKING_URI``, else the working directory's
    SQLite store (by its absolute path)."""
    return configured or os.environ.get("MLFLOW_TRACKING_URI") or f"sqlite:///{Path.cwd().resolve() / 'mlflow.db'}"


def sqlite_path(uri: str) -> Path | None:
    """The database file of a ``sqlite:///`` URI, None for other stores."""
    parsed = urlparse(uri)
    if parsed.scheme != "sqlite":
        return None
    try:
        absolute_store(uri)
    except ValueError as exc:
        raise ValueError(f"tracking URI {uri!r}: expected {exc}") from None
    return Path(unquote(parsed.netloc + parsed.path)[1:])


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
    missing, its artifacts in ``<artifact_location>/<exp_name>`` (default: ``mlartifacts/``
    beside a SQLite store, never the working directory); return ``(client, experiment_id)``.

    The experiment is tagged as model development (``EXPERIMENT_KIND_TAG``), also when it
    exists without the tag, so that the UI opens it on its runs; a kind set by hand stays."""
    from mlflow import MlflowClient

    with _store_lock(uri):
        client = MlflowClient(tracking_uri=uri)
        experiment = client.get_experiment_by_name(exp_name)
        if experiment is None:
            # one folder per experiment below the artifact root: runs of two experiments never mix
            artifact_location = artifact_location or artifact_root(uri)
            location = f"{artifact_location.rstrip('/')}/{exp_name}" if artifact_location else None
            experiment_id = client.create_experiment(exp_name, artifact_location=location,
                                                     tags={EXPERIMENT_KIND_TAG: EXPERIMENT_KIND})
        else:
            experiment_id = experiment.experiment_id
            if EXPERIMENT_KIND_TAG not in experiment.tags:
                client.set_experiment_tag(experiment_id, EXPERIMENT_KIND_TAG, EXPERIMENT_KIND)
    return client, experiment_id


def experiment_page(ui: str, experiment_id: str) -> str:
    """The UI's page of an experiment, opened on its runs. MLflow 3's first UIs read the
    view from the experiment's ``EXPERIMENT_KIND_TAG``; later ones (3.18) ignore the tag and
    take it from a global switch, ``workflowType`` in the page's query or the browser's
    local storage, which defaults to the GenAI view: the query sets it for this page."""
    return f"{ui.rstrip('/')}/#/experiments/{experiment_id}?workflowType=machine_learning"


def stage_params(cfg, stage: str) -> dict[str, str]:
    """A run's params: exactly the keys the results of ``stage`` depend on
    (``aff.config.provenance``), flattened, and ``config_hash``, the hash of just those."""
    from aff.config import provenance

    record = provenance(cfg, stage)
    return {**flatten(record["config"]), "config_hash": record["config_hash"]}


def run_params(cfg, exp, stage: str) -> dict[str, str]:
    """:func:`stage_params` and what lines a study's runs up in the UI's compare view:
    ``variant`` (``exp.variant(stage)``) and ``learn_seed``. (``seed``, the master seed,
    is already one of the stage's keys.)"""
    return {**stage_params(cfg, stage), "variant": exp.variant(stage), "learn_seed": str(cfg.learn_seed)}


def run_name(point: str, variant: str = BASE) -> str:
    """The name of a run: its point, below its variant unless that is ``base``."""
    return point if variant == BASE else f"{variant}/{point}"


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


def _variant_runs(client, experiment_id: str, role: str, point: str, variant: str):
    """The active runs of ``role`` at ``point`` of ``variant``, newest first."""
    return [r for r in _runs_with(client, experiment_id, **{ROLE_TAG: role, POINT_TAG: point})
            if r.data.tags.get(VARIANT_TAG, BASE) == variant]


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
            if Path(path).is_dir():  # a killed job's temporary file in it would be logged too
                raise ValueError(f"{path} is a folder; expected the files of the run, each by name")
            if Path(path).exists():
                client.log_artifact(run_id, str(path), artifact_path or None)
    except BaseException:
        client.set_terminated(run_id, "FAILED")
        raise
    client.set_terminated(run_id, FINISHED)
    return run_id


def log_point(exp_name: str, point: str, params: Mapping[str, str], metrics: Mapping[str, float],
              tables: Mapping[str, pd.DataFrame], artifacts: Iterable[tuple[Path, str]] = (),
              uri: str | None = None, artifact_location: str | None = None, role: str = "point",
              variant: str = BASE) -> str:
    """Log one sweep point of ``variant`` (or, with another ``role``, one run of another stage,
    such as planning) as a fresh run and delete the earlier runs of the same role, point and
    variant; return the run id.

    ``log_table`` appends rows when a run logs a table name twice, so a rerun of a point
    never reuses a run: the new run is complete before the old ones go, and keeps their
    parent run and study memberships (``aff.study.<name>`` tags) so the grouping survives a
    partial rerun.
    """
    uri = tracking_uri(uri)
    client, experiment_id = ensure_experiment(exp_name, uri, artifact_location)
    previous = _variant_runs(client, experiment_id, role, point, variant)
    tags = {ROLE_TAG: role, POINT_TAG: point, VARIANT_TAG: variant}
    for old in reversed(previous):  # the newest run's grouping wins
        tags.update({k: v for k, v in old.data.tags.items() if k == PARENT_TAG or k.startswith(f"{STUDY_TAG}.")})
    run_id = _logged_run(client, experiment_id, run_name(point, variant), tags, params, metrics, tables, artifacts)
    for old in previous:
        client.delete_run(old.info.run_id)
    return run_id


def _point_run(client, experiment_id: str, exp_name: str, uri: str, point: str, variant: str) -> str:
    """The newest finished run of the point (a job killed while it logged leaves one RUNNING)."""
    runs = [r for r in _variant_runs(client, experiment_id, "point", point, variant) if r.info.status == FINISHED]
    if not runs:
        raise LookupError(f"MLflow experiment {exp_name!r} at {uri} has no run for sweep point {point!r} of "
                          f"variant {variant!r}; evaluate the point first, or, where it was evaluated with its "
                          f"runs logged to another store (results copied or moved without their mlflow.db), "
                          f"log them again with snakemake --forcerun track_init")
    return runs[0].info.run_id


def log_sweep(exp_name: str, points: Iterable[str], params: Mapping[str, str], metrics: Mapping[str, float],
              tables: Mapping[str, pd.DataFrame], artifacts: Iterable[tuple[Path, str]] = (),
              uri: str | None = None, artifact_location: str | None = None, variant: str = BASE,
              points_variant: str | None = None) -> str:
    """Log a sweep summary of ``variant`` as a new parent run and make it the parent of the
    runs of ``points`` of ``points_variant`` (default: the same variant), and of no others.
    Points of another variant (a planning-only variant summarises the base's points) keep the
    parent they have, their own variant's sweep: it becomes theirs only where they have none.

    One parent per summary (that is, per pipeline invocation that changed anything);
    earlier parents stay as the record of earlier invocations, but for those that never
    finished (a summary killed or failed while it logged), which go. Returns the parent run id.
    """
    uri = tracking_uri(uri)
    client, experiment_id = ensure_experiment(exp_name, uri, artifact_location)
    points_variant = variant if points_variant is None else points_variant
    children = [_point_run(client, experiment_id, exp_name, uri, point, points_variant) for point in points]
    tags = {ROLE_TAG: "sweep", VARIANT_TAG: variant}
    unfinished = [r.info.run_id for r in _runs_with(client, experiment_id, **tags) if r.info.status != FINISHED]
    parent_id = _logged_run(client, experiment_id, run_name("sweep", variant), tags, params, metrics, tables, artifacts)
    for run_id in unfinished:
        client.delete_run(run_id)
    for run_id in children:
        if points_variant == variant or PARENT_TAG not in client.get_run(run_id).data.tags:
            client.set_tag(run_id, PARENT_TAG, parent_id)
    return parent_id


def log_study(exp_name: str, study: str, members: pd.DataFrame, params: Mapping[str, str],
              metrics: Mapping[str, float], artifacts: Iterable[tuple[Path, str]] = (),
              uri: str | None = None, artifact_location: str | None = None) -> str:
    """Log study ``study``'s parent run ``study/<study>`` (a rerun replaces it) and link the
    point runs of its ``members`` (a table with columns ``label``, ``point``, ``variant``, and
    any others) to it; return the parent's run id.

    A run has one parent, and a member may already be a child of its sweep run, so every
    member gets the tag ``aff.study.<study>`` = its label, and ``mlflow.parentRunId`` = the
    study run only where it has no parent or its parent was the study run this one replaces.
    Runs that were members of the replaced study run and are no longer lose both. The
    members, with their run ids, are the parent's table ``members``. Every member must have
    a run (LookupError naming it) before anything is logged.
    """
    uri = tracking_uri(uri)
    client, experiment_id = ensure_experiment(exp_name, uri, artifact_location)
    members = members.assign(run_id=[_point_run(client, experiment_id, exp_name, uri, m.point, m.variant)
                                     for m in members.itertuples()])
    member_tag = f"{STUDY_TAG}.{study}"
    tags = {ROLE_TAG: "study", STUDY_TAG: study}
    previous = {r.info.run_id for r in _runs_with(client, experiment_id, **tags)}
    parent_id = _logged_run(client, experiment_id, f"study/{study}", tags, params, metrics, {"members": members},
                            artifacts)
    labels = dict(zip(members["run_id"], members["label"]))
    runs = {r.info.run_id: r for r in client.search_runs([experiment_id], f"tags.`{member_tag}` LIKE '%'",
                                                          max_results=10000)}
    runs.update({run_id: client.get_run(run_id) for run_id in labels if run_id not in runs})
    for run_id, run in runs.items():
        parent = run.data.tags.get(PARENT_TAG)
        if run_id in labels:
            client.set_tag(run_id, member_tag, labels[run_id])
            if parent is None or parent in previous:
                client.set_tag(run_id, PARENT_TAG, parent_id)
        else:
            client.delete_tag(run_id, member_tag)
            if parent in previous:
                client.delete_tag(run_id, PARENT_TAG)
    for run_id in previous:
        client.delete_run(run_id)
    return parent_id
