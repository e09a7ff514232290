"""Planning, checked in the simulator: ``python -m aff.apps.plan experiment=smoke``.

Reads ``paths.features``, ``<exp_dir>/effects/``, ``<exp_dir>/svm/``, the sweep point
``<exp_dir>/sweep/object_k~<plan.object_k>/bottleneck~<plan.bottleneck>/`` (and, for
``cluster.space=ae``, ``<exp_dir>/ae/bottleneck~<plan.bottleneck>/``); writes
``<exp_dir>/planning/`` (search.csv, episodes.csv, closed_loop.csv, planning.md) and an
MLflow run when ``tracking.enabled``.
"""

from pathlib import Path

import hydra
from omegaconf import DictConfig

import aff.config


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.plan.stage import run_planning  # pybullet and torch only after the config is known to be good

    run_planning(cfg, Path(cfg.paths.exp_dir) / "planning")


if __name__ == "__main__":
    main()
