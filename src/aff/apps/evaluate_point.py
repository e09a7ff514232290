"""One sweep point: ``python -m aff.apps.evaluate_point experiment=smoke cluster.object_k=7 ae.bottleneck=3``.

Reads the features and what learning wrote for the point (``<exp_dir>/sweep/
object_k~<K>/bottleneck~<B>/``, ``<exp_dir>/svm/``, ``<exp_dir>/ae/bottleneck~<B>/``);
writes ``tables/*.csv`` and ``figures/*.png`` into the point folder, logs the point's
MLflow run (``tracking.enabled``), then writes ``metrics.json`` last.
"""

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.evaluate.point import EvalSettings, PointInputs, evaluate_point, model_artifacts, write_metrics
    from aff.evaluate.tracking import track_point

    inputs = PointInputs(exp, cfg.cluster.object_k, cfg.ae.bottleneck, cfg.cluster.space, cfg.inputs)
    point_dir = inputs.point.evaluated_dir
    values, tables = evaluate_point(inputs, point_dir, EvalSettings.from_config(cfg.eval, cfg.seed))
    if cfg.tracking.enabled:
        track_point(cfg, exp, values, tables, model_artifacts(inputs))
    write_metrics(values, point_dir)


if __name__ == "__main__":
    main()
