"""MLflow tracking into a temporary SQLite store, read back through MlflowClient."""

import subprocess
import sys
import textwrap

import pandas as pd
import pytest
from mlflow import MlflowClient

from aff import track

TABLE = pd.DataFrame({"prediction": ["effect", "object", "action"], "bn_accuracy": [0.7, 0.5, 0.6]})


@pytest.fixture(scope="module")
def store_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("store")


@pytest.fixture()
def store(store_dir):
    # one store for the module (creating one takes seconds); one experiment per test
    return f"sqlite:///{store_dir / 'mlflow.db'}"


@pytest.fixture()
def exp(request):
    return request.node.name


def log(store, exp, point="object_k~7/bottleneck~3", acc=0.5, artifacts=()):
    return track.log_point(exp, point, {"cluster.object_k": "7", "ae.bottleneck": "3"},
                           {"bn_object_acc": acc, "n_test": 3.0}, {"table1_argmax": TABLE}, artifacts, uri=store)


def active_runs(store, exp, role="point"):
    client = MlflowClient(store)
    experiment = client.get_experiment_by_name(exp)
    return client.search_runs([experiment.experiment_id], f"tags.`aff.role` = '{role}'")


def load_table(store, exp, run_id):
    client = MlflowClient(store)
    experiment_id = client.get_experiment_by_name(exp).experiment_id
    return client.load_table(experiment_id, "tables/table1_argmax.json", run_ids=[run_id])


def test_point_is_logged_with_params_metrics_table_and_artifacts(store, exp, store_dir, tmp_path):
    figure = tmp_path / "figures" / "plot.png"
    figure.parent.mkdir()
    figure.write_bytes(b"\x89PNG fake")
    run_id = log(store, exp, artifacts=[(figure.parent, "figures")])
    run = MlflowClient(store).get_run(run_id)
    assert run.info.status == "FINISHED"
    assert run.data.params == {"cluster.object_k": "7", "ae.bottleneck": "3"}
    assert run.data.metrics == {"bn_object_acc": 0.5, "n_test": 3.0}
    table = load_table(store, exp, run_id)
    assert table["bn_accuracy"].tolist() == pytest.approx([0.7, 0.5, 0.6])
    assert [a.path for a in MlflowClient(store).list_artifacts(run_id, "figures")] == ["figures/plot.png"]
    # artifacts live beside the SQLite file, one folder per experiment
    assert MlflowClient(store).get_experiment_by_name(exp).artifact_location == \
        (store_dir / "mlartifacts" / exp).as_uri()


def test_rerun_of_a_point_replaces_its_run_without_duplicate_rows(store, exp):
    first = log(store, exp, acc=0.5)
    second = log(store, exp, acc=0.75)
    runs = active_runs(store, exp)
    assert [r.info.run_id for r in runs] == [second]
    assert runs[0].data.metrics["bn_object_acc"] == 0.75
    assert MlflowClient(store).get_run(first).info.lifecycle_stage == "deleted"
    assert len(load_table(store, exp, second)) == len(TABLE)


def test_sweep_parent_groups_points_and_survives_a_point_rerun(store, exp):
    a = log(store, exp, "object_k~5/bottleneck~3")
    b = log(store, exp, "object_k~7/bottleneck~3")
    parent = track.log_sweep(exp, ["object_k~5/bottleneck~3", "object_k~7/bottleneck~3"], {"sweep.object_k": "[5, 7]"},
                             {"bn_object_acc": 0.5}, {"sweep_summary": TABLE}, uri=store)
    client = MlflowClient(store)
    for run_id in (a, b):
        assert client.get_run(run_id).data.tags[track.PARENT_TAG] == parent
    assert [r.info.run_id for r in active_runs(store, exp, "sweep")] == [parent]
    rerun = log(store, exp, "object_k~7/bottleneck~3")
    assert client.get_run(rerun).data.tags[track.PARENT_TAG] == parent


def test_sweep_names_a_point_without_a_run(store, exp):
    log(store, exp, "object_k~5/bottleneck~3")
    with pytest.raises(LookupError, match="object_k~9/bottleneck~3"):
        track.log_sweep(exp, ["object_k~5/bottleneck~3", "object_k~9/bottleneck~3"], {}, {}, {}, uri=store)


def test_failed_logging_leaves_a_failed_run_and_the_old_one(store, exp):
    good = log(store, exp)
    with pytest.raises(ValueError):
        track.log_point(exp, "object_k~7/bottleneck~3", {}, {"bad": "not a number"}, {}, uri=store)
    runs = active_runs(store, exp)
    statuses = {r.info.run_id: r.info.status for r in runs}
    assert statuses[good] == "FINISHED" and "FAILED" in statuses.values()


def test_uri_precedence(monkeypatch, tmp_path):
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    assert track.tracking_uri() == track.DEFAULT_URI
    assert track.DEFAULT_URI == f"sqlite:///{track.PROJECT_ROOT / 'mlflow.db'}"
    assert track.sqlite_path(track.DEFAULT_URI).is_absolute()
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "sqlite:////tmp/elsewhere.db")
    assert track.tracking_uri() == "sqlite:////tmp/elsewhere.db"
    assert track.tracking_uri("sqlite:////tmp/configured.db") == "sqlite:////tmp/configured.db"


def test_relative_sqlite_uri_is_refused():
    with pytest.raises(ValueError, match="absolute SQLite path"):
        track.sqlite_path("sqlite:///mlflow.db")


def test_flatten_nested_config():
    assert track.flatten({"a": {"b": 1, "c": {"d": [1, 2]}}, "e": None}) == {"a.b": "1", "a.c.d": "[1, 2]", "e": "None"}


def test_parallel_processes_create_a_fresh_store_without_racing(tmp_path):
    uri = f"sqlite:///{tmp_path / 'fresh.db'}"
    code = textwrap.dedent(f"""
        from aff import track
        client, eid = track.ensure_experiment("exp", {uri!r})
        print(eid)
    """)
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    outputs = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [err[-2000:] for _, err in outputs]
    assert len({out.strip() for out, _ in outputs}) == 1
