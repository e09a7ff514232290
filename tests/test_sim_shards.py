"""Shards: schema, metadata, ids, balanced plan, determinism in (seed, shard, config)."""

import numpy as np
import pyarrow.parquet as pq
import pytest

from aff.config import compose, stage_hash
from aff.data.range_codec import decode_many
from aff.data.shards import META_CONFIG_HASH, SHARD_SCHEMA, read_shard
from aff.sim.dataset import shard_plan, simulate_shard

N = 4


def _cfg(*overrides):
    return compose("smoke", [f"sim.interactions_per_shard={N}", *overrides])


@pytest.fixture(scope="module")
def shard_paths(tmp_path_factory):
    root = tmp_path_factory.mktemp("shards")
    a = simulate_shard(_cfg(), 1, root / "a")
    b = simulate_shard(_cfg(), 1, root / "b")
    c = simulate_shard(_cfg("seed=5"), 1, root / "c")
    d = simulate_shard(_cfg("sim.n_shards=7"), 1, root / "d")  # shard 1 of a larger data set
    return a, b, c, d


@pytest.mark.slow  # simulates shards in PyBullet
def test_schema_metadata_and_ids(shard_paths):
    table, camera = read_shard(shard_paths[0])
    assert table.schema.remove_metadata().equals(SHARD_SCHEMA)
    assert table.column("interaction_id").to_pylist() == [N + i for i in range(N)]
    assert set(table.column("shard").to_pylist()) == {1}
    assert (camera.width, camera.height) == (176, 144)
    meta = pq.read_schema(shard_paths[0]).metadata
    assert meta[META_CONFIG_HASH].decode() == stage_hash(_cfg(), "simulate")
    ranges = decode_many(table.column("range_before").to_pylist(), camera)
    assert ranges.shape == (N, 144, 176)
    assert 0.5 < np.isfinite(ranges).mean() < 1.0        # table and object seen, background not


@pytest.mark.slow  # simulates shards in PyBullet
def test_same_seed_identical_rows(shard_paths):
    a, _ = read_shard(shard_paths[0])
    b, _ = read_shard(shard_paths[1])
    assert a.equals(b)


@pytest.mark.slow  # simulates shards in PyBullet
def test_other_seed_different_rows(shard_paths):
    a, _ = read_shard(shard_paths[0])
    c, _ = read_shard(shard_paths[2])
    assert a.column("pose_before").to_pylist() != c.column("pose_before").to_pylist()
    assert a.column("range_before").to_pylist() != c.column("range_before").to_pylist()


@pytest.mark.slow  # simulates shards in PyBullet
def test_a_shard_is_the_same_bytes_whatever_the_number_of_shards(shard_paths):
    assert shard_paths[3].read_bytes() == shard_paths[0].read_bytes()


def test_config_hash_ignores_the_shard_index_and_the_number_of_shards():
    assert stage_hash(_cfg("sim.shard=0"), "simulate") == stage_hash(_cfg("sim.shard=1"), "simulate")
    assert stage_hash(_cfg("sim.n_shards=7"), "simulate") == stage_hash(_cfg(), "simulate")
    assert stage_hash(_cfg("sim.n_shards=7"), "gather_features") != stage_hash(_cfg(), "gather_features")
    assert stage_hash(_cfg(), "simulate") != stage_hash(_cfg("sim.actions_params.push_distance=0.2"), "simulate")


def test_plan_is_balanced_and_seeded():
    actions = ["push_left", "push_right", "push_forward", "lift"]
    objects = ["ball_small", "box_large", "pitcher"]
    acts, objs = shard_plan(0, 3, 12, actions, objects)
    assert sorted(acts) == sorted(actions * 3) and sorted(objs) == sorted(objects * 4)
    assert shard_plan(0, 3, 12, actions, objects) == (acts, objs)
    assert shard_plan(0, 4, 12, actions, objects) != (acts, objs)


def test_a_negative_shard_is_refused(tmp_path):
    with pytest.raises(ValueError, match="shard -1: expected an index >= 0"):
        simulate_shard(_cfg(), -1, tmp_path)
    assert not any(tmp_path.iterdir())
