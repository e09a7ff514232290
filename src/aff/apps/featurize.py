"""Hydra app of the featurize stage: ``python -m aff.apps.featurize experiment=smoke``.

Reads ``cfg.paths.shards/<i>.parquet`` for i in range(sim.n_shards), writes
``cfg.paths.features``. Only ``perception.*``, ``seed`` and the paths matter, so changing
perception settings re-featurizes the existing shards without simulating again.
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

import aff.config
from aff.perception.featurize_shards import featurize_shards
from aff.perception.params import PerceptionParams


def shard_paths(cfg: DictConfig) -> list[Path]:
    return [Path(cfg.paths.shards) / f"{i}.parquet" for i in range(cfg.sim.n_shards)]


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    featurize_shards(shard_paths(cfg), cfg.paths.features, PerceptionParams.from_config(cfg.perception),
                     test_fraction=cfg.perception.test_fraction, seed=cfg.seed,
                     batch_size=cfg.perception.batch_size)


if __name__ == "__main__":
    main()
