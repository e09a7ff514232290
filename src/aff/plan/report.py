"""Planning tables: closed-loop success per goal, object type and policy against the oracle, the
report section, MLflow."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from aff.markdown import table
from aff.paths import ExperimentPaths, point_name
from aff.plan.scenes import ALL_OBJECTS


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a success rate (sane at 0 and n successes)."""
    if n == 0:
        return float("nan"), float("nan")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)  # clipped: rounding can step past 0 or 1


class UpperBoundViolated(RuntimeError):
    """A policy reached a goal in a scene where the oracle found no sequence: the replay is not exact."""


def check_upper_bound(episodes: pd.DataFrame) -> None:
    """Every scene a policy succeeds in is achievable: its episode is one of the oracle's branches."""
    oracle = episodes[episodes["policy"] == "oracle"].set_index(["goal", "episode"])["success"]
    won = episodes[(episodes["policy"] != "oracle") & episodes["success"]]
    beyond = won[~oracle.reindex(pd.MultiIndex.from_frame(won[["goal", "episode"]])).to_numpy(dtype=bool)]
    if len(beyond):
        raise UpperBoundViolated(
            f"{len(beyond)} episodes reached their goal where the oracle found no sequence, e.g. "
            f"{beyond.iloc[0][['goal', 'episode', 'policy', 'actions']].to_dict()}: the oracle's replay "
            "from snapshots is not exact; expected every policy's success within the oracle's")


def closed_loop_summary(episodes: pd.DataFrame) -> pd.DataFrame:
    """Success per goal, object type (``all`` first, then each type) and policy (in the order
    of ``episodes``, the oracle last), over the scenes whose object was seen at the start.

    ``achievable`` is the oracle's success rate on the same scenes and ``share_of_achievable``
    the policy's success over it (NaN where nothing is achievable). ``mean_steps`` counts the
    actions executed per episode; the oracle's is over the scenes it solves, since in the others
    no sequence succeeds and it executes none (a 0 there would read as a shorter plan).
    """
    check_upper_bound(episodes)
    policies = [*(p for p in dict.fromkeys(episodes["policy"]) if p != "oracle"), "oracle"]
    rows = []
    for goal in dict.fromkeys(episodes["goal"]):
        g = episodes[(episodes["goal"] == goal) & (episodes["outcome"] != "unseen")]
        for object_type in [ALL_OBJECTS, *sorted(set(g["object_type"]))]:
            scenes = g if object_type == ALL_OBJECTS else g[g["object_type"] == object_type]
            oracle = scenes[scenes["policy"] == "oracle"]
            achievable = float(oracle["success"].mean()) if len(oracle) else np.nan
            for policy in policies:
                e = scenes[scenes["policy"] == policy]
                n, k = len(e), int(e["success"].sum())
                stepped = e[e["success"].astype(bool)] if policy == "oracle" else e
                low, high = wilson_interval(k, n)
                rate = k / n if n else np.nan
                rows.append(dict(goal=goal, object_type=object_type, policy=policy, episodes=n, successes=k,
                                 success_rate=rate, ci_low=low, ci_high=high, achievable=achievable,
                                 share_of_achievable=rate / achievable if achievable > 0 else np.nan,
                                 pose_success_rate=float(e["pose_success"].mean()) if n else np.nan,
                                 no_plan_rate=float((e["outcome"] == "no_plan").mean()) if n else np.nan,
                                 mean_steps=float(stepped["steps"].mean()) if len(stepped) else np.nan,
                                 predicted_success=float(e["predicted_success"].mean()) if n else np.nan))
    return pd.DataFrame(rows)


def markdown(search: pd.DataFrame, summary: pd.DataFrame, cfg) -> str:
    plan = cfg.plan
    overall = summary[summary["object_type"] == ALL_OBJECTS]
    by_object = (summary[summary["object_type"] != ALL_OBJECTS]
                 .pivot_table(index=["goal", "object_type"], columns="policy", values="success_rate", sort=False)
                 .reindex(columns=list(dict.fromkeys(summary["policy"]))).reset_index())
    return "\n".join([
        "## Planning with the learned affordances",
        "",
        f"Sweep point object_k = {plan.object_k}, bottleneck = {plan.bottleneck}; plans of at most "
        f"{plan.depth} actions; goals relative to the object's first perceived state (distance "
        f"{plan.distance_m:g} m, lift {plan.lift_m:g} m). The state is the 43-d feature vector; each "
        "(action, effect category) branch has the network's p(e | o, a) and a predicted next state. "
        f"Policy `network/<model>` plans with the network and a one-step model ({', '.join(f'`{m}`' for m in plan.models)}), "
        "`svm/<model>` with the SVM effect predictor of [29] in place of the network:",
        "",
        "- `paper`, as in [29]: a branch adds its effect category's mean train-split effect, the predicted "
        "state is categorised again, and best-first search on -log p returns the most probable branch "
        f"sequence, expanding only branches with p > {plan.threshold:g};",
        "- `conditioned`: a branch adds the mean effect of the (object category, action, effect category) "
        f"where it has at least {plan.min_branch_count} train interactions, the object keeps its category along "
        "the predicted path, an object whose predicted centre lies beyond where objects were seen on the table "
        "(train split) is gone, an object held up after a lift is predicted from where the next action's "
        "release puts it (the state it was lifted from, as the simulator puts it back), and the "
        "plan is the action sequence most likely to reach the goal summed over every branch, the mass reaching "
        f"it at step d weighted {plan.discount:g}^(d - 1);",
        f"- `local`: the conditioned model, but a branch adds the mean effect of the {plan.neighbours} train "
        "interactions of the action whose start states lie nearest the state (standardised features) that ended "
        "in its effect category, and its probability counts them, with the network's p(e | o, a) as a prior "
        f"worth {plan.prior_weight:g} of them (the SVM keeps its own single category);",
        f"- `particles`: the local model, and each of the {plan.particles} nearest of those neighbours is a branch "
        "of its own, to where its own effect takes the state, with an equal share of its effect category's "
        "probability;",
        "- `boosted`: the particles model, but p(e | state, a) of "
        f"{', '.join(f'`{a}`' for a in plan.boosted_actions)} counts gradient-boosted trees' probabilities over the "
        "start state in place of the neighbours (the network's prior as before; the SVM plans as under "
        "`particles`).",
        "",
        f"### Search on test-split start states (predicted, no simulation; model `{plan.models[0]}`)",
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
        "`predicted_success` is the network's open-loop success probability of the first plan. "
        "`mean_steps`: actions executed per episode; the oracle's over the scenes it solves. "
        "`fixed` repeats the action that matches the goal (for `gone`, the push towards the table edge "
        "nearest the object).",
        "",
        f"**The oracle is an upper bound of the simulator, not a policy:** it replays each scene and tries "
        f"every sequence of up to {plan.depth} actions, knowing which one succeeds. `achievable` is its "
        "success rate on the same scenes, and `share_of_achievable` a policy's success rate over it.",
        "",
        table(overall.drop(columns="object_type"), digits=3),
        "",
        "Per object type (success rates; `oracle` = achievable):",
        "",
        table(by_object, digits=2),
        "",
    ])


def log_to_mlflow(cfg, exp: ExperimentPaths, search: pd.DataFrame, summary: pd.DataFrame) -> str:
    """One MLflow run ``planning/object_k~K/bottleneck~B`` of the plan stage's variant in the
    experiment's store (``<variant>/planning/...`` for a variant; a rerun replaces only that
    variant's); returns its id."""
    from aff import track

    plan = cfg.plan
    overall = summary[summary["object_type"] == ALL_OBJECTS]
    metrics = {f"success.{r.goal.split()[0]}.{r.policy}": r.success_rate for r in overall.itertuples()}
    metrics.update({f"share_of_achievable.{r.goal.split()[0]}.{r.policy}": r.share_of_achievable
                    for r in overall.itertuples() if r.policy != "oracle" and np.isfinite(r.share_of_achievable)})
    thresholded = search[search["search"] == "network"]
    metrics.update({f"node_fraction.{r.goal.split()[0]}.t{r.threshold:g}": r.node_fraction
                    for r in thresholded.itertuples()})
    uri, artifacts = track.configured_store(cfg.tracking)
    return track.log_point(
        cfg.exp_name, f"planning/{point_name(plan.object_k, plan.bottleneck)}",
        track.run_params(cfg, exp, "plan"), metrics,
        {"planning_search": search, "planning_closed_loop": summary},
        [(path, "planning") for path in (*exp.planning_files, exp.oracle)],
        uri=uri, artifact_location=artifacts, role="planning", variant=exp.variant("plan"))
