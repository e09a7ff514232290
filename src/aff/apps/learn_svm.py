"""Shared SVM baselines: ``python -m aff.apps.learn_svm experiment=smoke``.

Reads ``<exp_dir>/features.parquet`` and ``<exp_dir>/effects/effect_categories.parquet``; writes
``<exp_dir>/svm/svm_<name>.joblib`` for the four baselines that do not need object categories,
and their predictions for the test rows, ``<exp_dir>/svm/test_predictions.parquet``.
"""

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.learn.stages import learn_svms

    learn_svms(exp.features, exp.effects_dir, exp.svm_dir, cfg.svm, inputs=cfg.inputs)


if __name__ == "__main__":
    main()
