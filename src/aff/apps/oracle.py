"""What the closed loop's scenes allow: ``python -m aff.apps.oracle experiment=smoke``.

Replays every closed-loop scene from its seeds and runs the fixed policy and the oracle
(every action sequence up to ``plan.depth``) on it; writes ``<exp_dir>/planning/oracle.csv``.
Needs no learned model.
"""

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app()
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.plan.oracle import run_oracle  # pybullet only after the config is known to be good

    run_oracle(cfg, exp)


if __name__ == "__main__":
    main()
