"""The learning stages end to end on a synthetic features table, and their bad-input errors."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import torch
from omegaconf import OmegaConf
from sklearn.metrics import adjusted_rand_score

from aff import variants
from aff.config import ConfigError, compose, provenance
from aff.learn.autoencoder import AutoencoderEmbedding
from aff.learn.bayesnet import AffordanceNetwork
from aff.learn.inputs import FeaturesError, read_features, read_inputs
from aff.learn.stages import learn_autoencoder, learn_effects, learn_point, learn_svms
from aff.learn.svm import baseline_xy, load_baseline
from aff.paths import CATEGORIES, EFFECT_CATEGORIES, LATENT, OBJECT_SPACE, SHARED_BASELINES, ExperimentPaths
from synthetic_features import synthetic_features


@pytest.fixture(scope="module")
def cfg():
    return compose("smoke", ["ae.max_epochs=20", "svm.max_train_rows=200"])


@pytest.fixture(scope="module")
def run(tmp_path_factory, cfg):
    exp = ExperimentPaths(tmp_path_factory.mktemp("exp"))
    features = exp.features
    synthetic_features(400, seed=4).to_parquet(features)
    learn_effects(features, exp.effects_dir, cfg.cluster, inputs=cfg.inputs)
    learn_autoencoder(features, exp.ae_dir(3), cfg.ae, inputs=cfg.inputs)
    learn_svms(features, exp.effects_dir, exp.svm_dir, cfg.svm, inputs=cfg.inputs)
    point = exp.point(7, 3)
    learn_point(features, exp.effects_dir, exp.ae_dir(3), point.dir, inputs=cfg.inputs, cluster=cfg.cluster,
                bottleneck=3, bn=cfg.bn, svm=cfg.svm, record=OmegaConf.to_yaml(provenance(cfg, "learn_point")))
    return exp, features, point


def test_every_output_exists_and_categories_cover_every_row(run):
    exp, features, point = run
    df = pd.read_parquet(features)
    cats = pd.read_parquet(point.categories)
    assert list(cats.columns) == ["interaction_id", "split", "object_category", "effect_category"]
    assert cats["interaction_id"].tolist() == df["interaction_id"].tolist()
    assert cats["split"].tolist() == df["split"].tolist()
    assert str(cats["object_category"].dtype) == "int64" and set(cats["object_category"]) == set(range(7))
    assert set(cats["effect_category"]) == set(range(5))
    effects = pd.read_parquet(exp.effect_categories)
    np.testing.assert_array_equal(effects["effect_category"], cats["effect_category"])
    for name in SHARED_BASELINES:
        assert load_baseline(exp.shared_svm(name)).classes_.size >= 2
    assert load_baseline(point.svm).classes_.tolist() == list(range(7))
    assert OmegaConf.load(point.config).config.cluster.object_k == 7


def test_shared_svm_predictions_are_the_models_answers_for_the_test_rows(run, cfg):
    """evaluate_point reads these instead of asking the shared models at every point."""
    exp, features, _ = run
    df = read_inputs(features, cfg.inputs)
    test = df[df["split"] == "test"]
    predicted = pd.read_parquet(exp.svm_predictions)
    assert predicted["interaction_id"].tolist() == test["interaction_id"].tolist()
    categories = pd.read_parquet(exp.effect_categories)
    for name in SHARED_BASELINES:
        X, _ = baseline_xy(name, test, categories, object_set=cfg.inputs.object_set)
        np.testing.assert_array_equal(predicted[name], load_baseline(exp.shared_svm(name)).predict(X))


def test_autoencoder_outputs(run):
    exp, features, _ = run
    loss = pd.read_csv(exp.ae_loss(3))
    assert list(loss.columns) == ["epoch", "train_loss", "val_loss"] and len(loss) >= 1
    latent = pd.read_parquet(exp.latent(3))
    assert list(latent.columns) == ["interaction_id", "split", "z_0", "z_1", "z_2"]
    model = AutoencoderEmbedding.load(exp.ae_model(3))
    df = read_features(features)
    np.testing.assert_allclose(model.transform(df[[c for c in df.columns if c.startswith("init_")]].to_numpy()),
                               latent[["z_0", "z_1", "z_2"]].to_numpy())
    assert torch.load(exp.ae_model(3), weights_only=True)["widths"] == [43, 21, 10, 5, 3]


def test_network_is_fitted_on_the_train_categories(run):
    _, features, point = run
    net = AffordanceNetwork.load(point.network)
    assert net.cardinality == {"object": 7, "action": 4, "effect": 5}
    cats = pd.read_parquet(point.categories)
    train = cats[cats["split"] == "train"]
    n, k = len(train), 7
    counts = np.bincount(train["object_category"], minlength=k)
    # BDeu with equivalent sample size s: (N_o + s/K) / (N + s)
    s = net.equivalent_sample_size
    np.testing.assert_allclose(net.p_object_, (counts + s / k) / (n + s))


@pytest.mark.parametrize("space", ["pca", "raw"])
def test_ablation_spaces(run, cfg, tmp_path, space):
    exp, features, point = run
    cluster = OmegaConf.merge(cfg.cluster, {"space": space})
    learn_point(features, exp.effects_dir, None, tmp_path, inputs=cfg.inputs, cluster=cluster, bottleneck=3, bn=cfg.bn,
                svm=cfg.svm, record="")
    assert (tmp_path / OBJECT_SPACE).is_file()
    cats = pd.read_parquet(tmp_path / CATEGORIES)
    # the synthetic object types are well separated in the raw features
    truth = pd.read_parquet(features)["object_type"]
    assert adjusted_rand_score(truth, cats["object_category"]) > 0.5


def test_stages_are_repeatable(run, cfg, tmp_path):
    exp, features, point = run
    learn_effects(features, tmp_path / "effects", cfg.cluster, inputs=cfg.inputs)
    learn_autoencoder(features, tmp_path / "ae", cfg.ae, inputs=cfg.inputs)
    for first, second in [(exp.effect_categories, tmp_path / "effects" / EFFECT_CATEGORIES),
                          (exp.latent(3), tmp_path / "ae" / LATENT)]:
        pd.testing.assert_frame_equal(pd.read_parquet(first), pd.read_parquet(second))


def test_bad_features_files(tmp_path, cfg):
    df = synthetic_features(30, seed=1)
    with pytest.raises(FeaturesError, match="does not exist"):
        read_features(tmp_path / "nope.parquet")
    df.drop(columns=["effect_x_min"]).to_parquet(tmp_path / "a.parquet")
    with pytest.raises(FeaturesError, match=r"a.parquet: column\(s\) \['effect_x_min'\] missing"):
        read_features(tmp_path / "a.parquet")
    df.assign(split="test").to_parquet(tmp_path / "b.parquet")
    with pytest.raises(FeaturesError, match="no rows with split == 'train'"):
        read_features(tmp_path / "b.parquet")
    df.assign(action="throw").to_parquet(tmp_path / "c.parquet")
    with pytest.raises(FeaturesError, match="column 'action' has value 'throw'"):
        read_features(tmp_path / "c.parquet")
    df.assign(init_x_min=np.nan).to_parquet(tmp_path / "d.parquet")
    with pytest.raises(FeaturesError, match="column 'init_x_min' has NaN"):
        read_features(tmp_path / "d.parquet")
    (tmp_path / "e.parquet").write_text("not parquet")
    with pytest.raises(FeaturesError, match="not a readable Parquet file"):
        read_features(tmp_path / "e.parquet")


def test_k_above_the_training_rows_fails_before_fitting(tmp_path, cfg):
    df = synthetic_features(30, seed=1)
    df.to_parquet(tmp_path / "f.parquet")
    n_train = int((df["split"] == "train").sum())
    with pytest.raises(ConfigError, match=rf"cluster.effect_k' = 50: expected an integer in \[2, {n_train}\]"):
        learn_effects(tmp_path / "f.parquet", tmp_path / "out", OmegaConf.merge(cfg.cluster, {"effect_k": 50}),
                      inputs=cfg.inputs)
    assert not (tmp_path / "out").exists()


def test_point_needs_the_shared_stages(tmp_path, cfg):
    synthetic_features(30, seed=1).to_parquet(tmp_path / "f.parquet")
    with pytest.raises(FileNotFoundError, match="run the effects stage first"):
        learn_point(tmp_path / "f.parquet", tmp_path / "effects", tmp_path / "ae", tmp_path / "p", inputs=cfg.inputs,
                    cluster=cfg.cluster,
                    bottleneck=3, bn=cfg.bn, svm=cfg.svm, record="")


@pytest.mark.slow  # five app processes, about 20 s
def test_hydra_apps_and_multirun(tmp_path):
    import subprocess
    import sys

    exp = ExperimentPaths(tmp_path / "smoke")
    exp.exp_dir.mkdir()
    synthetic_features(120, seed=6).to_parquet(exp.features)
    common = ["experiment=smoke", f"paths.results={tmp_path}", "ae.max_epochs=5"]

    def app(name, *args):
        done = subprocess.run([sys.executable, "-m", f"aff.apps.{name}", *args, *common], cwd=tmp_path,
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr[-2000:]

    app("learn_effects")
    app("learn_autoencoder", "ae.bottleneck=2")
    app("learn_svm")
    app("learn_point", "-m", "cluster.object_k=2,3", "ae.bottleneck=2")
    # ae.max_epochs=5 is a variant of the smoke experiment: the autoencoder and what uses it
    # go below variants/ae.max_epochs=5/, the features and effects stay the experiment's
    run = ExperimentPaths.of_run(variants.resolve("smoke", common))
    assert run.root("learn_point") == exp.exp_dir / "variants" / "ae.max_epochs=5"
    assert run.effect_model == exp.effect_model and run.effect_model.is_file()
    for k in (2, 3):
        point = run.point(k, 2)
        assert AffordanceNetwork.load(point.network).cardinality["object"] == k
        assert OmegaConf.load(point.config).config.cluster.object_k == k
    # bad input fails before anything is written
    bad = subprocess.run([sys.executable, "-m", "aff.apps.learn_point", "cluster.object_k=1", *common],
                         cwd=tmp_path, capture_output=True, text=True)
    assert bad.returncode != 0 and "config key 'cluster.object_k' = 1" in bad.stderr
    assert not exp.point(1, 3).dir.exists()


def test_the_learning_stages_module_does_not_import_torch():
    """learn_svm and learn_effects import aff.learn.stages: torch would cost each about 1.5 s.
    (learn_point loads torch anyway, through pgmpy: docs/simulation-speed.md, "Every job's start".)"""
    code = "import sys, aff.learn.stages; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
