"""Checks of the ``sim`` config group (no heavy imports: read at Snakemake parse time)."""

from __future__ import annotations

from omegaconf import DictConfig, ListConfig, OmegaConf

from aff.config import require, require_choice, require_int, require_number
from aff.data.camera_model import MODELS
from aff.data.shards import ACTIONS, OBJECT_TYPES

_KEYS = {
    "sim": {"n_shards", "interactions_per_shard", "shard", "objects", "actions", "physics", "table",
            "robot", "workspace", "actions_params", "settle", "camera", "compression_level"},
    "sim.physics": {"time_step", "solver_iterations", "steps_per_control", "gravity"},
    "sim.table": {"x_min", "x_max", "y_min", "y_max", "thickness", "lateral_friction"},
    "sim.robot": {"base_x", "base_y", "retract_joints", "max_joint_force", "finger_force"},
    "sim.workspace": {"x_min", "x_max", "y_min", "y_max", "cylinder_lying_probability"},
    "sim.actions_params": {"hand_speed", "push_distance", "approach_gap", "push_height_max",
                           "lift_height", "grasp_height_max", "grasp_depth", "grasp_close_time",
                           "retract_back"},
    "sim.settle": {"max_time", "linear_velocity_tol", "angular_velocity_tol", "still_steps",
                   "spawn_steps", "fallen_z"},
    "sim.camera": {"model", "width", "height", "angular_resolution_deg", "position", "target",
                   "near", "far", "noise_variance_cm2"},
}


def validate(cfg: DictConfig) -> None:
    """Raise ConfigError naming the first bad ``sim.*`` key."""
    for section, keys in _KEYS.items():
        node = OmegaConf.select(cfg, section)
        require(isinstance(node, DictConfig), section, node, "a mapping")
        present = set(node.keys())
        for key in sorted(present - keys):
            require(False, f"{section}.{key}", node[key], f"no such key; known keys: {sorted(keys)}")
        for key in sorted(keys - present):
            require(False, f"{section}.{key}", None, "a value (key missing)")

    n_shards = require_int(cfg, "sim.n_shards", minimum=1)
    require_int(cfg, "sim.interactions_per_shard", minimum=1)
    shard = OmegaConf.select(cfg, "sim.shard")
    if shard is not None:
        require_int(cfg, "sim.shard", minimum=0)
        require(shard < n_shards, "sim.shard", shard, f"null or an integer below sim.n_shards = {n_shards}")
    _require_names(cfg, "sim.objects", OBJECT_TYPES)
    _require_names(cfg, "sim.actions", ACTIONS)
    require_int(cfg, "sim.compression_level", minimum=1)
    require(cfg.sim.compression_level <= 22, "sim.compression_level", cfg.sim.compression_level,
            "a zstd level in 1..22")

    require_number(cfg, "sim.physics.time_step", 0, 0.02, low_open=True)
    require_int(cfg, "sim.physics.solver_iterations", minimum=1)
    require_int(cfg, "sim.physics.steps_per_control", minimum=1)
    require_number(cfg, "sim.physics.gravity", 0)

    t = "sim.table"
    x_min = require_number(cfg, f"{t}.x_min")
    require_number(cfg, f"{t}.x_max", x_min, low_open=True)
    y_min = require_number(cfg, f"{t}.y_min")
    require_number(cfg, f"{t}.y_max", y_min, low_open=True)
    require_number(cfg, f"{t}.thickness", 0, low_open=True)
    require_number(cfg, f"{t}.lateral_friction", 0)

    r = "sim.robot"
    require_number(cfg, f"{r}.base_x")
    require_number(cfg, f"{r}.base_y")
    _require_vector(cfg, f"{r}.retract_joints", 7)
    require_number(cfg, f"{r}.max_joint_force", 0, low_open=True)
    require_number(cfg, f"{r}.finger_force", 0, low_open=True)

    w = "sim.workspace"
    wx = require_number(cfg, f"{w}.x_min", cfg.sim.table.x_min)
    require_number(cfg, f"{w}.x_max", wx, cfg.sim.table.x_max)
    wy = require_number(cfg, f"{w}.y_min", cfg.sim.table.y_min)
    require_number(cfg, f"{w}.y_max", wy, cfg.sim.table.y_max)
    require_number(cfg, f"{w}.cylinder_lying_probability", 0, 1)

    a = "sim.actions_params"
    for key in ("hand_speed", "push_distance", "lift_height", "grasp_height_max", "grasp_depth",
                "push_height_max", "grasp_close_time"):
        require_number(cfg, f"{a}.{key}", 0, low_open=True)
    for key in ("approach_gap", "retract_back"):
        require_number(cfg, f"{a}.{key}", 0)

    s = "sim.settle"
    require_number(cfg, f"{s}.max_time", 0, low_open=True)
    require_number(cfg, f"{s}.linear_velocity_tol", 0, low_open=True)
    require_number(cfg, f"{s}.angular_velocity_tol", 0, low_open=True)
    require_int(cfg, f"{s}.still_steps", minimum=1)
    require_int(cfg, f"{s}.spawn_steps", minimum=0)
    require_number(cfg, f"{s}.fallen_z", high=0)

    c = "sim.camera"
    require_choice(cfg, f"{c}.model", MODELS)
    require_int(cfg, f"{c}.width", minimum=1)
    require_int(cfg, f"{c}.height", minimum=1)
    require_number(cfg, f"{c}.angular_resolution_deg", 0, 10, low_open=True)
    position = _require_vector(cfg, f"{c}.position", 3)
    target = _require_vector(cfg, f"{c}.target", 3)
    require(position != target, f"{c}.target", target, "a point different from sim.camera.position")
    require(position[:2] != target[:2], f"{c}.target", target,
            "a point not straight below or above the camera (the image's up would be undefined)")
    near = require_number(cfg, f"{c}.near", 0, low_open=True)
    require_number(cfg, f"{c}.far", near, low_open=True)
    require_number(cfg, f"{c}.noise_variance_cm2", 0)


def _require_names(cfg: DictConfig, key: str, allowed: tuple[str, ...]) -> None:
    value = OmegaConf.select(cfg, key)
    expected = f"a non-empty list of distinct names from {list(allowed)}"
    require(isinstance(value, ListConfig) and len(value) > 0, key, value, expected)
    for name in value:
        require(name in allowed, key, name, expected)
    require(len(set(value)) == len(value), key, list(value), expected)


def _require_vector(cfg: DictConfig, key: str, n: int) -> list[float]:
    value = OmegaConf.select(cfg, key)
    expected = f"a list of {n} numbers"
    ok = isinstance(value, ListConfig) and len(value) == n and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    require(ok, key, value, expected)
    return [float(v) for v in value]
