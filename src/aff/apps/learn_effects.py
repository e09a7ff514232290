"""Effect categories: ``python -m aff.apps.learn_effects experiment=smoke``.

Reads ``<exp_dir>/features.parquet``; writes ``<exp_dir>/effects/`` (effect_kmeans.joblib, effect_categories.parquet).
"""

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.learn.stages import learn_effects

    learn_effects(exp.features, exp.effects_dir, cfg.cluster, inputs=cfg.inputs)


if __name__ == "__main__":
    main()
