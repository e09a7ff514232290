"""Checks of the ``plan`` config group (imports nothing heavy: the Snakefile calls it)."""

from __future__ import annotations

from omegaconf import DictConfig, ListConfig, OmegaConf

from aff.config import require, require_int, require_number

# Goal regions the planner knows (aff.plan.goals builds them); kept here so that the
# Snakefile can check a config without importing numpy-heavy modules.
GOAL_KINDS = ("left", "right", "farther", "lifted", "gone")


def validate(cfg: DictConfig) -> None:
    require(isinstance(cfg.get("plan"), DictConfig), "plan", cfg.get("plan"), "a config group (mapping)")
    require_int(cfg, "plan.object_k", minimum=2)
    require_int(cfg, "plan.bottleneck", minimum=1)
    goals = OmegaConf.select(cfg, "plan.goals")
    require(isinstance(goals, ListConfig) and len(goals) > 0, "plan.goals", goals,
            f"a non-empty list of goals from {list(GOAL_KINDS)}")
    for i, goal in enumerate(goals):
        require(goal in GOAL_KINDS, f"plan.goals[{i}]", goal, f"one of {list(GOAL_KINDS)}")
    require(len(set(goals)) == len(goals), "plan.goals", list(goals), "each goal at most once")
    require_number(cfg, "plan.distance_m", low=0.0, low_open=True)
    require_number(cfg, "plan.lift_m", low=0.0, low_open=True)
    require_number(cfg, "plan.visible_min", low=0.0, high=1.0, low_open=True)
    require_int(cfg, "plan.depth", minimum=1)
    require_number(cfg, "plan.threshold", low=0.0, high=1.0)
    thresholds = OmegaConf.select(cfg, "plan.thresholds")
    require(isinstance(thresholds, ListConfig) and len(thresholds) > 0, "plan.thresholds", thresholds,
            "a non-empty list of numbers in [0, 1]")
    for i in range(len(thresholds)):
        require_number(cfg, f"plan.thresholds[{i}]", low=0.0, high=1.0)
    require_int(cfg, "plan.search_states", minimum=1)
    require_int(cfg, "plan.episodes", minimum=1)
    replan = OmegaConf.select(cfg, "plan.replan")
    require(isinstance(replan, bool), "plan.replan", replan, "true or false")
