"""Effect categories: ``python -m aff.apps.learn_effects experiment=smoke``.

Reads ``paths.features``; writes ``<exp_dir>/effects/`` (effect_kmeans.joblib, effect_categories.parquet).
"""

import hydra
from omegaconf import DictConfig

import aff.config
from aff.learn import layout


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.learn.stages import learn_effects

    learn_effects(cfg.paths.features, layout.effects_dir(cfg.paths.exp_dir), cfg.cluster)


if __name__ == "__main__":
    main()
