"""The planning stage: search statistics on test-split states, then the closed loop.

Writes to ``results/<exp>/planning/`` (``aff.paths.ExperimentPaths.planning_dir``):

- ``search.csv``: per goal and model/threshold, over test-split start states (predicted
  only, no simulation): how often a plan is found, nodes expanded against the exhaustive
  search of the same depth, plan length, and the plan's predicted success probability.
- ``episodes.csv``: one row per closed-loop episode and policy.
- ``closed_loop.csv``: success rate per goal and policy.
- ``planning.md``: both summaries as a report section.
"""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
from tqdm import tqdm

from aff.data.atomic import write_text
from aff.data.features import VISIBILITY_FEATURE
from aff.paths import ExperimentPaths
from aff.plan.closed_loop import POLICIES, perceiver, run_episode
from aff.plan.goals import make_goals
from aff.plan.learned import LearnedModels, load_learned
from aff.plan.report import closed_loop_summary, log_to_mlflow, markdown
from aff.plan.search import NoPlanFound, best_first, exhaustive, success_probability

# Second entropy word of the closed-loop scene seeds, SeedSequence([seed, PLAN_STREAM,
# goal, episode]): the simulator's shards use [seed, shard] and [seed, shard, index]
# with shard < sim.n_shards, so planning scenes never repeat a training scene.
PLAN_STREAM = 0x706C616E  # "plan"


def search_statistics(models: LearnedModels, goals, depth: int, thresholds, n_states: int, seed: int) -> pd.DataFrame:
    """Plans from test-split start states, for each goal, model and pruning threshold."""
    df = models.features
    test = df[df["split"] == "test"]
    pool = test if len(test) else df
    rng = np.random.default_rng(np.random.SeedSequence([seed, PLAN_STREAM]))
    cols = [f"init_{n}" for n in models.layout.names]
    starts = pool[cols].to_numpy(dtype=np.float64)[rng.permutation(len(pool))[:n_states]]
    net = models.network_model
    # NaN threshold: no pruning (exhaustive) or none applicable (the SVM's one branch per action)
    searches = [("network", float(t)) for t in thresholds] + [("network exhaustive", np.nan), ("svm", np.nan)]
    vis = models.layout.names.index(VISIBILITY_FEATURE)
    rows = []
    for goal in tqdm(goals, desc="search statistics", file=sys.stderr):
        for start in starts:
            if start[vis] < goal.visible_min:
                continue
            scored: dict[tuple, float] = {}
            for name, threshold in searches:
                try:
                    if name == "network exhaustive":
                        plan = exhaustive(net, goal, start, start, depth)
                    elif name == "svm":
                        plan = best_first(models.svm_model, goal, start, start, depth, 0.0)
                    else:
                        plan = best_first(net, goal, start, start, depth, threshold)
                except NoPlanFound as err:
                    rows.append(dict(goal=str(goal), search=name, threshold=threshold, found=False,
                                     expanded=err.expanded, length=np.nan, plan_probability=np.nan,
                                     predicted_success=0.0))
                    continue
                if plan.actions not in scored:
                    # every plan, the SVM's too, is scored by the network's open-loop success probability
                    scored[plan.actions] = success_probability(net, goal, start, start, plan.actions)
                rows.append(dict(goal=str(goal), search=name, threshold=threshold, found=True,
                                 expanded=plan.expanded, length=len(plan), plan_probability=plan.probability,
                                 predicted_success=scored[plan.actions]))
    per_state = pd.DataFrame(rows)
    summary = (per_state.groupby(["goal", "search", "threshold"], sort=False, dropna=False)
               .agg(states=("found", "size"), plan_found=("found", "mean"), nodes_expanded=("expanded", "mean"),
                    plan_length=("length", "mean"), plan_probability=("plan_probability", "mean"),
                    predicted_success=("predicted_success", "mean"))
               .reset_index())
    exhaustive_nodes = summary[summary["search"] == "network exhaustive"].set_index("goal")["nodes_expanded"]
    summary["exhaustive_nodes"] = summary["goal"].map(exhaustive_nodes)
    summary["node_fraction"] = summary["nodes_expanded"] / summary["exhaustive_nodes"]
    return summary


def closed_loop(models: LearnedModels, goals, cfg) -> pd.DataFrame:
    """``cfg.plan.episodes`` fresh scenes per goal, each run by every policy."""
    from aff.perception.object_features import ObjectFeaturizer
    from aff.perception.params import PerceptionParams
    from aff.sim.world import Scene

    plan, sim = cfg.plan, cfg.sim
    scene = Scene(sim)
    featurize = ObjectFeaturizer(scene.camera.model, PerceptionParams.from_config(cfg.perception))
    actions = models.network_model.actions
    policy_models = {"network": models.network_model, "svm": models.svm_model, "random": None}
    rows = []
    try:
        total = len(goals) * plan.episodes * len(POLICIES)
        with tqdm(total=total, desc="closed loop", file=sys.stderr) as progress:
            for g, goal in enumerate(goals):
                for episode in range(plan.episodes):
                    entropy = [int(cfg.seed), PLAN_STREAM, g, episode]
                    object_type = list(sim.objects)[
                        int(np.random.default_rng(np.random.SeedSequence(entropy)).integers(len(sim.objects)))]
                    for policy in POLICIES:
                        # same scene, noise and placement for every policy
                        scene_rng = np.random.default_rng(np.random.SeedSequence([*entropy, 1]))
                        action_rng = np.random.default_rng(np.random.SeedSequence([*entropy, 2]))
                        scene.reset(object_type, scene_rng)
                        start_pose = scene.object_pose()
                        result = run_episode(scene, perceiver(scene, featurize, scene_rng), goal, policy, policy_models[policy],
                                             models.network_model, plan.depth, plan.threshold, plan.replan,
                                             actions, action_rng)
                        rows.append(dict(goal=str(goal), episode=episode, object_type=object_type, policy=policy,
                                         success=result.success, outcome=result.outcome,
                                         pose_success=goal.reached_by_pose(start_pose, result.final_pose),
                                         steps=len(result.actions), actions=" ".join(result.actions),
                                         replans=result.replans, plan_probability=result.plan_probability,
                                         predicted_success=result.predicted_success,
                                         start_pose=list(start_pose), final_pose=list(result.final_pose)))
                        progress.update()
    finally:
        scene.close()
    return pd.DataFrame(rows)


def run_planning(cfg, exp: ExperimentPaths) -> None:
    """The whole stage for the validated config ``cfg``; outputs in ``exp.planning_dir``, then
    MLflow (when ``tracking.enabled``)."""
    plan = cfg.plan
    models = load_learned(exp, plan.object_k, plan.bottleneck, cfg.cluster.space, cfg.inputs)
    goals = make_goals(plan.goals, plan.distance_m, plan.lift_m, models.layout, plan.visible_min)
    search = search_statistics(models, goals, plan.depth, list(plan.thresholds), plan.search_states, int(cfg.seed))
    episodes = closed_loop(models, goals, cfg)
    summary = closed_loop_summary(episodes)
    for table, path in zip((search, episodes, summary), exp.planning_files, strict=True):
        write_text(table.to_csv(index=False), path)
    if cfg.tracking.enabled:
        log_to_mlflow(cfg, exp, search, summary)
    # last: its presence says the stage finished, MLflow run included
    write_text(markdown(search, summary, cfg), exp.planning_report)
