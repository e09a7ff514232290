"""Hydra app: simulate shards of the interaction dataset.

    python -m aff.apps.simulate experiment=smoke sim.shard=0   # one shard
    python -m aff.apps.simulate experiment=smoke               # every shard in turn
"""

from __future__ import annotations

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.sim.dataset import simulate  # pybullet only after the config is known to be good

    simulate(cfg, exp.shards_dir)


if __name__ == "__main__":
    main()
