"""The perception config group: defaults valid, every bad key named."""

import pytest
from omegaconf import OmegaConf

from aff.config import ConfigError, compose
from aff.perception.config import validate
from aff.perception.params import PerceptionParams


@pytest.fixture(scope="module")
def cfg():
    return compose("smoke")


def test_defaults_are_valid_and_build_the_params(cfg):
    validate(cfg)
    params = PerceptionParams.from_config(cfg.perception)
    assert params.n_bins == 18 and params.median_size == 5 and params.edge_width == 2
    assert params.workspace.lower[2] == cfg.perception.table_margin


@pytest.mark.parametrize("key, value", [
    ("perception.median_size", 4), ("perception.gaussian_size", 0), ("perception.n_bins", 0),
    ("perception.normal_neighbor", 0), ("perception.edge_width", -1), ("perception.test_fraction", 1.0),
    ("perception.test_fraction", "a tenth"), ("perception.gaussian_sigma", 0.0), ("perception.min_pixels", 0),
    ("perception.workspace.x_max", -0.7), ("perception.workspace.z_max", 0.0), ("perception.table_margin", -0.01),
    ("perception.batch_size", 0),
])
def test_bad_value_is_named(cfg, key, value):
    bad = cfg.copy()
    OmegaConf.update(bad, key, value, force_add=True)
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        validate(bad)


def test_unknown_and_missing_keys_are_named(cfg):
    bad = cfg.copy()
    OmegaConf.set_struct(bad, False)
    bad.perception.n_bin = 18
    with pytest.raises(ConfigError, match=r"perception\.n_bin"):
        validate(bad)
    bad = cfg.copy()
    OmegaConf.set_struct(bad, False)
    del bad.perception["median_size"]
    with pytest.raises(ConfigError, match=r"perception\.median_size"):
        validate(bad)


def test_params_defaults_are_the_config_defaults(cfg):
    # tests and the benchmark use PerceptionParams() directly: it must not drift from conf/
    assert PerceptionParams.from_config(cfg.perception) == PerceptionParams()
