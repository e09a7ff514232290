"""The whole DAG of the smoke experiment through Snakemake, read back like a user would:
the report, the tables, metrics.json and the MLflow runs (through the MLflow client)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from aff.evaluate import files as eval_files
from aff.learn import layout

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile")]

pytestmark = pytest.mark.slow


def snakemake(workdir: Path, *args: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run([*SNAKEMAKE, "--directory", str(workdir), *args], env=env,
                          capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """Run ``snakemake -j2 --config experiment=smoke`` once in a scratch directory."""
    work = tmp_path_factory.mktemp("pipeline")
    env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{work / 'mlflow.db'}", "MPLBACKEND": "Agg"}
    done = snakemake(work, "-j2", "--config", "experiment=smoke", env=env)
    assert done.returncode == 0, done.stderr[-4000:]
    return work, env


def planned_jobs(dry_run_output: str) -> dict[str, int]:
    """Rule name -> job count from the "Job stats" table of a dry run."""
    lines = dry_run_output.split("Job stats:")[1].strip().splitlines()[2:]  # skip header and rule
    jobs = {}
    for line in lines:
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit() or parts[0] == "total":
            break
        jobs[parts[0]] = int(parts[1])
    return jobs


def point_dirs(work: Path) -> list[Path]:
    return sorted((work / "results/smoke/sweep").glob("object_k~*/bottleneck~*"))


def test_every_sweep_point_has_its_tables_and_metrics(smoke):
    work, _ = smoke
    points = point_dirs(work)
    assert len(points) == 4  # the smoke grid: object K {5, 7} x bottleneck {2, 3}
    for point in points:
        for path in eval_files.point_outputs(point):
            assert path.is_file(), path
        metrics = json.loads((point / eval_files.METRICS_FILE).read_text())
        for key in ("bn_effect_acc", "bn_object_acc", "bn_action_acc", "svm_effect_acc",
                    "svm_object_acc", "svm_action_acc", "object_nmi", "object_ari"):
            assert key in metrics
        for key in ("bn_effect_acc", "bn_object_acc", "bn_action_acc", "object_nmi"):
            assert 0.0 <= metrics[key] <= 1.0, (key, metrics[key])


def test_categories_cover_every_interaction(smoke):
    work, _ = smoke
    features = pd.read_parquet(work / "results/smoke/features.parquet", columns=["interaction_id", "split"])
    for point in point_dirs(work):
        cats = pd.read_parquet(point / layout.CATEGORIES)
        assert sorted(cats.interaction_id) == sorted(features.interaction_id)
        k = int(point.parent.name.split("~")[1])
        assert cats.object_category.between(0, k - 1).all()


def test_report_carries_the_reference_points_numbers(smoke):
    work, _ = smoke
    report = (work / "results/smoke" / eval_files.REPORT_FILE).read_text()
    for heading in ("Table 1", "Table 2", "Table 3", "Table 4", "Table 5", "Sweep summary",
                    "Planning with the learned affordances"):
        assert heading in report
    metrics = json.loads((work / "results/smoke/sweep/object_k~7/bottleneck~3" / eval_files.METRICS_FILE).read_text())
    assert f"{100 * metrics['bn_effect_acc']:.1f}%" in report


def test_mlflow_runs_agree_with_metrics_json(smoke):
    work, env = smoke
    import mlflow

    client = mlflow.MlflowClient(tracking_uri=env["MLFLOW_TRACKING_URI"])
    experiment = client.get_experiment_by_name("smoke")
    assert experiment is not None
    runs = client.search_runs([experiment.experiment_id], "tags.`aff.role` = 'point'")
    by_point = {r.data.tags["aff.point"]: r for r in runs}
    assert len(by_point) == len(runs) == 4  # one run per point, none duplicated
    parents = {r.data.tags.get("mlflow.parentRunId") for r in runs}
    assert len(parents) == 1 and None not in parents
    for point in point_dirs(work):
        name = f"{point.parent.name}/{point.name}"
        metrics = json.loads((point / eval_files.METRICS_FILE).read_text())
        logged = by_point[name].data.metrics
        for key, value in metrics.items():
            assert logged[key] == pytest.approx(value), (name, key)


def test_planning_table_is_there(smoke):
    work, _ = smoke
    table = pd.read_csv(work / "results/smoke/planning/closed_loop.csv")
    assert len(table) > 0


def test_a_second_run_has_nothing_to_do(smoke):
    work, env = smoke
    dry = snakemake(work, "-n", "--config", "experiment=smoke", env=env)
    assert dry.returncode == 0, dry.stderr[-3000:]
    assert "Nothing to be done" in dry.stdout + dry.stderr


def test_after_a_failed_point_a_rerun_does_only_what_is_missing(smoke):
    work, env = smoke
    # what a point whose evaluation failed leaves: no metrics.json there, so no summary yet
    (work / "results/smoke/sweep/object_k~5/bottleneck~2" / eval_files.METRICS_FILE).unlink()
    (work / "results/smoke" / eval_files.REPORT_FILE).unlink()
    dry = snakemake(work, "-n", "--config", "experiment=smoke", env=env)
    out = dry.stdout + dry.stderr
    assert dry.returncode == 0, out[-3000:]
    jobs = planned_jobs(out)
    assert jobs.get("evaluate_point") == 1 and jobs.get("summarize") == 1
    assert {"simulate", "featurize", "learn_autoencoder", "learn_point"}.isdisjoint(jobs)


@pytest.mark.parametrize("override, named", [
    ("sim.no_such_key=1", "no_such_key"),
    ("sim.n_shards=many", "sim.n_shards"),
    ("cluster.object_k=1", "cluster.object_k"),
])
def test_bad_overrides_fail_the_dry_run_naming_the_key(tmp_path, override, named):
    done = subprocess.run([*SNAKEMAKE, "--directory", str(tmp_path), "-n", "--config", "experiment=smoke",
                           f"overrides=[{override}]"], capture_output=True, text=True, timeout=300)
    assert done.returncode != 0
    assert named in done.stdout + done.stderr


def test_unknown_experiment_fails_the_dry_run(tmp_path):
    done = subprocess.run([*SNAKEMAKE, "--directory", str(tmp_path), "-n", "--config", "experiment=nope"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode != 0
    assert "nope" in done.stdout + done.stderr
