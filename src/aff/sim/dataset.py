"""Simulating shards of the interaction dataset: ``<shards_dir>/<i>.parquet``.

A shard is a pure function of (seed, shard index, config): the shard's plan (which action
and which object at each step) comes from ``SeedSequence([seed, shard])`` and each
interaction's randomness (placement, camera noise) from ``SeedSequence([seed, shard,
index])``. Actions and objects are balanced within each shard (every action and object
appears equally often up to rounding) and shuffled.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
from tqdm import tqdm

from aff.config import stage_hash
from aff.data.atomic import write_parquet
from aff.data.range_codec import encode
from aff.data.shards import SHARD_SCHEMA, shard_metadata
from aff.sim.world import Scene
from aff.versions import package_versions


@dataclass
class ShardTimings:
    """Wall-clock seconds spent per phase (for benchmarks)."""
    physics: float = 0.0
    camera: float = 0.0
    writing: float = 0.0
    interactions: int = 0


def shard_plan(seed: int, shard: int, n: int, actions: list[str], objects: list[str]) -> tuple[list[str], list[str]]:
    """Balanced, shuffled (action, object) sequences of length ``n`` for one shard."""
    # SeedSequence pads its entropy with zeros, so this is also interaction 0's stream
    # ([seed, shard, 0]): the plan's shuffle and the first placement of a shard draw the same
    # numbers. Left so: another word here would change every shard, and so every table.
    rng = np.random.default_rng(np.random.SeedSequence([seed, shard]))
    plan_actions = [actions[i % len(actions)] for i in range(n)]
    plan_objects = [objects[i % len(objects)] for i in range(n)]
    order_a, order_o = rng.permutation(n), rng.permutation(n)
    return [plan_actions[i] for i in order_a], [plan_objects[i] for i in order_o]


def simulate_shard(cfg, shard: int, shards_dir: str | Path, timings: ShardTimings | None = None) -> Path:
    """Simulate shard ``shard`` of ``cfg`` and write ``<shards_dir>/<shard>.parquet`` atomically."""
    sim = cfg.sim
    if shard < 0:  # any other index: shard i is the same data whatever sim.n_shards (aff.config.SHARD_KEYS)
        raise ValueError(f"shard {shard}: expected an index >= 0")
    timings = timings if timings is not None else ShardTimings()
    n = int(sim.interactions_per_shard)
    seed = int(cfg.seed)
    plan_actions, plan_objects = shard_plan(seed, shard, n, list(sim.actions), list(sim.objects))
    scene = Scene(sim)
    camera = scene.camera.model
    rows: dict[str, list] = {f.name: [] for f in SHARD_SCHEMA}
    try:
        for index in tqdm(range(n), desc=f"shard {shard}", file=sys.stderr, mininterval=2.0):
            rng = np.random.default_rng(np.random.SeedSequence([seed, shard, index]))
            t0 = time.perf_counter()
            scene.reset(plan_objects[index], rng)
            pose_before = scene.object_pose()
            t1 = time.perf_counter()
            before = scene.sense(rng)
            t2 = time.perf_counter()
            scene.execute(plan_actions[index])
            pose_after = scene.object_pose()
            t3 = time.perf_counter()
            after = scene.sense(rng)
            t4 = time.perf_counter()
            timings.physics += (t1 - t0) + (t3 - t2)
            timings.camera += (t2 - t1) + (t4 - t3)
            rows["interaction_id"].append(shard * n + index)
            rows["shard"].append(shard)
            rows["seed"].append(seed)
            rows["action"].append(plan_actions[index])
            rows["range_before"].append(encode(before, camera))
            rows["range_after"].append(encode(after, camera))
            rows["object_type"].append(plan_objects[index])
            rows["object_size"].append(list(scene.spec.size))
            rows["object_mass"].append(scene.spec.mass)
            rows["pose_before"].append(list(pose_before))
            rows["pose_after"].append(list(pose_after))
            timings.writing += time.perf_counter() - t4
    finally:
        scene.close()
    t5 = time.perf_counter()
    meta = shard_metadata(camera, stage_hash(cfg, "simulate"), package_versions())
    table = pa.Table.from_pydict(rows, schema=SHARD_SCHEMA.with_metadata(meta))
    path = Path(shards_dir) / f"{shard}.parquet"
    write_parquet(table, path, compression_level=int(sim.compression_level))
    timings.writing += time.perf_counter() - t5
    timings.interactions += n
    return path


def simulate(cfg, shards_dir: str | Path) -> list[Path]:
    """Simulate ``cfg.sim.shard`` or, when it is null, every shard in turn."""
    shards = range(cfg.sim.n_shards) if cfg.sim.shard is None else [int(cfg.sim.shard)]
    return [simulate_shard(cfg, i, shards_dir) for i in shards]
