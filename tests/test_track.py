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
    run_id = log(store, exp, artifacts=[(figure, "figures")])
    run = MlflowClient(store).get_run(run_id)
    assert run.info.status == "FINISHED"
    assert run.data.params == {"cluster.object_k": "7", "ae.bottleneck": "3"}
    assert run.data.metrics == {"bn_object_acc": 0.5, "n_test": 3.0}
    table = load_table(store, exp, run_id)
    assert table["bn_accuracy"].tolist() == pytest.approx([0.7, 0.5, 0.6])
    assert [a.path for a in MlflowClient(store).list_artifacts(run_id, "figures")] == ["figures/plot.png"]
    with pytest.raises(ValueError, match="is a folder; expected the files of the run"):
        log(store, exp, artifacts=[(figure.parent, "figures")])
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
    monkeypatch.chdir(tmp_path)  # where Snakemake runs the jobs: the project, or the --directory folder
    assert track.tracking_uri() == f"sqlite:///{tmp_path.resolve() / 'mlflow.db'}"
    assert track.sqlite_path(track.tracking_uri()) == tmp_path.resolve() / "mlflow.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "sqlite:////tmp/elsewhere.db")
    assert track.tracking_uri() == "sqlite:////tmp/elsewhere.db"
    assert track.tracking_uri("sqlite:////tmp/configured.db") == "sqlite:////tmp/configured.db"


def test_a_test_logs_into_its_own_store(tmp_path):
    # conftest's autouse fixture: an unset tracking.uri resolves to this test's store, never the project's
    uri, artifacts = track.configured_store({"uri": None, "artifact_root": None})
    assert uri == f"sqlite:///{tmp_path / 'mlflow.db'}"
    assert track.sqlite_path(uri) == tmp_path / "mlflow.db"
    assert artifacts == (tmp_path / "mlartifacts").as_uri()


def test_relative_sqlite_uri_is_refused():
    with pytest.raises(ValueError, match="absolute SQLite path"):
        track.sqlite_path("sqlite:///mlflow.db")


def test_flatten_nested_config():
    assert track.flatten({"a": {"b": 1, "c": {"d": [1, 2]}}, "e": None}) == {"a.b": "1", "a.c.d": "[1, 2]", "e": "None"}


@pytest.mark.slow  # two processes migrating a store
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


POINT = "object_k~7/bottleneck~3"
VARIANT = "ablation=pca,learn_seed=1"


def log_variant(store, exp, variant, acc=0.5, point=POINT):
    return track.log_point(exp, point, {"variant": variant}, {"bn_object_acc": acc}, {"table1_argmax": TABLE},
                           uri=store, variant=variant)


def test_a_variant_never_replaces_the_base_run_of_the_same_point(store, exp):
    base = log(store, exp)
    first = log_variant(store, exp, VARIANT, acc=0.25)
    client = MlflowClient(store)
    assert {r.info.run_id for r in active_runs(store, exp)} == {base, first}
    assert client.get_run(base).info.run_name == POINT
    assert client.get_run(first).info.run_name == f"{VARIANT}/{POINT}"
    assert client.get_run(first).data.tags[track.VARIANT_TAG] == VARIANT
    assert client.get_run(base).data.tags[track.VARIANT_TAG] == "base"
    # rerunning the variant replaces only the variant's run, and another variant adds its own
    second = log_variant(store, exp, VARIANT, acc=0.75)
    other = log_variant(store, exp, "ablation=raw")
    assert {r.info.run_id for r in active_runs(store, exp)} == {base, second, other}
    assert client.get_run(first).info.lifecycle_stage == "deleted"
    # and a base rerun replaces only base's
    rerun = log(store, exp)
    assert {r.info.run_id for r in active_runs(store, exp)} == {rerun, second, other}
    assert client.get_run(second).data.metrics["bn_object_acc"] == 0.75


def test_a_run_logged_before_variants_counts_as_base(store, exp):
    client, experiment_id = track.ensure_experiment(exp, store)
    old = client.create_run(experiment_id, tags={track.ROLE_TAG: "point", track.POINT_TAG: POINT}).info.run_id
    variant = log_variant(store, exp, VARIANT)
    assert client.get_run(old).info.lifecycle_stage == "active"
    base = log(store, exp)
    assert {r.info.run_id for r in active_runs(store, exp)} == {base, variant}


def test_planning_runs_are_keyed_by_variant_too(store, exp):
    names = []
    for variant in ("base", VARIANT, VARIANT):
        run_id = track.log_point(exp, f"planning/{POINT}", {}, {"success.moved": 0.5}, {}, uri=store,
                                 role="planning", variant=variant)
        names.append(MlflowClient(store).get_run(run_id).info.run_name)
    assert names == [f"planning/{POINT}", f"{VARIANT}/planning/{POINT}", f"{VARIANT}/planning/{POINT}"]
    assert {r.info.run_name for r in active_runs(store, exp, "planning")} == set(names)


def test_a_variants_sweep_adopts_only_that_variants_points(store, exp):
    base = log(store, exp)
    variant = log_variant(store, exp, VARIANT)
    client = MlflowClient(store)
    base_sweep = track.log_sweep(exp, [POINT], {}, {}, {}, uri=store)
    variant_sweep = track.log_sweep(exp, [POINT], {}, {}, {}, uri=store, variant="sweep.x=1", points_variant=VARIANT)
    assert client.get_run(base).data.tags[track.PARENT_TAG] == base_sweep
    assert client.get_run(variant).data.tags[track.PARENT_TAG] == variant_sweep
    assert client.get_run(variant_sweep).info.run_name == "sweep.x=1/sweep"
    with pytest.raises(LookupError, match="variant 'ablation=raw'"):
        track.log_sweep(exp, [POINT], {}, {}, {}, uri=store, variant="ablation=raw")


def test_a_sweep_over_another_variants_points_leaves_them_their_own_sweep(store, exp):
    """Before, a planning-only variant's summary took the base's point runs into its sweep run."""
    base = log(store, exp)
    client = MlflowClient(store)
    planning_only = "plan.models=[conditioned]"
    adopted = track.log_sweep(exp, [POINT], {}, {}, {}, uri=store, variant=planning_only, points_variant="base")
    assert client.get_run(base).data.tags[track.PARENT_TAG] == adopted  # they had no parent yet
    base_sweep = track.log_sweep(exp, [POINT], {}, {}, {}, uri=store)
    track.log_sweep(exp, [POINT], {}, {}, {}, uri=store, variant=planning_only, points_variant="base")
    assert client.get_run(base).data.tags[track.PARENT_TAG] == base_sweep


def test_a_summary_killed_while_it_logged_leaves_no_sweep_run_behind(store, exp):
    """Before, the RUNNING sweep run of a killed summary stayed among the finished ones for good."""
    base = log(store, exp)
    client = MlflowClient(store)
    experiment_id = client.get_experiment_by_name(exp).experiment_id
    killed = client.create_run(experiment_id, tags={track.ROLE_TAG: "sweep", track.VARIANT_TAG: "base"},
                               run_name="sweep").info.run_id
    first = track.log_sweep(exp, [POINT], {}, {}, {}, uri=store)
    second = track.log_sweep(exp, [POINT], {}, {}, {}, uri=store)
    assert {r.info.run_id for r in active_runs(store, exp, "sweep")} == {first, second}  # the finished stay
    assert client.get_run(killed).info.lifecycle_stage == "deleted"
    assert client.get_run(base).data.tags[track.PARENT_TAG] == second


def test_a_point_run_that_never_finished_is_no_points_result(store, exp):
    finished = log(store, exp)
    client = MlflowClient(store)
    experiment_id = client.get_experiment_by_name(exp).experiment_id
    client.create_run(experiment_id, tags={track.ROLE_TAG: "point", track.POINT_TAG: POINT}, run_name=POINT)
    sweep = track.log_sweep(exp, [POINT], {}, {}, {}, uri=store)
    assert client.get_run(finished).data.tags[track.PARENT_TAG] == sweep


@pytest.mark.slow
def test_a_store_made_anew_has_another_record(tmp_path):
    """store.json is what the jobs that log read of the store: the same bytes for a lost store
    made again at the same uri (experiment id 1 again) would rerun none of them."""
    import json

    def create_store() -> list[dict]:
        """Twice, as track_init does, in a process of its own (one keeps its SQLite file open)."""
        code = ("import json, sys; from aff.config import composed; from aff.evaluate.tracking import create_store; "
                "cfg = composed('smoke', (sys.argv[1],)); print(json.dumps([create_store(cfg), create_store(cfg)]))")
        done = subprocess.run([sys.executable, "-c", code, f"tracking.uri=sqlite:///{tmp_path / 'mlflow.db'}"],
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-2000:]
        return json.loads(done.stdout.strip().splitlines()[-1])

    first, same = create_store()
    assert same == first  # the same store: the same record
    (tmp_path / "mlflow.db").unlink()
    again, _ = create_store()
    assert again["experiment_id"] == first["experiment_id"] and again["uri"] == first["uri"]
    assert again != first


def test_experiments_open_on_model_training_in_the_ui(store, exp):
    client, experiment_id = track.ensure_experiment(exp, store)
    assert client.get_experiment(experiment_id).tags[track.EXPERIMENT_KIND_TAG] == "custom_model_development"
    # an experiment made before the tag existed gets it; a kind chosen by hand stays
    untagged = client.create_experiment(f"{exp}_untagged")
    chosen = client.create_experiment(f"{exp}_chosen", tags={track.EXPERIMENT_KIND_TAG: "genai_development"})
    track.ensure_experiment(f"{exp}_untagged", store)
    track.ensure_experiment(f"{exp}_chosen", store)
    assert client.get_experiment(untagged).tags[track.EXPERIMENT_KIND_TAG] == "custom_model_development"
    assert client.get_experiment(chosen).tags[track.EXPERIMENT_KIND_TAG] == "genai_development"


def test_the_ui_opens_only_an_experiment_the_store_holds(store, exp, tmp_path):
    """Before, the UI app in a smoke folder created and opened an empty experiment 'paper'."""
    from aff.apps.track_ui import existing_experiment

    _, experiment_id = track.ensure_experiment(exp, store)
    assert existing_experiment(exp, store) == experiment_id
    with pytest.raises(LookupError, match=rf"has no experiment 'paper'; it has \[.*'{exp}'.*\]: expected "
                                          r"experiment=<name>"):
        existing_experiment("paper", store)
    assert "paper" not in {e.name for e in MlflowClient(store).search_experiments()}
    missing = tmp_path / "mlflow.db"
    with pytest.raises(LookupError, match=r"no MLflow store at .*: nothing was logged from this folder"):
        existing_experiment(exp, f"sqlite:///{missing}")
    assert not missing.exists()


def test_run_params_name_the_variant_and_learning_seed(tmp_path):
    from aff.config import compose
    from aff.paths import ExperimentPaths

    cfg = compose("smoke", ["learn_seed=4"])
    exp = ExperimentPaths(tmp_path, {"evaluate_point": tmp_path / "variants" / "learn_seed=4"})
    params = track.run_params(cfg, exp, "evaluate_point")
    assert params == {**track.stage_params(cfg, "evaluate_point"), "variant": "learn_seed=4", "learn_seed": "4"}
    assert params["cluster.seed"] == "4" and params["seed"] == "0"  # learn_seed is not the master seed
    assert track.run_params(cfg, exp, "featurize")["variant"] == "base"


def test_where_a_point_is_logged_is_not_in_its_params():
    from aff.config import compose

    local = track.stage_params(compose("smoke"), "evaluate_point")
    server = track.stage_params(compose("smoke", ["tracking=server", "tracking.uri=http://127.0.0.1:5001"]),
                                "evaluate_point")
    assert local == server and not any(key.startswith("tracking") for key in local)
    assert local["eval.thresholds"]  # what the evaluation reads is there


# --- a study's parent run (aff.study.tracking) -------------------------------------------------
# (label, seed) -> (variant folder, bn_object_acc) of a 2 x 2 study; the metrics.json files lie
# where the pipeline writes them, which is where track_study reads each run's variant from
STUDY = {("base", 0): ("base", 0.50), ("base", 1): ("learn_seed=1", 0.54),
         ("pca", 0): ("ablation=pca", 0.40), ("pca", 1): ("ablation=pca,learn_seed=1", 0.42)}


def _study_runs(tmp_path, members=STUDY):
    import json

    from aff.study.compare import HEADLINE, StudyRun
    from aff.study.design import split_label

    runs = []
    for (label, seed), (variant, acc) in members.items():
        root = tmp_path / "exp" if variant == "base" else tmp_path / "exp" / "variants" / variant
        path = root / "sweep" / (split_label(label)[1] or POINT) / "metrics.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({**{m.key: 0.6 for m in HEADLINE}, "bn_object_acc": acc, "n_test": 100.0}))
        runs.append(StudyRun(label, seed, path))
    return runs


@pytest.fixture()
def study(store, exp, tmp_path):
    """The study's point runs logged (base's seed 0 a child of its sweep), its comparison written."""
    from omegaconf import OmegaConf

    from aff.study.compare import compare

    run_ids = {key: log_variant(store, exp, variant, acc) for key, (variant, acc) in STUDY.items()}
    sweep = track.log_sweep(exp, [POINT], {}, {}, {}, uri=store)
    runs = _study_runs(tmp_path)
    cfg = OmegaConf.create({"exp_name": exp, "tracking": {"uri": store, "artifact_root": None}})
    return cfg, runs, compare(runs, tmp_path / "study"), run_ids, sweep


def test_a_study_run_holds_the_comparison_and_links_its_runs(store, exp, study):
    from aff.study.tracking import track_study

    cfg, runs, comparison, run_ids, sweep = study
    parent_id = track_study(cfg, "mini", runs, comparison)
    client = MlflowClient(store)
    parent = client.get_run(parent_id)
    assert parent.info.run_name == "study/mini" and parent.data.tags[track.ROLE_TAG] == "study"
    assert parent.data.params["variants"] == "base pca" and parent.data.params["seeds"] == "0 1"
    assert parent.data.metrics["base.bn_object_acc_mean"] == pytest.approx(0.52)
    assert parent.data.metrics["pca.bn_object_acc_mean"] == pytest.approx(0.41)
    assert parent.data.metrics["pca.bn_object_acc_sd"] == pytest.approx(0.0141421356)
    assert parent.data.metrics["pca.n_seeds"] == 2
    assert {a.path for a in client.list_artifacts(parent_id)} >= {"comparison.csv", "comparison.md", "comparison.png"}
    members = client.load_table(parent.info.experiment_id, "tables/members.json", run_ids=[parent_id])
    assert dict(zip(zip(members["label"], members["seed"]), members["run_id"])) == run_ids
    for (label, seed), run_id in run_ids.items():
        tags = client.get_run(run_id).data.tags
        assert tags["aff.study.mini"] == label
        # base's seed-0 run stays the child of its sweep; the others had no parent
        assert tags[track.PARENT_TAG] == (sweep if (label, seed) == ("base", 0) else parent_id)


def test_a_study_rerun_replaces_its_run_and_drops_former_members(store, exp, study):
    from aff.study.tracking import track_study

    cfg, runs, comparison, run_ids, sweep = study
    first = track_study(cfg, "mini", runs, comparison)
    rerun = log_variant(store, exp, "ablation=pca")  # a point rerun keeps the study's grouping
    client = MlflowClient(store)
    assert client.get_run(rerun).data.tags[track.PARENT_TAG] == first
    assert client.get_run(rerun).data.tags["aff.study.mini"] == "pca"
    fewer = [r for r in runs if (r.variant, r.seed) != ("pca", 1)]
    second = track_study(cfg, "mini", fewer, comparison)  # its numbers do not matter here
    assert [r.info.run_id for r in active_runs(store, exp, "study")] == [second]
    assert client.get_run(first).info.lifecycle_stage == "deleted"
    assert client.get_run(rerun).data.tags[track.PARENT_TAG] == second
    assert client.get_run(run_ids["base", 0]).data.tags[track.PARENT_TAG] == sweep
    dropped = client.get_run(run_ids["pca", 1]).data.tags
    assert "aff.study.mini" not in dropped and track.PARENT_TAG not in dropped


def test_a_study_of_several_points_records_its_reference_variant(store, exp, tmp_path):
    from omegaconf import OmegaConf

    from aff.study.compare import compare
    from aff.study.design import member_label, split_label
    from aff.study.tracking import track_study

    other = "object_k~5/bottleneck~3"
    members = {(member_label(label, point), 0): (variant, acc) for point in (POINT, other)
               for label, variant, acc in (("base", "base", 0.5), ("pca", "ablation=pca", 0.4))}
    for (label, _), (variant, acc) in members.items():
        log_variant(store, exp, variant, acc, point=split_label(label)[1])
    runs = _study_runs(tmp_path, members)
    cfg = OmegaConf.create({"exp_name": exp, "tracking": {"uri": store, "artifact_root": None}})
    params = MlflowClient(store).get_run(track_study(cfg, "mini", runs, compare(runs, tmp_path / "study"))).data.params
    assert params["reference"] == "base"  # not the first point's label
    assert params["variants"] == " ".join(member_label(v, p) for p in (POINT, other) for v in ("base", "pca"))


def test_a_study_run_needs_every_members_point_run(store, exp, tmp_path):
    from omegaconf import OmegaConf

    from aff.study.compare import Comparison
    from aff.study.tracking import track_study

    log_variant(store, exp, "base")
    runs = _study_runs(tmp_path, {("base", 0): STUDY["base", 0], ("pca", 0): STUDY["pca", 0]})
    cfg = OmegaConf.create({"exp_name": exp, "tracking": {"uri": store, "artifact_root": None}})
    comparison = Comparison("base", pd.DataFrame({"variant": ["base", "pca"], "n_seeds": [1, 1]}), (), (), "", ())
    # a point evaluated with its runs in another store (results copied without mlflow.db) is told how to mend it
    with pytest.raises(LookupError, match=rf"at {store} has no run for sweep point .* of variant 'ablation=pca'; "
                                          r".*log them again with snakemake --forcerun track_init"):
        track_study(cfg, "mini", runs, comparison)
    assert active_runs(store, exp, "study") == []


def test_a_study_member_must_be_a_sweep_points_metrics(tmp_path):
    from aff.study.compare import StudyRun
    from aff.study.tracking import member

    variant_metrics = tmp_path / "variants" / "a=b" / "sweep" / POINT / "metrics.json"
    assert member(StudyRun("pca", 1, variant_metrics)) == ("a=b", POINT)
    assert member(StudyRun("base", 0, tmp_path / "sweep" / POINT / "metrics.json")) == ("base", POINT)
    with pytest.raises(ValueError, match="'pca' seed 1.*not a sweep point's metrics.json"):
        member(StudyRun("pca", 1, tmp_path / "pca" / "metrics.json"))
