"""Featurization throughput: range images per second per core (CPU time of this process).

Renders synthetic scenes like the simulator's (one object of each of the seven types on
the table, seen by the default camera), adds the camera's noise, and times
``ObjectFeaturizer`` alone and together with decoding the stored range blobs.

    .venv/bin/python benchmarks/bench_featurize.py [--images 2000] [--model pinhole]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from aff.data import range_codec  # noqa: E402
from aff.data.shards import OBJECT_TYPES  # noqa: E402
from aff.perception.object_features import ObjectFeaturizer  # noqa: E402
from synthetic_scenes import look_at_camera, perception_params, render, solid_of  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--images", type=int, default=2000)
    ap.add_argument("--model", choices=["pinhole", "equiangular"], default="pinhole")
    ap.add_argument("--batch", type=int, default=512)
    args = ap.parse_args()

    camera = look_at_camera(model=args.model)
    rng = np.random.default_rng(0)
    sigma = np.sqrt(0.2) / 100
    base = []
    for k in range(56):
        solid = solid_of(OBJECT_TYPES[k % 7], rng.uniform(-0.1, 0.1), rng.uniform(-0.14, 0.14))
        base.append(render(camera, [solid], noise_sigma_m=sigma, rng=rng))
    blobs = [range_codec.encode(base[k % len(base)], camera) for k in range(args.images)]
    featurizer = ObjectFeaturizer(camera, perception_params())
    featurizer(range_codec.decode_many(blobs[:64], camera))  # warm-up

    decoded = [range_codec.decode_many(blobs[i:i + args.batch], camera) for i in range(0, args.images, args.batch)]
    t0 = time.process_time()
    for stack in decoded:
        featurizer(stack)
    t_feat = time.process_time() - t0
    t0 = time.process_time()
    for i in range(0, args.images, args.batch):
        featurizer(range_codec.decode_many(blobs[i:i + args.batch], camera))
    t_all = time.process_time() - t0

    print(f"camera {args.model} {camera.width}x{camera.height}, {args.images} images, batch {args.batch}")
    print(f"featurize only:      {args.images / t_feat:8.0f} images/s per core")
    print(f"decode + featurize:  {args.images / t_all:8.0f} images/s per core")


if __name__ == "__main__":
    main()
