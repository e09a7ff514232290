"""The whole DAG of the smoke experiment through Snakemake, read back like a user would:
the report, the tables, metrics.json and the MLflow runs (through the MLflow client).

The run every test reads is a resumed one: Ctrl-C mid-way (while an autoencoder job, which
has three outputs, is writing them), then the README's command again. Nothing was logged
to MLflow before the interruption, so the checks below hold the resumed run to exactly
what an uninterrupted run must produce.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest

import test_mlflow_ui
from aff import paths
from smoke_run import SNAKEMAKE, snakemake

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("smoke")]  # beside the smoke run


@pytest.fixture
def smoke_copy(smoke, tmp_path):
    """A private copy of the smoke run (outputs and Snakemake's metadata) for a test that changes it."""
    work, env = smoke
    copy = tmp_path / "pipeline"
    shutil.copytree(work, copy, symlinks=True)
    return copy, {**env, "MLFLOW_TRACKING_URI": f"sqlite:///{copy / 'mlflow.db'}"}


def planned_jobs(dry_run_output: str) -> dict[str, int]:
    """Rule name -> job count from the "Job stats" table of a dry run ({} for nothing to do)."""
    if "Nothing to be done" in dry_run_output:
        return {}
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
        for path in paths.PointPaths(point).evaluated():
            assert path.is_file(), path
        metrics = json.loads((point / paths.METRICS).read_text())
        for key in ("bn_effect_acc", "bn_object_acc", "bn_action_acc", "svm_effect_acc",
                    "svm_object_acc", "svm_action_acc", "object_nmi", "object_ari"):
            assert key in metrics
        for key in ("bn_effect_acc", "bn_object_acc", "bn_action_acc", "object_nmi"):
            assert 0.0 <= metrics[key] <= 1.0, (key, metrics[key])


def test_categories_cover_every_interaction(smoke):
    work, _ = smoke
    features = pd.read_parquet(work / "results/smoke/features.parquet", columns=["interaction_id", "split"])
    for point in point_dirs(work):
        cats = pd.read_parquet(point / paths.CATEGORIES)
        assert sorted(cats.interaction_id) == sorted(features.interaction_id)
        k = int(point.parent.name.split("~")[1])
        assert cats.object_category.between(0, k - 1).all()


def test_report_carries_the_reference_points_numbers(smoke):
    work, _ = smoke
    report = (work / "results/smoke" / paths.REPORT).read_text()
    assert report.splitlines()[0] == "# aff: experiment `smoke`"  # the experiment's own run: no variant named
    for heading in ("Table 1", "Table 2", "Table 3", "Table 4", "Table 5", "Sweep summary",
                    "Planning with the learned affordances"):
        assert heading in report
    metrics = json.loads((work / "results/smoke/sweep/object_k~7/bottleneck~3" / paths.METRICS).read_text())
    assert f"{100 * metrics['bn_effect_acc']:.1f}%" in report
    # every link leads to a file, and every figure of the run but the other points' is linked
    root = work / "results/smoke"
    linked = {(root / target).resolve() for target in re.findall(r"\]\(([^)]+)\)", report)}
    assert all(path.is_file() for path in linked)
    figures = [*root.glob("figures/*.png"), *root.glob("sweep_figures/*.png"), *root.glob("structure/*/dag.png"),
               *root.glob("sweep/object_k~7/bottleneck~3/figures/*.png")]
    assert len(figures) == 1 + len(paths.FEATURE_FIGURES) + len(paths.SWEEP_HEATMAPS) + 3 + len(paths.POINT_FIGURES)  # 3 structures
    assert {path.resolve() for path in figures} <= linked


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
        metrics = json.loads((point / paths.METRICS).read_text())
        logged = by_point[name].data.metrics
        for key, value in metrics.items():
            assert logged[key] == pytest.approx(value), (name, key)


def test_planning_table_is_there(smoke):
    from aff.config import compose
    from aff.plan.closed_loop import PLANNERS, policy_name

    work, _ = smoke
    plan = compose("smoke").plan
    table = pd.read_csv(work / "results/smoke/planning/closed_loop.csv")
    table = table[table.object_type == "all"]
    episodes = pd.read_csv(work / "results/smoke/planning/episodes.csv")
    # every configured goal with every policy, once each, in goal order
    policies = [*(policy_name(p, m) for m in plan.models for p in PLANNERS), "random", "fixed", "oracle"]
    assert [(g.split()[0], p) for g, p in zip(table.goal, table.policy)] == [(g, p) for g in plan.goals
                                                                            for p in policies]
    assert (episodes.groupby(["goal", "policy"]).size() == plan.episodes).all()
    # the rates are the episodes' counts (an "unseen" start is not an attempt)
    attempted = episodes[episodes.outcome != "unseen"].groupby(["goal", "policy"])["success"]
    for row in table.itertuples():
        runs = attempted.get_group((row.goal, row.policy)) if (row.goal, row.policy) in attempted.groups else []
        assert (row.episodes, row.successes) == (len(runs), int(sum(runs))), row
        if row.episodes:
            assert row.success_rate == pytest.approx(row.successes / row.episodes)
            assert 0.0 <= row.ci_low <= row.success_rate <= row.ci_high <= 1.0, row
            assert 0.0 <= row.pose_success_rate <= 1.0 and 0.0 <= row.no_plan_rate <= 1.0, row
        else:
            assert pd.isna(row.success_rate), row


def test_the_dry_run_counts_the_planners_neighbours_as_the_data_holds_them(smoke):
    """aff.config.check_planned_split, from the simulation's plan and the split, agrees with the
    train interactions of the data the plan job reads."""
    from aff.config import ConfigError, check_planned_split, compose, validate

    work, _ = smoke
    features = pd.read_parquet(work / "results/smoke/features.parquet", columns=["action", "split"])
    fewest = int(features[features.split == "train"].action.value_counts().min())
    check_planned_split(validate(compose("smoke", [f"plan.neighbours={fewest}"])))
    with pytest.raises(ConfigError, match=rf"'plan.neighbours' = {fewest + 1}: expected at most {fewest}, the train "
                                          "interactions of the action with the fewest"):
        check_planned_split(validate(compose("smoke", [f"plan.neighbours={fewest + 1}"])))


def test_a_second_run_has_nothing_to_do(smoke):
    work, env = smoke
    dry = snakemake(work, "-n", "--config", "experiment=smoke", env=env)
    assert dry.returncode == 0, dry.stderr[-3000:]
    assert "Nothing to be done" in dry.stdout + dry.stderr


def test_a_copy_of_the_run_has_nothing_to_do(smoke_copy):
    # the premise of smoke_copy: Snakemake sees the copy as complete, so a test's changes are all it sees
    work, env = smoke_copy
    dry = snakemake(work, "-n", "--config", "experiment=smoke", env=env)
    assert dry.returncode == 0, dry.stderr[-3000:]
    assert "Nothing to be done" in dry.stdout + dry.stderr


def test_a_killed_featurize_job_leaves_nothing_finished_and_a_rerun_featurizes_that_shard_alone(smoke_copy):
    work, env = smoke_copy
    exp = paths.ExperimentPaths(Path("results/smoke"))  # as the rules name it, below the working directory
    # what a run killed while featurizing shard 1 leaves: that job's temp file, not the shard's
    # features, and no gathered table (the gather waits for every shard)
    (work / exp.shard_features(1)).rename(work / exp.shard_features_dir / f".{exp.shard_features(1).name}.abc.tmp")
    (work / exp.features).unlink()
    dry = snakemake(work, "-n", "--config", "experiment=smoke", "--", str(exp.features), env=env)
    out = dry.stdout + dry.stderr
    assert dry.returncode == 0, out[-3000:]
    assert planned_jobs(out) == {"featurize": 1, "gather_features": 1}, out[-3000:]
    assert f"output: {exp.shard_features(1)}" in out and f"output: {exp.shard_features(0)}" not in out


def test_after_a_failed_point_a_rerun_does_only_what_is_missing(smoke_copy):
    work, env = smoke_copy
    # what a point whose evaluation failed leaves: no metrics.json there, so no summary yet
    (work / "results/smoke/sweep/object_k~5/bottleneck~2" / paths.METRICS).unlink()
    (work / "results/smoke" / paths.REPORT).unlink()
    dry = snakemake(work, "-n", "--config", "experiment=smoke", env=env)
    out = dry.stdout + dry.stderr
    assert dry.returncode == 0, out[-3000:]
    jobs = planned_jobs(out)
    assert jobs.get("evaluate_point") == 1 and jobs.get("summarize") == 1
    assert {"simulate", "featurize", "learn_autoencoder", "learn_point"}.isdisjoint(jobs)


def test_what_a_failed_forced_job_removed_is_made_again_by_a_plain_run(smoke_copy):
    """Snakemake removes a failed job's outputs and does not remember --forcerun: before, a
    point's, a structure's and the planning's files removed so, with the summary left, were
    never made again, while report.md linked them."""
    work, env = smoke_copy
    exp = paths.ExperimentPaths(Path("results/smoke"))
    point = exp.point(5, 2)
    for lost in (point.metrics, point.figures_dir / "threshold_curves.png", *exp.structure_files("pc"),
                 exp.planning_files[0]):
        (work / lost).unlink()
    dry = snakemake(work, "-n", "--config", "experiment=smoke", env=env)
    out = dry.stdout + dry.stderr
    assert dry.returncode == 0, out[-3000:]
    assert planned_jobs(out) == {"evaluate_point": 1, "learn_structure": 1, "plan": 1, "compare_structures": 1,
                                 "summarize": 1, "all": 1}, out[-3000:]


@pytest.mark.parametrize("override, named", [
    ("sim.no_such_key=1", "no_such_key"),
    ("sim.n_shards=many", "sim.n_shards"),
    ("cluster.object_k=1", "cluster.object_k"),
    ("bn.search.black_list=[[shape,teleport]]", "'teleport'"),
    ("bn.search.order=[[action,shape],[dx,dy,dz]]", "'position_x' is missing"),
    ("bn.search.white_list=[[dx,dy],[dy,dx]]", "dx -> dy -> dx is a cycle"),
    # what no job would see: runtime knobs (set in the experiment's file), a job's wildcard, the experiment
    ("perception.batch_size=7", "perception.batch_size is a runtime key"),
    ("ae.bottleneck=3", "each job takes ae.bottleneck from its output path"),
    ("experiment=paper", "expected --config experiment=paper"),
    # the workflow counts the simulation's train rows per action (aff.config.check_planned_split)
    ("plan.neighbours=500", "'plan.neighbours' = 500: expected at most 10"),
])
def test_bad_overrides_fail_the_dry_run_naming_the_key(tmp_path, override, named):
    done = subprocess.run([*SNAKEMAKE, "--directory", str(tmp_path), "-n", "--config", "experiment=smoke",
                           f"overrides={json.dumps([override])}"], capture_output=True, text=True, timeout=300)
    assert done.returncode != 0
    assert named in done.stdout + done.stderr


def test_without_tracking_no_job_creates_a_store(tmp_path):
    """tracking.enabled=false as an override: no job logs, so none needs the store track_init makes."""
    def rules(*config):
        done = subprocess.run([*SNAKEMAKE, "--directory", str(tmp_path), "-n", "--config", "experiment=smoke",
                               *config], capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-3000:]
        return planned_jobs(done.stdout + done.stderr)

    assert "track_init" in rules()
    assert "track_init" not in rules('overrides=["tracking.enabled=false"]')


def test_unknown_experiment_fails_the_dry_run(tmp_path):
    done = subprocess.run([*SNAKEMAKE, "--directory", str(tmp_path), "-n", "--config", "experiment=nope"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode != 0
    assert "nope" in done.stdout + done.stderr


def test_another_store_reruns_the_jobs_that_log_and_only_those(smoke, tmp_path):
    # MLFLOW_TRACKING_URI is no config key: the runs logged to the old store are not in the new
    # one, where the summary (and a study's comparison) would look them up after all else ran
    work, env = smoke
    dry = snakemake(work, "-n", "--config", "experiment=smoke",
                    env={**env, "MLFLOW_TRACKING_URI": f"sqlite:///{tmp_path / 'other.db'}"})
    out = dry.stdout + dry.stderr
    assert dry.returncode == 0, out[-3000:]
    assert planned_jobs(out) == {"track_init": 1, "evaluate_point": 4, "plan": 1, "learn_structure": 3,
                                 "compare_structures": 1, "summarize": 1, "all": 1}, out[-3000:]


# Every rule of the smoke experiment with its number of jobs (2 shards, a 2 x 2 sweep grid).
EVERYTHING = {"simulate": 2, "scene_figure": 1, "featurize": 2, "gather_features": 1, "feature_figures": 1,
              "learn_effects": 1,
              "learn_autoencoder": 2, "learn_svm": 1, "learn_point": 4, "evaluate_point": 4, "oracle": 1, "plan": 1,
              "summarize": 1, "factor_nodes": 1, "learn_structure": 3, "compare_structures": 1, "all": 1}


@pytest.mark.parametrize("overrides, jobs", [
    (["cluster.space=pca"], {"learn_point": 4, "evaluate_point": 4, "plan": 1, "summarize": 1, "all": 1}),
    (["ablation=no_shape"], {"learn_effects": 1, "learn_svm": 1, "learn_point": 4, "evaluate_point": 4, "plan": 1,
                             "summarize": 1, "all": 1}),
    (["plan.episodes=2"], {"oracle": 1, "plan": 1, "summarize": 1, "all": 1}),
    (["plan.models=[conditioned]"], {"plan": 1, "summarize": 1, "all": 1}),  # the oracle needs no model
    # the sweep's network stays, and the fixed graph and pc are the base run's
    (["bn.search.score=k2"], {"learn_structure": 1, "compare_structures": 1, "summarize": 1, "all": 1}),
    # a featurizer key: one featurize job per shard and everything after them; the oracle and the
    # planner perceive with it too. The split's key: the gather, not the shards' features
    (["perception.median_size=3"], {k: v for k, v in EVERYTHING.items() if k not in ("simulate", "scene_figure")}),
    (["perception.test_fraction=0.5"], {k: v for k, v in EVERYTHING.items()
                                        if k not in ("simulate", "scene_figure", "featurize", "oracle")}),
    (["sim.camera.noise_variance_cm2=0.3"], EVERYTHING),
    # one more shard: only the new one simulated and featurized (into the experiment's own
    # folders), then the gather of all three and everything after it; the same scenes for the
    # oracle and the figure
    (["sim.n_shards=3"], {**{k: v for k, v in EVERYTHING.items() if k not in ("scene_figure", "oracle")},
                          "simulate": 1, "featurize": 1}),
    # a key given twice, the last value the experiment's own (smoke's plan.episodes is 1): nothing
    (["plan.episodes=2", "plan.episodes=1"], {}),
])
def test_an_override_plans_exactly_the_jobs_whose_results_it_changes(smoke, overrides, jobs):
    work, env = smoke
    dry = snakemake(work, "-n", "--config", "experiment=smoke", f"overrides={json.dumps(overrides)}", env=env)
    out = dry.stdout + dry.stderr
    assert dry.returncode == 0, out[-3000:]
    assert planned_jobs(out) == jobs, out[-3000:]


def _files(root: Path, skip=("variants", "studies")) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file() and p.relative_to(root).parts[0] not in skip}


def test_a_study_compares_its_variants_and_leaves_the_base_run_byte_identical(smoke_copy):
    work, env = smoke_copy
    base = work / "results/smoke"
    before = _files(base)
    done = snakemake(work, "--config", "experiment=smoke", "study=smoke", env=env)
    assert done.returncode == 0, done.stderr[-4000:]
    assert _files(base) == before  # nothing of the base run was rewritten
    study = base / "studies/smoke"
    table = pd.read_csv(study / "comparison.csv").set_index("variant")
    assert list(table.index) == ["base", "no_shape_effect"] and (table["n_seeds"] == 2).all()
    # the base row's seed 0 is the base run itself, shared by reference
    seed0 = json.loads((base / "sweep/object_k~5/bottleneck~2" / paths.METRICS).read_text())
    seed1 = json.loads((base / "variants/learn_seed=1/sweep/object_k~5/bottleneck~2" / paths.METRICS).read_text())
    assert table.loc["base", "bn_effect_acc_mean"] == pytest.approx((seed0["bn_effect_acc"] + seed1["bn_effect_acc"]) / 2)
    # the effect variant shares the autoencoders of its seeds: the one of seed 1 was trained once
    assert not (base / "variants/ablation=no_shape,learn_seed=1/ae").exists()
    assert (base / "variants/learn_seed=1/ae/bottleneck~2" / paths.AE_MODEL).is_file()
    assert "seed" in (study / "comparison.md").read_text()
    again = snakemake(work, "-n", "--config", "experiment=smoke", "study=smoke", env=env)
    assert "Nothing to be done" in again.stdout + again.stderr
    # what a failed forced learn_point of a member leaves: before, with the comparison there,
    # a plain run of the study had nothing to do and the member's files stayed lost
    shutil.rmtree(base / "variants/ablation=no_shape,learn_seed=1/sweep/object_k~5/bottleneck~2")
    lost = snakemake(work, "-n", "--config", "experiment=smoke", "study=smoke", env=env)
    out = lost.stdout + lost.stderr
    assert planned_jobs(out) == {"learn_point": 1, "evaluate_point": 1, "compare_study": 1, "all": 1}, out[-3000:]


@pytest.mark.parametrize("config, named", [
    (["study=nope"], "one of ['default', 'pca', 'smoke']"),
    (["overrides=[ablation=nope]"], "Available options in 'ablation'"),
])
def test_unknown_study_or_ablation_fails_the_dry_run_naming_the_options(tmp_path, config, named):
    done = subprocess.run([*SNAKEMAKE, "--directory", str(tmp_path), "-n", "--config", "experiment=smoke", *config],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode != 0
    assert named in done.stdout + done.stderr


def test_a_variant_folder_recorded_for_other_overrides_fails_the_dry_run(tmp_path):
    folder = tmp_path / "results/smoke/variants/cluster.space=pca"
    folder.mkdir(parents=True)
    (folder / "variant.yaml").write_text("overrides: [cluster.space=raw]\n")
    done = subprocess.run([*SNAKEMAKE, "--directory", str(tmp_path), "-n", "--config", "experiment=smoke",
                           "overrides=[cluster.space=pca]"], capture_output=True, text=True, timeout=300)
    assert done.returncode != 0
    assert "records the overrides ['cluster.space=raw']" in done.stdout + done.stderr
    assert sorted(p.name for p in folder.iterdir()) == ["variant.yaml"]


# --- the HTML report: `snakemake --report results/<exp>/report.html` (README) --------------
browser = test_mlflow_ui.browser  # headless Chromium, skipped with a message where it is missing


@pytest.fixture(scope="module")
def smoke_report(smoke, tmp_path_factory):
    work, env = smoke
    html = tmp_path_factory.mktemp("report") / "report.html"
    built = snakemake(work, "--report", str(html), "--config", "experiment=smoke", env=env)
    assert built.returncode == 0, built.stderr[-4000:]
    return html


def _open_entry(driver, html: Path, category: str, subcategory: str, first_label: str, button: int) -> str:
    """Open the report, go to ``category`` / ``subcategory`` by its links, press the ``button``-th
    button (0: view, 1: info) of the entry whose first label is ``first_label``; the page's text."""
    from selenium.webdriver.common.by import By

    driver.get(html.as_uri())
    test_mlflow_ui._wait_for(driver, category)
    driver.find_element(By.LINK_TEXT, category).click()
    test_mlflow_ui._wait_for(driver, subcategory)
    driver.find_element(By.LINK_TEXT, subcategory).click()
    test_mlflow_ui._wait_for(driver, first_label)
    (row,) = [r for r in driver.find_elements(By.TAG_NAME, "tr")
              if r.find_elements(By.TAG_NAME, "td") and r.find_elements(By.TAG_NAME, "td")[0].text == first_label]
    row.find_elements(By.TAG_NAME, "a")[button].click()
    return test_mlflow_ui._body_text(driver)


def _shown_image(driver) -> str:
    """The data URI of the image the report shows (its file name is in it)."""
    from selenium.webdriver.common.by import By

    (image,) = [i for i in driver.find_elements(By.TAG_NAME, "img")
                if (i.get_attribute("src") or "").startswith("data:image/png")]
    return image.get_attribute("src")[:200]


def test_html_report_shows_table1_caption_latent_space_and_heatmap(smoke_report, browser):
    text = _open_entry(browser, smoke_report, "Tables 1-5", "Table 1: argmax", "7", button=1)
    assert "Table 1 at object K = 7" in text and "The paper's network scored 70.3%" in text
    _open_entry(browser, smoke_report, "Figures", "Fig. 5: object categories in the latent space", "7", button=0)
    assert "filename=latent_space.png" in _shown_image(browser)
    heatmap = paths.SWEEP_HEATMAPS["bn_effect_acc"]
    _open_entry(browser, smoke_report, "Sweep", "Heat maps over object K x bottleneck", heatmap, button=0)
    assert "filename=bn_effect_acc.png" in _shown_image(browser)
