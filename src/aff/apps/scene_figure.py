"""Hydra app: ``<paths.figures>/scene.png``, one interaction (RGB view, range before/after).

    python -m aff.apps.scene_figure experiment=smoke
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

import aff.config

# an interaction with a visible effect: a small box pushed to the robot's left
_OBJECT, _ACTION = "box_small", "push_left"


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.sim.figure import scene_figure

    scene_figure(cfg, Path(cfg.paths.figures) / "scene.png", _OBJECT, _ACTION)


if __name__ == "__main__":
    main()
