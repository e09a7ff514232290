"""A synthetic experiment through learning's real stages, then the evaluation apps:
tables, metrics.json, figures, MLflow runs, sweep summary and report agree."""

import json
import os
import sys

import numpy as np
import pandas as pd
import pytest
from mlflow import MlflowClient

import evaluate_synthetic
from aff import variants
from aff.evaluate import paper_numbers
from aff.evaluate.point import EvalSettings, PointInputs, evaluate_point
from aff.paths import POINT_FIGURES, ExperimentPaths

pytestmark = pytest.mark.slow  # the evaluation apps end to end, figures and MLflow runs: about 20 s

GRID_K, GRID_B = (2, 3), (2,)


def run_app(module, argv, monkeypatch):
    """A Hydra app in this process (as ``python -m aff.apps.<module> argv...``)."""
    import importlib

    app = importlib.import_module(f"aff.apps.{module}")
    monkeypatch.setattr(sys, "argv", [module, *argv])
    app.main()


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    root = tmp_path_factory.mktemp("evaluate")
    exp = root / "smoke"  # <paths.results>/<exp_name>
    evaluate_synthetic.write_features(exp / "features.parquet")
    cfg = evaluate_synthetic.compose(exp, GRID_K, GRID_B)
    for k in GRID_K:
        for b in GRID_B:
            evaluate_synthetic.learn(cfg, k, b)
    store = f"sqlite:///{root / 'mlflow.db'}"
    overrides = ["experiment=smoke", f"paths.results={root}",
                 f"sweep.object_k=[{','.join(map(str, GRID_K))}]", f"sweep.bottleneck=[{','.join(map(str, GRID_B))}]",
                 f"sweep.reference.object_k={GRID_K[-1]}", f"sweep.reference.bottleneck={GRID_B[-1]}",
                 f"tracking.uri={store}", f"hydra.run.dir={root / 'hydra'}"]
    with pytest.MonkeyPatch.context() as mp:
        run_app("track_init", overrides, mp)
        for k in GRID_K:
            for b in GRID_B:
                run_app("evaluate_point", [*overrides, f"cluster.object_k={k}", f"ae.bottleneck={b}"], mp)
        # a rerun of a point must not duplicate its MLflow run or its tables' rows, nor log the
        # temporary file that a job killed while it wrote a figure left (aff.data.atomic)
        stale = ExperimentPaths(exp).point(GRID_K[0], GRID_B[0]).figures_dir / ".threshold_curves.png.x1y2z3.tmp"
        stale.write_bytes(b"")
        run_app("evaluate_point", [*overrides, f"cluster.object_k={GRID_K[0]}", f"ae.bottleneck={GRID_B[0]}"], mp)
        run_app("summarize", overrides, mp)
    # the grid differs from the smoke experiment's, so the summary is a variant's (aff.variants)
    run = ExperimentPaths.of_run(variants.resolve("smoke", overrides))
    return {"exp": exp, "store": store, "cfg": cfg, "run": run}


def point_dir(experiment, k, b):
    return ExperimentPaths(experiment["exp"]).point(k, b).dir


def test_point_writes_every_table_figure_and_metrics(experiment):
    folder = point_dir(experiment, 3, 2)
    for name in ("table1_argmax", "table2_threshold_sets", "table3_action_object_tuples", "table4_missing_argmax",
                 "table5_missing_threshold_sets", "network_scores", "calibration", "cluster_quality",
                 "object_contingency", "effects_by_type_action", "confusion_bn_object", "confusion_svm_action"):
        assert (folder / "tables" / f"{name}.csv").is_file(), name
    for name in ("latent_space", "effect_prototypes", "threshold_curves", "confusion_matrices",
                 "p_effect_given_object_action"):
        assert (folder / "figures" / f"{name}.png").read_bytes()[:4] == b"\x89PNG", name
    values = json.loads((folder / "metrics.json").read_text())
    for key in ("bn_effect_acc", "bn_object_acc", "bn_action_acc", "svm_effect_acc", "svm_object_acc",
                "svm_action_acc", "object_nmi", "object_ari"):
        assert 0.0 <= values[key] <= 1.0, key
    t1 = pd.read_csv(folder / "tables" / "table1_argmax.csv").set_index("prediction")
    assert values["bn_object_acc"] == pytest.approx(t1.loc["object", "bn_accuracy"])
    assert values["svm_action_acc"] == pytest.approx(t1.loc["action", "svm_accuracy"])


def test_point_outputs_list_exactly_what_is_written(experiment):
    folder = point_dir(experiment, 3, 2)  # (2, 2) holds the fixture's stale temporary file too
    written = {p for p in folder.rglob("*") if p.parent.name in ("tables", "figures") or p.name == "metrics.json"}
    assert written == set(ExperimentPaths(experiment["exp"]).point(3, 2).evaluated())


def test_tables_agree_with_the_test_split(experiment):
    folder = point_dir(experiment, 3, 2)
    features = pd.read_parquet(experiment["exp"] / "features.parquet")
    n_test = int((features["split"] == "test").sum())
    t3 = pd.read_csv(folder / "tables" / "table3_action_object_tuples.csv")
    assert (t3["n_test"] == n_test).all() and (t3["exhaustive"] == n_test * 4 * 3).all()
    # the ground-truth tables count every row: the clustering never saw the object types
    contingency = pd.read_csv(folder / "tables" / "object_contingency.csv").set_index("object_category")
    assert contingency.values.sum() == len(features)
    assert sorted(contingency.columns) == sorted(features["object_type"].unique())
    # the confusion matrix of the executed action has the test actions as row sums
    confusion = pd.read_csv(folder / "tables" / "confusion_bn_action.csv", index_col=0)
    counts = features.loc[features["split"] == "test", "action"].value_counts()
    assert confusion.sum(axis=1).tolist() == [counts.get(a, 0) for a in ("push_left", "push_right", "push_forward",
                                                                          "lift")]
    # table 2 at p > 0 with a Bayesian (pseudo-count) fit: every value is in every set
    t2 = pd.read_csv(folder / "tables" / "table2_threshold_sets.csv")
    at_zero = t2[(t2["method"] == "bn") & (t2["threshold"] == 0.0)]
    assert (at_zero["hit_rate"] == 1.0).all() and (at_zero["mean_set_size"] == at_zero["n_states"]).all()


def test_synthetic_object_types_are_recovered(experiment):
    # four well-separated synthetic types and K = 3: at best three pure clusters, one merging two types
    values = json.loads((point_dir(experiment, 3, 2) / "metrics.json").read_text())
    assert values["object_purity"] >= 0.7
    assert values["object_nmi"] > 0.5


def test_mlflow_runs_hold_the_metrics_json_numbers(experiment):
    client = MlflowClient(experiment["store"])
    exp = client.get_experiment_by_name("smoke")
    points = client.search_runs([exp.experiment_id], "tags.`aff.role` = 'point'")
    assert sorted(r.info.run_name for r in points) == ["object_k~2/bottleneck~2", "object_k~3/bottleneck~2"]
    sweeps = client.search_runs([exp.experiment_id], "tags.`aff.role` = 'sweep'")
    assert len(sweeps) == 1
    for run in points:
        k = int(run.info.run_name.split("/")[0].split("~")[1])
        values = json.loads((point_dir(experiment, k, 2) / "metrics.json").read_text())
        assert run.data.metrics == pytest.approx(values)
        assert run.data.params["cluster.object_k"] == str(k)
        assert run.data.tags["mlflow.parentRunId"] == sweeps[0].info.run_id
        table = client.load_table(exp.experiment_id, "tables/table1_argmax.json", run_ids=[run.info.run_id])
        assert len(table) == 3  # the rerun point too: no duplicated rows
        artifacts = {a.path for a in client.list_artifacts(run.info.run_id)}
        assert {"figures", "models", "tables", "tables_csv"} <= artifacts
        figures = {a.path for a in client.list_artifacts(run.info.run_id, "figures")}
        assert figures == {f"figures/{name}" for name in POINT_FIGURES}
        models = {a.path for a in client.list_artifacts(run.info.run_id, "models/point")}
        assert "models/point/network.json" in models


def test_summary_and_report(experiment):
    run = experiment["run"]
    assert run.summary.parent != experiment["exp"]  # never over the experiment's own summary
    summary = pd.read_csv(run.summary)
    assert sorted(zip(summary["object_k"], summary["bottleneck"])) == [(2, 2), (3, 2)]
    reference = json.loads((point_dir(experiment, 3, 2) / "metrics.json").read_text())
    row = summary.set_index("object_k").loc[3]
    assert row["bn_effect_acc"] == pytest.approx(reference["bn_effect_acc"])
    report = run.report.read_text()
    # the variant's report says whose it is: its folder's name, the variant's MLflow param
    assert report.splitlines()[0] == f"# aff: experiment `smoke`, variant `{run.report.parent.name}`"
    assert f"{100 * reference['bn_effect_acc']:.1f}%" in report
    assert f"{100 * paper_numbers.TABLE1['bn']['effect']:.1f}%" in report
    assert f"{100 * paper_numbers.TABLE1['svm']['object']:.1f}%" in report
    for link in ("latent_space.png", "threshold_curves.png", "p_effect_given_object_action.png"):
        # the variant's report links to the experiment's own point, where it lies
        target = os.path.relpath(point_dir(experiment, 3, 2) / "figures" / link, run.report.parent)
        assert target.startswith("../") and f"]({target})" in report and (run.report.parent / target).is_file()
    assert "## Where our numbers differ from the paper's, and why" in report
    assert "Our test split has only" in report  # 120-odd test rows: the report must say they are few


def test_missing_learning_output_is_named_before_compute(experiment, tmp_path):
    settings = EvalSettings.from_config(experiment["cfg"].eval, 0)
    inputs = PointInputs(ExperimentPaths(experiment["exp"]), 9, 2, "ae", experiment["cfg"].inputs)
    with pytest.raises(FileNotFoundError, match=r"object_k~9/bottleneck~2/categories.parquet"):
        evaluate_point(inputs, tmp_path, settings)
    assert not any(tmp_path.iterdir())


def test_figure_subset_is_seeded():
    from aff.evaluate.figures import _subset

    assert np.array_equal(_subset(100, 10, seed=3), _subset(100, 10, seed=3))
    assert len(_subset(5, 10, seed=0)) == 5
