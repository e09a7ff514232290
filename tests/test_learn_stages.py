"""The learning stages end to end on a synthetic features table, and their bad-input errors."""

import numpy as np
import pandas as pd
import pytest
import torch
from omegaconf import OmegaConf
from sklearn.metrics import adjusted_rand_score

import aff.learn.config
from aff.config import ConfigError, compose
from aff.learn import layout
from aff.learn.autoencoder import AutoencoderEmbedding
from aff.learn.bayesnet import AffordanceNetwork
from aff.learn.inputs import FeaturesError, read_features
from aff.learn.stages import learn_autoencoder, learn_effects, learn_point, learn_svms
from aff.learn.layout import SHARED_BASELINES
from aff.learn.svm import load_baseline
from aff.learn.synthetic import synthetic_features


@pytest.fixture(scope="module")
def cfg():
    return compose("smoke", ["ae.max_epochs=20", "svm.max_train_rows=200"])


@pytest.fixture(scope="module")
def run(tmp_path_factory, cfg):
    exp = tmp_path_factory.mktemp("exp")
    features = exp / "features.parquet"
    synthetic_features(400, seed=4).to_parquet(features)
    learn_effects(features, layout.effects_dir(exp), cfg.cluster)
    learn_autoencoder(features, layout.autoencoder_dir(exp, 3), cfg.ae)
    learn_svms(features, layout.effects_dir(exp), layout.svm_dir(exp), cfg.svm)
    point = layout.point_dir(exp, 7, 3)
    learn_point(features, layout.effects_dir(exp), layout.autoencoder_dir(exp, 3), point, cluster=cfg.cluster,
                bottleneck=3, bn=cfg.bn, svm=cfg.svm, resolved_config=OmegaConf.to_yaml(cfg))
    return exp, features, point


def test_every_output_exists_and_categories_cover_every_row(run):
    exp, features, point = run
    df = pd.read_parquet(features)
    cats = pd.read_parquet(point / layout.CATEGORIES)
    assert list(cats.columns) == ["interaction_id", "split", "object_category", "effect_category"]
    assert cats["interaction_id"].tolist() == df["interaction_id"].tolist()
    assert cats["split"].tolist() == df["split"].tolist()
    assert str(cats["object_category"].dtype) == "int64" and set(cats["object_category"]) == set(range(7))
    assert set(cats["effect_category"]) == set(range(5))
    effects = pd.read_parquet(layout.effects_dir(exp) / layout.EFFECT_CATEGORIES)
    np.testing.assert_array_equal(effects["effect_category"], cats["effect_category"])
    for name in SHARED_BASELINES:
        assert load_baseline(layout.svm_dir(exp) / layout.svm_file(name)).classes_.size >= 2
    assert load_baseline(point / layout.svm_file("object_from_effect_action")).classes_.tolist() == list(range(7))
    assert OmegaConf.load(point / layout.CONFIG).cluster.object_k == 7


def test_autoencoder_outputs(run):
    exp, features, _ = run
    ae_dir = layout.autoencoder_dir(exp, 3)
    loss = pd.read_csv(ae_dir / layout.AE_LOSS)
    assert list(loss.columns) == ["epoch", "train_loss", "val_loss"] and len(loss) >= 1
    latent = pd.read_parquet(ae_dir / layout.LATENT)
    assert list(latent.columns) == ["interaction_id", "split", "z_0", "z_1", "z_2"]
    model = AutoencoderEmbedding.load(ae_dir / layout.AE_MODEL)
    df = read_features(features)
    np.testing.assert_allclose(model.transform(df[[c for c in df.columns if c.startswith("init_")]].to_numpy()),
                               latent[["z_0", "z_1", "z_2"]].to_numpy())
    assert torch.load(ae_dir / layout.AE_MODEL, weights_only=True)["widths"] == [43, 21, 10, 5, 3]


def test_network_is_fitted_on_the_train_categories(run):
    _, features, point = run
    net = AffordanceNetwork.load(point / layout.NETWORK)
    assert net.cardinality == {"object": 7, "action": 4, "effect": 5}
    cats = pd.read_parquet(point / layout.CATEGORIES)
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
    learn_point(features, layout.effects_dir(exp), None, tmp_path, cluster=cluster, bottleneck=3, bn=cfg.bn,
                svm=cfg.svm, resolved_config="")
    assert (tmp_path / layout.OBJECT_SPACE).is_file()
    cats = pd.read_parquet(tmp_path / layout.CATEGORIES)
    # the synthetic object types are well separated in the raw features
    truth = pd.read_parquet(features)["object_type"]
    assert adjusted_rand_score(truth, cats["object_category"]) > 0.5


def test_stages_are_repeatable(run, cfg, tmp_path):
    exp, features, point = run
    learn_effects(features, tmp_path / "effects", cfg.cluster)
    learn_autoencoder(features, tmp_path / "ae", cfg.ae)
    for name, first, second in [(layout.EFFECT_CATEGORIES, layout.effects_dir(exp), tmp_path / "effects"),
                                (layout.LATENT, layout.autoencoder_dir(exp, 3), tmp_path / "ae")]:
        pd.testing.assert_frame_equal(pd.read_parquet(first / name), pd.read_parquet(second / name))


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
        learn_effects(tmp_path / "f.parquet", tmp_path / "out", OmegaConf.merge(cfg.cluster, {"effect_k": 50}))
    assert not (tmp_path / "out").exists()


def test_point_needs_the_shared_stages(tmp_path, cfg):
    synthetic_features(30, seed=1).to_parquet(tmp_path / "f.parquet")
    with pytest.raises(FileNotFoundError, match="run the effects stage first"):
        learn_point(tmp_path / "f.parquet", tmp_path / "effects", tmp_path / "ae", tmp_path / "p", cluster=cfg.cluster,
                    bottleneck=3, bn=cfg.bn, svm=cfg.svm, resolved_config="")


@pytest.mark.parametrize("experiment", ["smoke", "paper"])
def test_experiments_pass_validation(experiment):
    aff.learn.config.validate(compose(experiment))


@pytest.mark.parametrize("override, key", [
    ("cluster.object_k=1", "cluster.object_k"), ("cluster.effect_k=0", "cluster.effect_k"),
    ("ae.bottleneck=43", "ae.bottleneck"), ("ae.bottleneck=0", "ae.bottleneck"),
    ("ae.activation=swish", "ae.activation"), ("ae.val_fraction=0", "ae.val_fraction"),
    ("cluster.space=tsne", "cluster.space"), ("bn.estimator=em", "bn.estimator"),
    ("bn.equivalent_sample_size=0", "bn.equivalent_sample_size"), ("svm.gamma=auto", "svm.gamma"),
    ("svm.C=-1", "svm.C"), ("svm.max_train_rows=1", "svm.max_train_rows"), ("ae.lr=0", "ae.lr"),
])
def test_config_errors_name_the_key(override, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        aff.learn.config.validate(compose("smoke", [override]))


def test_null_max_train_rows_means_all_rows():
    aff.learn.config.validate(compose("smoke", ["svm.max_train_rows=null"]))


def test_hydra_apps_and_multirun(tmp_path):
    import subprocess
    import sys

    exp = tmp_path / "smoke"
    exp.mkdir()
    synthetic_features(120, seed=6).to_parquet(exp / "features.parquet")
    common = ["experiment=smoke", f"paths.results={tmp_path}", "ae.max_epochs=5"]

    def app(name, *args):
        done = subprocess.run([sys.executable, "-m", f"aff.apps.{name}", *args, *common], cwd=tmp_path,
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr[-2000:]

    app("learn_effects")
    app("learn_autoencoder", "ae.bottleneck=2")
    app("learn_svm")
    app("learn_point", "-m", "cluster.object_k=2,3", "ae.bottleneck=2")
    for k in (2, 3):
        point = layout.point_dir(exp, k, 2)
        assert AffordanceNetwork.load(point / layout.NETWORK).cardinality["object"] == k
        assert OmegaConf.load(point / layout.CONFIG).cluster.object_k == k
    # bad input fails before anything is written
    bad = subprocess.run([sys.executable, "-m", "aff.apps.learn_point", "cluster.object_k=1", *common],
                         cwd=tmp_path, capture_output=True, text=True)
    assert bad.returncode != 0 and "config key 'cluster.object_k' = 1" in bad.stderr
    assert not layout.point_dir(exp, 1, 3).exists()
