"""Hydra app: simulate shards of the interaction dataset.

    python -m aff.apps.simulate experiment=smoke sim.shard=0   # one shard
    python -m aff.apps.simulate experiment=smoke               # every shard in turn
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

import aff.config


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.sim.dataset import simulate  # pybullet only after the config is known to be good

    simulate(cfg, cfg.paths.shards)


if __name__ == "__main__":
    main()
