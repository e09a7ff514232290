"""Composing and checking the Hydra configuration.

The Snakefile composes the configuration once (``compose``) and checks it
(``validate``) before any job starts, so a bad key or value fails at ``snakemake -n``.
Each stage's Hydra app calls ``validate`` too, so running a stage by hand gets the same
errors. Every stage package owns the checks of its own config group in
``aff.<stage>.config.validate``; this module only collects them.
"""

from __future__ import annotations

import hashlib
import importlib
import json
from pathlib import Path
from typing import Any, Iterable

from omegaconf import DictConfig, OmegaConf

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"

# config group -> module whose ``validate(cfg)`` checks it
_VALIDATORS = {
    "sim": "aff.sim.config",
    "perception": "aff.perception.config",
    "ae": "aff.learn.config",
    "cluster": "aff.learn.config",
    "bn": "aff.learn.config",
    "svm": "aff.learn.config",
    "eval": "aff.evaluate.config",
    "sweep": "aff.evaluate.config",
    "plan": "aff.plan.config",
    "tracking": "aff.evaluate.config",
}


class ConfigError(ValueError):
    """A configuration value that is missing, unknown or out of range; names the key."""

    def __init__(self, key: str, value: Any, expected: str):
        self.key, self.value, self.expected = key, value, expected
        super().__init__(f"config key {key!r} = {value!r}: expected {expected}")


def require(ok: bool, key: str, value: Any, expected: str) -> None:
    if not ok:
        raise ConfigError(key, value, expected)


def require_int(cfg: DictConfig, key: str, minimum: int | None = None) -> int:
    """The integer at dotted ``key`` (bools are not integers), at least ``minimum``."""
    value = OmegaConf.select(cfg, key)
    expected = "an integer" + (f" >= {minimum}" if minimum is not None else "")
    require(isinstance(value, int) and not isinstance(value, bool), key, value, expected)
    if minimum is not None:
        require(value >= minimum, key, value, expected)
    return value


def require_number(cfg: DictConfig, key: str, low: float | None = None, high: float | None = None,
                   low_open: bool = False) -> float:
    """The number at dotted ``key`` within [low, high] (or (low, high] with ``low_open``)."""
    value = OmegaConf.select(cfg, key)
    bracket = "(" if low_open else "["
    expected = f"a number in {bracket}{'-inf' if low is None else low}, {'inf' if high is None else high}]"
    require(isinstance(value, (int, float)) and not isinstance(value, bool), key, value, expected)
    if low is not None:
        require(value > low if low_open else value >= low, key, value, expected)
    if high is not None:
        require(value <= high, key, value, expected)
    return float(value)


def require_choice(cfg: DictConfig, key: str, choices: Iterable[str]) -> str:
    value = OmegaConf.select(cfg, key)
    choices = tuple(choices)
    require(value in choices, key, value, f"one of {list(choices)}")
    return value


def compose(experiment: str = "paper", overrides: Iterable[str] = ()) -> DictConfig:
    """The resolved configuration for ``experiment`` plus Hydra ``overrides``.

    Unknown keys and malformed overrides raise Hydra's own errors, which name the key.
    """
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = hydra_compose(config_name="config", overrides=[f"experiment={experiment}", *overrides])
    return cfg


def validate(cfg: DictConfig) -> DictConfig:
    """Run every stage's checks on ``cfg``; raise :class:`ConfigError` naming the first bad key."""
    require(isinstance(cfg.get("exp_name"), str) and cfg.exp_name.isidentifier(), "exp_name",
            cfg.get("exp_name"), "a name made of letters, digits and underscores")
    require_int(cfg, "seed", minimum=0)
    for module in dict.fromkeys(_VALIDATORS.values()):  # each module once, in order
        importlib.import_module(module).validate(cfg)
    return cfg


def to_container(cfg: DictConfig) -> dict:
    """Plain resolved dict without Hydra's own node."""
    data = OmegaConf.to_container(cfg, resolve=True)
    data.pop("hydra", None)
    return data


def config_hash(cfg: DictConfig | dict, sections: Iterable[str] | None = None) -> str:
    """Stable short hash of the resolved config (or of some of its sections)."""
    data = to_container(cfg) if isinstance(cfg, DictConfig) else dict(cfg)
    if sections is not None:
        data = {k: data.get(k) for k in sections}
    blob = json.dumps(data, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]
