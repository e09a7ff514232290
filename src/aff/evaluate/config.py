"""Checks of the ``eval``, ``sweep`` and ``tracking`` config groups.

Imported by the Snakefile at parse time: nothing heavy here (no mlflow, sklearn, torch).
"""

from __future__ import annotations

from omegaconf import DictConfig, ListConfig, OmegaConf

from aff.config import require, require_int, require_number


def _number_list(cfg: DictConfig, key: str, low: float, high: float, high_open: bool = False) -> list[float]:
    """A non-empty list of distinct numbers in [low, high] (or [low, high) with ``high_open``)."""
    value = OmegaConf.select(cfg, key)
    bracket = ")" if high_open else "]"
    expected = f"a non-empty list of distinct numbers in [{low}, {high}{bracket}"
    require(isinstance(value, ListConfig) and len(value) > 0, key, value, expected)
    items = list(value)
    for item in items:
        ok = isinstance(item, (int, float)) and not isinstance(item, bool) and low <= item
        ok = ok and (item < high if high_open else item <= high)
        require(ok, key, items, expected)
    require(len(set(items)) == len(items), key, items, expected)
    return [float(x) for x in items]


def _int_list(cfg: DictConfig, key: str, minimum: int) -> list[int]:
    value = OmegaConf.select(cfg, key)
    expected = f"a non-empty list of distinct integers >= {minimum}"
    require(isinstance(value, ListConfig) and len(value) > 0, key, value, expected)
    items = list(value)
    for item in items:
        require(isinstance(item, int) and not isinstance(item, bool) and item >= minimum, key, items, expected)
    require(len(set(items)) == len(items), key, items, expected)
    return items


def _validate_eval(cfg: DictConfig) -> None:
    _number_list(cfg, "eval.thresholds", 0.0, 1.0, high_open=True)
    _number_list(cfg, "eval.tuple_thresholds", 0.0, 1.0, high_open=True)
    _number_list(cfg, "eval.missing_thresholds", 0.0, 1.0, high_open=True)
    require_int(cfg, "eval.curve_points", minimum=2)
    require_int(cfg, "eval.calibration_bins", minimum=1)
    require_number(cfg, "eval.log_loss_eps", low=0.0, high=0.5, low_open=True)
    require_int(cfg, "eval.max_plot_points", minimum=10)
    views = OmegaConf.select(cfg, "eval.latent_views")
    expected = "a non-empty list of [elevation, azimuth] pairs of numbers (degrees)"
    require(isinstance(views, ListConfig) and len(views) > 0, "eval.latent_views", views, expected)
    for view in views:
        ok = isinstance(view, ListConfig) and len(view) == 2
        ok = ok and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in view)
        require(ok, "eval.latent_views", OmegaConf.to_container(views), expected)


def _validate_sweep(cfg: DictConfig) -> None:
    ks = _int_list(cfg, "sweep.object_k", minimum=2)
    bottlenecks = _int_list(cfg, "sweep.bottleneck", minimum=1)
    ref_k = require_int(cfg, "sweep.reference.object_k", minimum=2)
    ref_b = require_int(cfg, "sweep.reference.bottleneck", minimum=1)
    require(ref_k in ks, "sweep.reference.object_k", ref_k, f"one of sweep.object_k {ks}")
    require(ref_b in bottlenecks, "sweep.reference.bottleneck", ref_b, f"one of sweep.bottleneck {bottlenecks}")


def _validate_tracking(cfg: DictConfig) -> None:
    for key in ("tracking.uri", "tracking.artifact_root"):
        value = OmegaConf.select(cfg, key, default="<missing>")
        require(value is None or (isinstance(value, str) and value != ""), key, value,
                "null or a non-empty string")
    uri = OmegaConf.select(cfg, "tracking.uri")
    # A relative sqlite path or a bare folder would depend on the working directory.
    require(uri is None or "://" in uri, "tracking.uri", uri, "an absolute URI such as sqlite:////abs/path/mlflow.db")
    root = OmegaConf.select(cfg, "tracking.artifact_root")
    require(root is None or root.startswith("/") or "://" in root, "tracking.artifact_root", root,
            "null, an absolute path or a URI")
    enabled = OmegaConf.select(cfg, "tracking.enabled", default="<missing>")
    require(isinstance(enabled, bool), "tracking.enabled", enabled, "true or false")
    host = OmegaConf.select(cfg, "tracking.ui_host", default=None)
    require(isinstance(host, str) and host != "", "tracking.ui_host", host, "a host name or address")
    port = require_int(cfg, "tracking.ui_port", minimum=1)
    require(port <= 65535, "tracking.ui_port", port, "an integer in [1, 65535]")


def validate(cfg: DictConfig) -> DictConfig:
    """Check every key of the ``eval``, ``sweep`` and ``tracking`` groups."""
    _validate_eval(cfg)
    _validate_sweep(cfg)
    _validate_tracking(cfg)
    return cfg
