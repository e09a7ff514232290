"""Planning, checked in the simulator: ``python -m aff.apps.plan experiment=smoke``.

Reads ``<exp_dir>/features.parquet``, ``<exp_dir>/effects/``, ``<exp_dir>/svm/``, the sweep point
``<exp_dir>/sweep/object_k~<plan.object_k>/bottleneck~<plan.bottleneck>/`` (and, for
``cluster.space=ae``, ``<exp_dir>/ae/bottleneck~<plan.bottleneck>/``), the oracle stage's
``<exp_dir>/planning/oracle.csv``; writes
``<exp_dir>/planning/`` (search.csv, episodes.csv, closed_loop.csv, planning.md) and an
MLflow run when ``tracking.enabled``.
"""

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app(uses_torch=True)
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.plan.stage import run_planning  # pybullet and torch only after the config is known to be good

    run_planning(cfg, exp)


if __name__ == "__main__":
    main()
