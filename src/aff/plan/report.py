"""Planning tables: closed-loop success per goal and policy, the report section, MLflow."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from aff.markdown import table
from aff.paths import ExperimentPaths, point_name
from aff.plan.closed_loop import POLICIES


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a success rate (sane at 0 and n successes)."""
    if n == 0:
        return float("nan"), float("nan")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)  # clipped: rounding can step past 0 or 1


def closed_loop_summary(episodes: pd.DataFrame) -> pd.DataFrame:
    """Success rate per goal and policy (rows in goal order, then POLICIES order)."""
    rows = []
    for goal in dict.fromkeys(episodes["goal"]):
        for policy in POLICIES:
            e = episodes[(episodes["goal"] == goal) & (episodes["policy"] == policy)]
            attempted = e[e["outcome"] != "unseen"]
            n, k = len(attempted), int(attempted["success"].sum())
            low, high = wilson_interval(k, n)
            rows.append(dict(goal=goal, policy=policy, episodes=n, successes=k,
                             success_rate=k / n if n else np.nan, ci_low=low, ci_high=high,
                             pose_success_rate=float(attempted["pose_success"].mean()) if n else np.nan,
                             no_plan_rate=float((attempted["outcome"] == "no_plan").mean()) if n else np.nan,
                             mean_steps=float(attempted["steps"].mean()) if n else np.nan,
                             predicted_success=float(attempted["predicted_success"].mean()) if n else np.nan))
    return pd.DataFrame(rows)


def markdown(search: pd.DataFrame, summary: pd.DataFrame, cfg) -> str:
    plan = cfg.plan
    return "\n".join([
        "## Planning with the learned affordances",
        "",
        f"Sweep point object_k = {plan.object_k}, bottleneck = {plan.bottleneck}; plans of at most "
        f"{plan.depth} actions; goals relative to the object's first perceived state (distance "
        f"{plan.distance_m:g} m, lift {plan.lift_m:g} m). The state is the 43-d feature vector and an "
        "(action, effect category) branch adds the category's mean train-split effect, as in [29]; "
        "best-first search on -log p(e | o, a) returns the most probable plan, expanding only "
        "branches with p > threshold.",
        "",
        "### Search on test-split start states (predicted, no simulation)",
        "",
        "`nodes_expanded` against `exhaustive_nodes` (every branch of the tree of the same depth); "
        "`predicted_success` is the network's open-loop probability that the plan reaches the goal "
        "(0 when no plan is found); `svm` is the deterministic effect predictor of [29] as the one-step model.",
        "",
        table(search, digits=3),
        "",
        f"### Closed loop in the simulator ({plan.episodes} fresh scenes per goal, threshold "
        f"{plan.threshold:g}, {'re-planning after every action' if plan.replan else 'open-loop plans'})",
        "",
        "Success judged on the perceived features after each action; 95% Wilson intervals. "
        "`pose_success_rate`: the same goals judged on the simulator's ground-truth poses (a check on perception). "
        "`predicted_success` is the network's open-loop success probability of the first plan.",
        "",
        table(summary, digits=3),
        "",
    ])


def log_to_mlflow(cfg, exp: ExperimentPaths, search: pd.DataFrame, summary: pd.DataFrame) -> str:
    """One MLflow run ``planning/object_k~K/bottleneck~B`` of the plan stage's variant in the
    experiment's store (``<variant>/planning/...`` for a variant; a rerun replaces only that
    variant's); returns its id."""
    from aff import track

    plan = cfg.plan
    metrics = {f"success.{r.goal.split()[0]}.{r.policy}": r.success_rate for r in summary.itertuples()}
    thresholded = search[search["search"] == "network"]
    metrics.update({f"node_fraction.{r.goal.split()[0]}.t{r.threshold:g}": r.node_fraction
                    for r in thresholded.itertuples()})
    uri, artifacts = track.configured_store(cfg.tracking)
    return track.log_point(
        cfg.exp_name, f"planning/{point_name(plan.object_k, plan.bottleneck)}",
        track.run_params(cfg, exp, "plan"), metrics,
        {"planning_search": search, "planning_closed_loop": summary},
        [(path, "planning") for path in exp.planning_files],
        uri=uri, artifact_location=artifacts, role="planning", variant=exp.variant("plan"))
