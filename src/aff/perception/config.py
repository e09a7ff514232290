"""Checks of the ``perception`` config group (imported by the Snakefile at parse time:
nothing heavy here)."""

from __future__ import annotations

from omegaconf import DictConfig

from aff.config import require, require_int, require_number

KEYS = {"table_margin", "workspace", "edge_width", "median_size", "gaussian_size", "gaussian_sigma",
        "normal_neighbor", "n_bins", "min_pixels", "test_fraction", "batch_size"}
WORKSPACE_KEYS = {"x_min", "x_max", "y_min", "y_max", "z_max"}


def validate(cfg: DictConfig) -> None:
    """Raise ConfigError naming the first ``perception.*`` key that is missing or out of range."""
    section = cfg.get("perception")
    require(isinstance(section, DictConfig), "perception", section, "a config group (mapping)")
    _known(section, KEYS, "perception")
    require_number(cfg, "perception.table_margin", low=0.0)
    ws = section.get("workspace")
    require(isinstance(ws, DictConfig), "perception.workspace", ws, f"a mapping with keys {sorted(WORKSPACE_KEYS)}")
    _known(ws, WORKSPACE_KEYS, "perception.workspace")
    for axis in ("x", "y"):
        lo = require_number(cfg, f"perception.workspace.{axis}_min")
        require_number(cfg, f"perception.workspace.{axis}_max", low=lo, low_open=True)
    require_number(cfg, "perception.workspace.z_max", low=float(section.table_margin), low_open=True)
    require_int(cfg, "perception.edge_width", minimum=0)
    for key in ("median_size", "gaussian_size"):
        size = require_int(cfg, f"perception.{key}", minimum=1)
        require(size % 2 == 1, f"perception.{key}", size, "an odd integer >= 1 (window side, 1 = off)")
    require_number(cfg, "perception.gaussian_sigma", low=0.0, low_open=True)
    require_int(cfg, "perception.normal_neighbor", minimum=1)
    require_int(cfg, "perception.n_bins", minimum=1)
    require_int(cfg, "perception.min_pixels", minimum=1)
    require_number(cfg, "perception.test_fraction", low=0.0, high=1.0)
    require(section.test_fraction < 1.0, "perception.test_fraction", section.test_fraction,
            "a number in [0, 1) (some interactions must be left to train on)")
    require_int(cfg, "perception.batch_size", minimum=1)


def _known(section: DictConfig, keys: set[str], where: str) -> None:
    for key in keys:
        require(key in section, f"{where}.{key}", None, "present")
    for key in section:
        require(key in keys, f"{where}.{key}", section[key], f"no such key (known: {sorted(keys)})")
