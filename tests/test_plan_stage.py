"""The oracle and planning stages end to end on a tiny simulated dataset: learn, search,
closed loop against the oracle."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from aff.config import compose
from aff.data.features import columns
from aff.data.shards import ACTIONS
from aff.paths import ExperimentPaths

pytestmark = pytest.mark.slow  # runs PyBullet

N_INTERACTIONS = 84
OBJECTS = ("ball_small", "box_small", "cylinder_small", "box_large")


def _simulated_features(cfg, path):
    """A features file (the contract of aff.data.features) from the simulator and perception."""
    from aff.perception.object_features import ObjectFeaturizer
    from aff.perception.params import PerceptionParams
    from aff.plan.closed_loop import perceiver
    from aff.sim.world import Scene

    scene = Scene(cfg.sim)
    featurize = ObjectFeaturizer(scene.camera.model, PerceptionParams.from_config(cfg.perception))
    init, final, acts, types = [], [], [], []
    try:
        for i in range(N_INTERACTIONS):
            rng = np.random.default_rng(np.random.SeedSequence([99, i]))
            action, object_type = ACTIONS[i % 4], OBJECTS[(i // 4) % len(OBJECTS)]
            scene.reset(object_type, rng)
            perceive = perceiver(scene, featurize, rng)
            init.append(perceive())
            scene.execute(action)
            final.append(perceive())
            acts.append(action)
            types.append(object_type)
    finally:
        scene.close()
    init, final = np.array(init), np.array(final)
    df = pd.DataFrame({"interaction_id": np.arange(N_INTERACTIONS), "action": acts,
                       "split": np.where(np.arange(N_INTERACTIONS) % 7 == 0, "test", "train")})
    for state, values in (("init", init), ("final", final), ("effect", final - init)):
        df = pd.concat([df, pd.DataFrame(values, columns=columns(state))], axis=1)
    df["object_type"] = types
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    df.to_parquet(path)


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    from aff.learn.stages import learn_autoencoder, learn_effects, learn_point, learn_svms
    from aff.plan.oracle import run_oracle
    from aff.plan.stage import run_planning

    root = tmp_path_factory.mktemp("plan_stage")
    cfg = compose("smoke", [f"paths.results={root}", "tracking.enabled=false", "ae.max_epochs=30",
                            "cluster.object_k=4", "plan.object_k=4", "plan.bottleneck=3", "ae.bottleneck=3",
                            "plan.search_states=6", "plan.episodes=2", "plan.depth=2",
                            "plan.goals=[left,gone]", "plan.thresholds=[0.0,0.3]"])
    exp = ExperimentPaths.from_config(cfg)
    _simulated_features(cfg, exp.features)
    learn_effects(exp.features, exp.effects_dir, cfg.cluster, inputs=cfg.inputs)
    learn_autoencoder(exp.features, exp.ae_dir(3), cfg.ae, inputs=cfg.inputs)
    learn_svms(exp.features, exp.effects_dir, exp.svm_dir, cfg.svm, inputs=cfg.inputs)
    learn_point(exp.features, exp.effects_dir, exp.ae_dir(3), exp.point(4, 3).dir, inputs=cfg.inputs, cluster=cfg.cluster,
                bottleneck=3, bn=cfg.bn, svm=cfg.svm, record="")
    run_oracle(cfg, exp)
    run_planning(cfg, exp)
    assert exp.planning_dir == root / "smoke" / "planning"  # the default layout: <paths.results>/<exp_name>/planning
    return cfg, exp.planning_dir


def test_stage_writes_every_table(planned):
    _, out = planned
    assert {p.name for p in out.iterdir()} == {"search.csv", "episodes.csv", "closed_loop.csv", "planning.md",
                                               "oracle.csv"}
    report = (out / "planning.md").read_text()
    assert "## Planning with the learned affordances" in report
    assert "The oracle is an upper bound of the simulator, not a policy" in report


def test_closed_loop_table_has_every_goal_and_policy(planned):
    cfg, out = planned
    summary = pd.read_csv(out / "closed_loop.csv")
    policies = [*(f"{kind}/{m}" for m in cfg.plan.models for kind in ("network", "svm")), "random", "fixed", "oracle"]
    overall = summary[summary["object_type"] == "all"]
    assert list(overall["policy"]) == policies * 2
    assert overall["goal"].str.split().str[0].tolist() == ["left"] * len(policies) + ["gone"] * len(policies)
    for rate in ("success_rate", "pose_success_rate", "achievable"):
        assert ((summary[rate] >= 0) & (summary[rate] <= 1)).all()
    episodes = pd.read_csv(out / "episodes.csv")
    assert len(episodes) == 2 * 2 * len(policies) and (episodes["steps"] <= 2).all()
    # every policy meets the same scenes, and none succeeds where the oracle does not
    assert episodes.groupby(["goal", "episode"])["object_type"].nunique().eq(1).all()
    oracle = episodes[episodes["policy"] == "oracle"].set_index(["goal", "episode"])["success"]
    for row in episodes[episodes["success"]].itertuples():
        assert oracle[(row.goal, row.episode)], row
    # per object type, the rows of each type count that type's scenes
    typed = summary[summary["object_type"] != "all"]
    for (goal, policy), rows in typed.groupby(["goal", "policy"]):
        assert rows["episodes"].sum() == overall.set_index(["goal", "policy"]).loc[(goal, policy), "episodes"]


def test_planner_categorises_states_as_learning_did(planned):
    from aff.learn.inputs import read_features
    from aff.plan.learned import object_categorizer

    cfg, _ = planned
    exp = ExperimentPaths.from_config(cfg)
    df = read_features(exp.features)
    learned = pd.read_parquet(exp.point(4, 3).categories)
    categorize = object_categorizer(exp, 4, 3, "ae")
    states = df[[c for c in df.columns if c.startswith("init_")]].to_numpy()
    assert (categorize(states) == learned["object_category"].to_numpy()).all()


def test_search_at_threshold_zero_matches_exhaustive(planned):
    _, out = planned
    search = pd.read_csv(out / "search.csv")
    for _, rows in search.groupby("goal"):
        zero = rows[(rows["search"] == "network") & (rows["threshold"] == 0.0)].iloc[0]
        full = rows[rows["search"] == "network exhaustive"].iloc[0]
        assert zero["plan_found"] == full["plan_found"]
        assert zero["plan_probability"] == pytest.approx(full["plan_probability"], nan_ok=True)
        assert (rows.loc[rows["search"] == "network", "nodes_expanded"] <= full["nodes_expanded"]).all()
