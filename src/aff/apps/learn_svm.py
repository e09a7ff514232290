"""Shared SVM baselines: ``python -m aff.apps.learn_svm experiment=smoke``.

Reads ``paths.features`` and ``<exp_dir>/effects/effect_categories.parquet``; writes
``<exp_dir>/svm/svm_<name>.joblib`` for the four baselines that do not need object categories.
"""

import hydra
from omegaconf import DictConfig

import aff.config
from aff.learn import layout


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.learn.stages import learn_svms

    exp = cfg.paths.exp_dir
    learn_svms(cfg.paths.features, layout.effects_dir(exp), layout.svm_dir(exp), cfg.svm)


if __name__ == "__main__":
    main()
