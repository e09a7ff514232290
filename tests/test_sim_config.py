"""aff.sim.config.validate: good configs pass, every kind of bad value names its key."""

import pytest

from aff.config import ConfigError, compose
from aff.sim.config import validate


@pytest.mark.parametrize("experiment", ["paper", "smoke"])
def test_experiments_validate(experiment):
    validate(compose(experiment))


@pytest.mark.parametrize(
    "override, key",
    [
        ("sim.objects=[ball_small,teapot]", "sim.objects"),
        ("sim.actions=[push_left,throw]", "sim.actions"),
        ("sim.actions=[lift,lift]", "sim.actions"),
        ("sim.objects=[]", "sim.objects"),
        ("sim.n_shards=0", "sim.n_shards"),
        ("sim.interactions_per_shard=-3", "sim.interactions_per_shard"),
        ("sim.shard=2", "sim.shard"),            # smoke has 2 shards: 0 and 1
        ("sim.camera.width=0", "sim.camera.width"),
        ("sim.camera.height=1.5", "sim.camera.height"),
        ("sim.camera.noise_variance_cm2=-0.1", "sim.camera.noise_variance_cm2"),
        ("sim.camera.model=fisheye", "sim.camera.model"),
        ("sim.camera.far=0.05", "sim.camera.far"),
        ("sim.camera.position=[0,0]", "sim.camera.position"),
        ("sim.physics.time_step=0", "sim.physics.time_step"),
        ("sim.workspace.x_max=5.0", "sim.workspace.x_max"),
        ("sim.robot.retract_joints=[0,0,0]", "sim.robot.retract_joints"),
        ("sim.compression_level=30", "sim.compression_level"),
        ("+sim.camera.fov=40", "sim.camera.fov"),
    ],
)
def test_bad_values_name_their_key(override, key):
    cfg = compose("smoke", [override])
    with pytest.raises(ConfigError) as err:
        validate(cfg)
    assert err.value.key == key


def test_shard_index_within_range_is_fine():
    validate(compose("smoke", ["sim.shard=1"]))
