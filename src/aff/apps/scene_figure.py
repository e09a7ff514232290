"""Hydra app: ``<exp_dir>/figures/scene.png``, one interaction (RGB view, range before/after).

    python -m aff.apps.scene_figure experiment=smoke
"""

from __future__ import annotations

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths

# an interaction with a visible effect: a small box pushed to the robot's left
_OBJECT, _ACTION = "box_small", "push_left"


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.sim.figure import scene_figure

    scene_figure(cfg, exp.scene_figure, _OBJECT, _ACTION)


if __name__ == "__main__":
    main()
