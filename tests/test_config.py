"""Every experiment composes and passes validation; bad keys and values are named."""

from pathlib import Path

import pytest
from hydra.errors import HydraException
from omegaconf.errors import OmegaConfBaseException

from aff.config import CONF_DIR, ConfigError, compose, config_hash, validate

EXPERIMENTS = sorted(p.stem for p in (CONF_DIR / "experiment").glob("*.yaml"))


def test_there_are_the_paper_and_smoke_experiments():
    assert {"paper", "smoke"} <= set(EXPERIMENTS)


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_every_experiment_composes_and_validates(experiment):
    cfg = validate(compose(experiment))
    assert cfg.exp_name == experiment
    assert cfg.paths.exp_dir == f"results/{experiment}"


def test_paper_experiment_is_the_papers_scale():
    cfg = compose("paper")
    total = cfg.sim.n_shards * cfg.sim.interactions_per_shard
    assert 40_000 <= total <= 44_000


def test_unknown_key_is_named():
    with pytest.raises((HydraException, OmegaConfBaseException), match="no_such_key"):
        compose("smoke", ["sim.no_such_key=3"])


def test_wrong_type_is_named():
    with pytest.raises(ConfigError, match="sim.n_shards"):
        validate(compose("smoke", ["sim.n_shards=many"]))


def test_negative_seed_is_named():
    with pytest.raises(ConfigError, match="seed"):
        validate(compose("smoke", ["seed=-1"]))


def test_config_hash_changes_with_the_sections_it_covers():
    a, b = compose("smoke"), compose("smoke", ["seed=5"])
    assert config_hash(a, ["sim"]) == config_hash(b, ["sim"])
    assert config_hash(a, ["seed", "sim"]) != config_hash(b, ["seed", "sim"])


def test_conf_dir_is_the_projects():
    assert (Path(CONF_DIR) / "config.yaml").is_file()
