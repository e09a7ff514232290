"""One sweep point: ``python -m aff.apps.evaluate_point experiment=smoke cluster.object_k=7 ae.bottleneck=3``.

Reads ``paths.features`` and what learning wrote for the point (``<exp_dir>/sweep/
object_k~<K>/bottleneck~<B>/``, ``<exp_dir>/svm/``, ``<exp_dir>/ae/bottleneck~<B>/``);
writes ``tables/*.csv`` and ``figures/*.png`` into the point folder, logs the point's
MLflow run (``tracking.enabled``), then writes ``metrics.json`` last.
"""

import hydra
from omegaconf import DictConfig

import aff.config


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.evaluate.tracking import track_point
    from aff.evaluate.point import EvalSettings, PointInputs, evaluate_point, model_artifacts, write_metrics

    exp, k, b = cfg.paths.exp_dir, cfg.cluster.object_k, cfg.ae.bottleneck
    inputs = PointInputs.of(cfg.paths.features, exp, k, b, cfg.cluster.space)
    values, tables = evaluate_point(inputs, inputs.point_dir, EvalSettings.from_config(cfg.eval, cfg.seed))
    if cfg.tracking.enabled:
        track_point(cfg, inputs.point_dir, values, tables, model_artifacts(inputs, exp))
    write_metrics(values, inputs.point_dir)


if __name__ == "__main__":
    main()
