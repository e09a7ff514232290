"""The planning stage: search statistics on test-split states, then the closed loop.

Writes to ``results/<exp>/planning/`` (``aff.paths.ExperimentPaths.planning_dir``):

- ``search.csv``: per goal and search/threshold with the first of ``plan.models``, over
  test-split start states (predicted only, no simulation): how often a plan is found, nodes expanded against the exhaustive
  search of the same depth, plan length, and the plan's predicted success probability.
- ``episodes.csv``: one row per closed-loop episode and policy, with the oracle stage's
  fixed-policy and oracle rows (``oracle.csv``) on the same scenes.
- ``closed_loop.csv``: success rate per goal, object type and policy, against the oracle's.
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
from aff.plan.closed_loop import PLANNERS, PlanningWorld, SharedScene, episode_row, policy_name, run_episode
from aff.plan.goals import make_goals
from aff.plan.learned import LearnedModels, load_plan_point
from aff.plan.report import closed_loop_summary, log_to_mlflow, markdown
from aff.plan.scenes import PLAN_STREAM, episode_scenes
from aff.plan.search import NoPlanFound, PlanningPolicy, best_first, exhaustive, planner, success_probability

# Third entropy word of the search statistics' draw of start states. SeedSequence pads its
# entropy with zeros, so [seed, PLAN_STREAM] alone would be the stream of scene (goal 0,
# episode 0); the closed loop's goal indices are small, so this word is no goal's.
SEARCH_STREAM = 0x73656172  # "sear"


def search_statistics(models: LearnedModels, goals, depth: int, thresholds, n_states: int, seed: int) -> pd.DataFrame:
    """Plans from test-split start states, for each goal and pruning threshold."""
    df = models.features
    test = df[df["split"] == "test"]
    pool = test if len(test) else df
    rng = np.random.default_rng(np.random.SeedSequence([seed, PLAN_STREAM, SEARCH_STREAM]))
    cols = [f"init_{n}" for n in models.layout.names]
    starts = pool[cols].to_numpy(dtype=np.float64)[rng.permutation(len(pool))[:n_states]]
    # NaN threshold: no pruning (exhaustive) or none applicable (the SVM's one branch per action)
    searches = [("network", float(t)) for t in thresholds] + [("network exhaustive", np.nan), ("svm", np.nan)]
    vis = models.layout.names.index(VISIBILITY_FEATURE)
    rows = []
    for start in tqdm(starts, desc="search statistics", file=sys.stderr):
        # every search from one start, for every goal, meets the same nodes: the first exhaustive
        # search, in three batches (one per level), leaves the others only look-ups (the models
        # are memoized per start, aff.plan.model.Memoized)
        net, svm = models.network_model, models.svm_model
        for goal in goals:
            if start[vis] < goal.visible_min:
                continue
            scored: dict[tuple, float] = {}
            found: dict[tuple, dict] = {}
            for name, threshold in sorted(searches, key=lambda s: s[0] != "network exhaustive"):
                try:
                    if name == "network exhaustive":
                        plan = exhaustive(net, goal, start, start, depth)
                    elif name == "svm":
                        plan = best_first(svm, goal, start, start, depth, 0.0)
                    else:
                        plan = best_first(net, goal, start, start, depth, threshold)
                except NoPlanFound as err:
                    found[name, threshold] = dict(goal=str(goal), search=name, threshold=threshold, found=False,
                                                  expanded=err.expanded, length=np.nan, plan_probability=np.nan,
                                                  predicted_success=0.0)
                    continue
                if plan.actions not in scored:
                    # every plan, the SVM's too, is scored by the network's open-loop success probability
                    scored[plan.actions] = success_probability(net, goal, start, start, plan.actions)
                found[name, threshold] = dict(goal=str(goal), search=name, threshold=threshold, found=True,
                                              expanded=plan.expanded, length=len(plan),
                                              plan_probability=plan.probability,
                                              predicted_success=scored[plan.actions])
            rows.extend(found[search] for search in searches)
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


def closed_loop(models: dict[str, LearnedModels], goals, cfg) -> pd.DataFrame:
    """``cfg.plan.episodes`` fresh scenes per goal (``aff.plan.scenes``), each run by the
    planners with every one-step model, then the random policy."""
    plan = cfg.plan
    actions = next(iter(models.values())).network_model.actions
    policies = [(policy_name(kind, name), PlanningPolicy(getattr(m, f"{kind}_model"), m.network_model,
                                                         planner(name, plan.threshold, plan.discount)))
                for name, m in models.items() for kind in PLANNERS] + [("random", None)]
    rows = []
    scenes = episode_scenes(cfg.seed, plan.goals, plan.episodes, cfg.sim.objects)
    with PlanningWorld(cfg) as world, tqdm(total=len(scenes) * len(policies), desc="closed loop",
                                           file=sys.stderr) as progress:
        for spec in scenes:
            goal = goals[spec.goal_index]
            # the same scene, placement and noise for every policy
            with SharedScene(world.scene, *world.start(spec)) as scene:
                start_pose = scene.object_pose()
                for policy, planning in policies:
                    scene.rewind()
                    result = run_episode(scene, scene.perceive, goal, policy, plan.depth, plan.replan, actions,
                                         planning, spec.action_rng())
                    rows.append(episode_row(goal, spec, policy, result, start_pose))
                    progress.update()
    return pd.DataFrame(rows)


def with_oracle(episodes: pd.DataFrame, oracle_csv) -> pd.DataFrame:
    """The closed loop's episodes and the oracle stage's fixed-policy and oracle rows on the same scenes."""
    oracle = pd.read_csv(oracle_csv).fillna({"actions": ""})  # no action: written as an empty field
    scenes = ["goal", "episode", "object_type"]
    ours = set(episodes[scenes].itertuples(index=False, name=None))
    theirs = set(oracle[scenes].itertuples(index=False, name=None))
    if ours != theirs:
        raise ValueError(f"{oracle_csv}: its scenes differ from the closed loop's ({len(theirs - ours)} extra, "
                         f"{len(ours - theirs)} missing); expected the oracle stage of the same plan config")
    return pd.concat([episodes, oracle.drop(columns="simulated")], ignore_index=True)


def run_planning(cfg, exp: ExperimentPaths) -> None:
    """The whole stage for the validated config ``cfg``; outputs in ``exp.planning_dir``, then
    MLflow (when ``tracking.enabled``)."""
    plan = cfg.plan
    point = load_plan_point(exp, cfg)
    models = {name: point.one_step(name, plan) for name in plan.models}
    goals = make_goals(plan.goals, plan.distance_m, plan.lift_m, next(iter(models.values())).layout,
                       plan.visible_min)
    # the paper's claim about pruning, with the first model (the paper's by default)
    search = search_statistics(models[plan.models[0]], goals, plan.depth, list(plan.thresholds), plan.search_states,
                               int(cfg.seed))
    episodes = with_oracle(closed_loop(models, goals, cfg), exp.oracle)
    summary = closed_loop_summary(episodes)
    for table, path in zip((search, episodes, summary), exp.planning_files, strict=True):
        write_text(table.to_csv(index=False), path)
    if cfg.tracking.enabled:
        log_to_mlflow(cfg, exp, search, summary)
    # last: its presence says the stage finished, MLflow run included
    write_text(markdown(search, summary, cfg), exp.planning_report)
