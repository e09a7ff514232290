"""The ``inputs`` views (object feature set, vanished effect), ``cluster.standardize`` and the
ablation choices: known answers on hand-made arrays, a planted leak, and one small run of the
learning stages through to planning's categoriser."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf
from sklearn.pipeline import Pipeline

import aff.config
import synthetic_features as synth
from aff.config import ConfigError, compose
from aff.data.features import columns, feature_names
from aff.data.shards import ACTIONS
from aff.learn.inputs import effect_view, object_state_view, object_view, read_inputs, vanished
from aff.learn.svm import BaselineSVM, baseline_xy
from aff.paths import ExperimentPaths

NAMES = feature_names(2)  # visibility, x_min .. z_max, polar_00, polar_01, azimuth_00, azimuth_01


def test_object_view_known_answers():
    X = np.array([[1, .1, .4, -.2, .3, 0, .5, .6, .4, .7, .3],
                  [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]], dtype=float)
    same, names = object_view(X, NAMES, "all")
    assert names == NAMES and np.array_equal(same, X)
    shape, names = object_view(X, NAMES, "shape")
    assert names == ("visibility", "polar_00", "polar_01", "azimuth_00", "azimuth_01")
    np.testing.assert_array_equal(shape, X[:, [0, 7, 8, 9, 10]])
    sizes, names = object_view(X, NAMES, "no_position")
    assert names[:4] == ("visibility", "size_x", "size_y", "size_z") and names[4:] == NAMES[7:]
    np.testing.assert_allclose(sizes[0], [1, .3, .5, .5, .6, .4, .7, .3])
    np.testing.assert_array_equal(sizes[1], 0)
    np.testing.assert_array_equal(object_state_view(X, "shape"), shape)  # names from the width (7 + 2 * 2)
    with pytest.raises(ConfigError, match="inputs.object_set"):
        object_view(X, NAMES, "colour")


def _effects_table() -> pd.DataFrame:
    """Three rows: stays visible, vanishes, never visible."""
    init = np.array([[1, .1, .2, .3, .4, .5, .6, .7, .8, .9, 1.], [1, .1, .2, .3, .4, .5, .6, .7, .8, .9, 1.],
                     np.zeros(11)])
    final = np.array([[1, .2, .3, .3, .4, .5, .6, .6, .9, .8, 1.1], np.zeros(11), np.zeros(11)])
    parts = [pd.DataFrame({"interaction_id": [0, 1, 2], "action": ["lift"] * 3, "split": ["train"] * 3})]
    parts += [pd.DataFrame(v, columns=columns(s, names=NAMES)) for s, v in
              (("init", init), ("final", final), ("effect", final - init))]
    return pd.concat(parts, axis=1)


def test_effect_view_zeroes_vanished_rows_only():
    df = _effects_table()
    eff = columns("effect", names=NAMES)
    assert vanished(df).tolist() == [False, True, True]
    assert effect_view(df, "zeros") is df
    no_shape = effect_view(df, "no_shape")[eff].to_numpy()
    only = effect_view(df, "visibility_only")[eff].to_numpy()
    before = df[eff].to_numpy()
    for view in (no_shape, only):
        np.testing.assert_array_equal(view[0], before[0])  # a visible row is untouched
        np.testing.assert_array_equal(view[2], 0)
    np.testing.assert_allclose(no_shape[1], [-1, -.1, -.2, -.3, -.4, -.5, -.6, 0, 0, 0, 0])
    np.testing.assert_allclose(only[1], [-1] + [0] * 10)
    np.testing.assert_array_equal(df[eff].to_numpy(), before)  # a copy
    assert effect_view(df, "no_shape")[columns("init", names=NAMES)].equals(df[columns("init", names=NAMES)])
    with pytest.raises(ConfigError, match="inputs.vanished_effect"):
        effect_view(df, "none")


def _leak_accuracy(df: pd.DataFrame, vanished_effect: str) -> float:
    """SVM (b), object from effect + action, on the rows where a ball rolled out of view: test accuracy."""
    df = effect_view(df, vanished_effect)
    rows = df[vanished(df) & df["object_type"].isin(["ball_small", "ball_large"])].reset_index(drop=True)
    cats = pd.DataFrame({"interaction_id": rows["interaction_id"],
                         "object_category": (rows["object_type"] == "ball_large").astype(int)})
    train = rows.index % 2 == 0
    X, y = baseline_xy("object_from_effect_action", rows, cats)
    model = BaselineSVM(max_train_rows=None).fit(X[train], y[train])
    return float((model.predict(X[~train]) == y[~train]).mean())


@pytest.mark.parametrize("same_size", [True, False])
def test_vanished_effect_closes_the_shape_leak(monkeypatch, same_size):
    """Planted: two balls roll out of view. When they differ only in shape, their zeros-effect
    (minus the initial features) tells them apart and the no_shape effect does not; when their
    sizes differ too, no_shape still leaks the size through the position change and only
    visibility_only is at chance."""
    from aff.data.shards import OBJECT_TYPES

    assert OBJECT_TYPES[:2] == ("ball_small", "ball_large")
    if same_size:
        half = synth._HALF.copy()
        half[1] = half[0]
        monkeypatch.setattr(synth, "_HALF", half)
    df = synth.synthetic_features(1400, seed=3)
    accuracy = {v: _leak_accuracy(df, v) for v in ("zeros", "no_shape", "visibility_only")}
    assert accuracy["zeros"] > 0.9
    assert accuracy["visibility_only"] < 0.7
    assert (accuracy["no_shape"] < 0.7) if same_size else (accuracy["no_shape"] > 0.9), accuracy


def test_autoencoder_remembers_its_object_set(tmp_path):
    from aff.learn.autoencoder import AutoencoderEmbedding

    df = synth.synthetic_features(120, seed=1)
    X = df[columns("init")].to_numpy()
    model = AutoencoderEmbedding(bottleneck=2, max_epochs=2, object_set="no_position", progress=False).fit(X)
    assert model.widths_[0] == 40
    model.save(tmp_path / "ae.pt")
    back = AutoencoderEmbedding.load(tmp_path / "ae.pt", object_set="no_position")
    assert back.object_set == "no_position"
    np.testing.assert_allclose(back.transform(X), model.transform(X))
    with pytest.raises(ConfigError, match="inputs.object_set"):
        AutoencoderEmbedding.load(tmp_path / "ae.pt", object_set="all")
    with pytest.raises(ValueError, match=r"shape \(n, 43\)"):
        model.transform(X[:, :40])


def test_bottleneck_is_checked_against_the_object_set(tmp_path):
    from aff.learn.stages import learn_autoencoder

    cfg = compose("smoke", ["inputs.object_set=shape"])
    synth.synthetic_features(60, seed=1).to_parquet(tmp_path / "f.parquet")
    with pytest.raises(ConfigError, match=r"'ae.bottleneck' = 37: expected an integer below the 37 object features"):
        learn_autoencoder(tmp_path / "f.parquet", tmp_path / "ae", OmegaConf.merge(cfg.ae, {"bottleneck": 37}),
                          inputs=cfg.inputs)
    assert not (tmp_path / "ae").exists()


def test_standardized_object_kmeans_and_its_fast_predict():
    """One stretched axis (sd 50) dominates plain K-means; standardised, the clusters along the
    other axis are found, and the planner's fast nearest centre agrees with the pipeline."""
    from aff.learn.categories import nearest_centre, object_model

    rng = np.random.default_rng(0)
    groups = rng.integers(0, 2, 400)
    z = np.column_stack([rng.normal(0, 50, 400), groups * 4 + rng.normal(0, .3, 400)])
    plain = object_model(2, 4, 100, 0, standardize=False).fit(z)
    scaled = object_model(2, 4, 100, 0, standardize=True).fit(z)
    agree = lambda labels: max((labels == groups).mean(), (labels != groups).mean())  # noqa: E731
    assert agree(scaled.predict(z)) == 1.0 and agree(plain.predict(z)) < 0.8
    for model in (plain, scaled):
        np.testing.assert_array_equal(nearest_centre(model)(z), model.predict(z))


def _learned_point(root: Path, overrides: list[str], features: pd.DataFrame):
    """(cfg, paths) of the smoke config with ``overrides``, its point (4, 3) learned on ``features``
    by the pipeline's own stages (no autoencoder: a PCA space)."""
    from aff.learn.stages import learn_effects, learn_point, learn_svms

    cfg = compose("smoke", [f"paths.results={root}", "cluster.space=pca", "cluster.object_k=4", "cluster.n_init=2",
                            "svm.max_train_rows=100", *overrides])
    exp = ExperimentPaths.from_config(cfg)
    exp.features.parent.mkdir(parents=True)
    features.to_parquet(exp.features)
    learn_effects(exp.features, exp.effects_dir, cfg.cluster, inputs=cfg.inputs)
    learn_svms(exp.features, exp.effects_dir, exp.svm_dir, cfg.svm, inputs=cfg.inputs)
    learn_point(exp.features, exp.effects_dir, None, exp.point(4, 3).dir, inputs=cfg.inputs, cluster=cfg.cluster,
                bottleneck=3, bn=cfg.bn, svm=cfg.svm, record="")
    return cfg, exp


@pytest.fixture(scope="module")
def ablated(tmp_path_factory):
    """Learning on the shape set, visibility-only vanished effects, standardised PCA space."""
    return _learned_point(tmp_path_factory.mktemp("inputs"), ["inputs.object_set=shape",
                                                               "inputs.vanished_effect=visibility_only",
                                                               "cluster.standardize=true"],
                          synth.synthetic_features(300, seed=2))


def test_saved_models_keep_object_set_and_standardize(ablated):
    from aff.learn.categories import load_model, load_space_model
    from aff.learn.svm import load_baseline

    cfg, exp = ablated
    point = exp.point(4, 3)
    space = load_space_model(point.object_space, "shape")
    assert space[0].object_set == "shape" and space[1].n_features_in_ == 37
    with pytest.raises(ConfigError, match="inputs.object_set"):
        load_space_model(point.object_space, "all")
    objects = load_model(point.object_model)
    assert isinstance(objects, Pipeline) and objects[0].__class__.__name__ == "StandardScaler"
    z = objects[0].transform(space.transform(read_inputs(exp.features, cfg.inputs)[columns("init")].to_numpy()))
    np.testing.assert_allclose(z.mean(axis=0), 0, atol=0.2)  # standardised on train, so about 0 on all rows
    svm = load_baseline(point.svm, cfg.inputs)
    assert svm.inputs_ == {"object_set": "shape", "vanished_effect": "visibility_only"}
    with pytest.raises(ConfigError, match="inputs.vanished_effect"):
        load_baseline(point.svm, {"object_set": "shape", "vanished_effect": "zeros"})


def test_effect_categories_and_planning_read_the_views(ablated):
    from aff.plan.learned import load_point, object_categorizer

    cfg, exp = ablated
    df = read_inputs(exp.features, cfg.inputs)
    gone = vanished(df)
    effects = pd.read_parquet(exp.effect_categories)["effect_category"].to_numpy()
    assert gone.sum() > 5 and len(set(effects[gone])) == 1  # every vanished effect is (-1, 0, ..., 0)
    states = df[columns("init")].to_numpy()
    learned = pd.read_parquet(exp.point(4, 3).categories)["object_category"].to_numpy()
    assert (object_categorizer(exp, 4, 3, "pca", "shape")(states) == learned).all()
    models = load_point(exp, 4, 3, "pca", cfg.inputs, ACTIONS).one_step()
    assert (models.network_model.base.categorize(states) == learned).all()  # the paper's model, memoized
    gone_category = effects[gone][0]
    proba, children = models.svm_model.branches(states[:3])
    assert proba.shape == (3, 4, effects.max() + 1) and children.shape == (3, 4, effects.max() + 1, states.shape[1])
    # the vanished category's prototype zeroes nothing but the visibility: 1 - 1 = 0 from a visible start
    np.testing.assert_array_equal(children[:, :, gone_category, 1:], np.broadcast_to(states[:3, None, 1:], (3, 4, states.shape[1] - 1)))
    with pytest.raises(ConfigError, match="inputs.object_set"):
        load_point(exp, 4, 3, "pca", OmegaConf.merge(cfg.inputs, {"object_set": "all"}), ACTIONS)



def test_more_neighbours_than_an_action_has_train_rows_name_the_key(ablated):
    from aff.plan.learned import load_point

    cfg, exp = ablated
    plan = OmegaConf.merge(cfg.plan, {"neighbours": 10**6})
    with pytest.raises(ConfigError, match=r"config key 'plan.neighbours' = 1000000: expected at most \d+, the train "
                                          r"interactions of the action with the fewest"):
        load_point(exp, 4, 3, "pca", cfg.inputs, ACTIONS).one_step("local", plan)


@pytest.fixture(scope="module")
def without_push_forward(tmp_path_factory):
    """A point learned on data of a robot that cannot push forward (sim.actions without it)."""
    features = synth.synthetic_features(400, seed=3)
    return _learned_point(tmp_path_factory.mktemp("actions"), [],
                          features[features["action"] != "push_forward"].reset_index(drop=True))


def test_the_planners_models_act_only_as_the_robot_can(without_push_forward):
    """Before, they planned with all four actions: push_forward, never performed, had the network's
    prior, and the neighbours' models failed on its zero train rows."""
    from aff.learn.bayesnet import effect_table
    from aff.plan.learned import load_point

    cfg, exp = without_push_forward
    robot = ("push_left", "push_right", "lift")
    plan = OmegaConf.merge(cfg.plan, {"neighbours": 5, "particles": 2})
    point = load_point(exp, 4, 3, "pca", cfg.inputs, robot)
    states = point.starts()[:3]
    for model in ("paper", "local", "boosted"):
        models = point.one_step(model, plan)
        for one_step in (models.network_model, models.svm_model):
            assert one_step.actions == robot
            proba, children = one_step.given(states[0], states[0]).branches(states)
            assert proba.shape[:2] == (3, 3) and children.shape[:2] == (3, 3)
    table = load_point(exp, 4, 3, "pca", cfg.inputs, robot).one_step().network_model.base.table
    np.testing.assert_array_equal(table, effect_table(point.network, 4, 4)[:, [0, 1, 3]])  # the network's lift is state 3
    with pytest.raises(ValueError, match=r"train interactions of actions outside sim.actions \['push_left', 'lift'\]"):
        load_point(exp, 4, 3, "pca", cfg.inputs, ("push_left", "lift")).one_step()


ABLATIONS = {
    "pca": {"cluster.space": "pca"}, "raw": {"cluster.space": "raw"}, "standardized": {"cluster.standardize": True},
    "shape": {"inputs.object_set": "shape"}, "no_position": {"inputs.object_set": "no_position"},
    "no_shape": {"inputs.vanished_effect": "no_shape"}, "visibility_only": {"inputs.vanished_effect": "visibility_only"},
    "mle": {"bn.estimator": "mle"},
}


def _flat(data: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in data.items():
        out.update(_flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {prefix + k: v})
    return out


def test_each_ablation_composes_validates_and_changes_its_keys():
    names = sorted(p.stem for p in (Path(aff.config.__file__).parents[2] / "conf" / "ablation").glob("*.yaml"))
    assert names == sorted(ABLATIONS)
    base = _flat(aff.config.to_container(aff.config.validate(compose("smoke"))))
    for name, changed in ABLATIONS.items():
        cfg = _flat(aff.config.to_container(aff.config.validate(compose("smoke", [f"ablation={name}"]))))
        assert {k: v for k, v in cfg.items() if base.get(k) != v} == changed, name
