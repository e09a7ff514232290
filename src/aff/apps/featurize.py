"""Hydra app of the featurize stage: ``python -m aff.apps.featurize experiment=smoke``.

Reads ``<exp_dir>/shards/<i>.parquet`` for i in range(sim.n_shards), writes
``<exp_dir>/features.parquet``. Only ``perception.*``, ``seed`` and the paths matter, so changing
perception settings re-featurizes the existing shards without simulating again.
"""

from __future__ import annotations

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths
from aff.perception.featurize_shards import featurize_shards
from aff.perception.params import PerceptionParams


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    featurize_shards([exp.shard(i) for i in range(cfg.sim.n_shards)], exp.features, PerceptionParams.from_config(cfg.perception),
                     test_fraction=cfg.perception.test_fraction, seed=cfg.seed,
                     batch_size=cfg.perception.batch_size)


if __name__ == "__main__":
    main()
