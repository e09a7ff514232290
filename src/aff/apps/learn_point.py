"""One sweep point: ``python -m aff.apps.learn_point experiment=smoke cluster.object_k=7 ae.bottleneck=3``.

Reads ``<exp_dir>/features.parquet``, ``<exp_dir>/effects/`` and (``cluster.space=ae``)
``<exp_dir>/ae/bottleneck~<B>/latent.parquet``; writes
``<exp_dir>/sweep/object_k~<K>/bottleneck~<B>/`` (categories.parquet, object_kmeans.joblib,
network.json, svm_object_from_effect_action.joblib, config.yaml).
"""

from omegaconf import DictConfig, OmegaConf

import aff.config
from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.learn.stages import learn_point

    b = cfg.ae.bottleneck
    learn_point(exp.features, exp.effects_dir, exp.ae_dir(b), exp.point(cfg.cluster.object_k, b).dir, inputs=cfg.inputs, cluster=cfg.cluster, bottleneck=b, bn=cfg.bn, svm=cfg.svm,
                record=OmegaConf.to_yaml(aff.config.provenance(cfg, "learn_point")))


if __name__ == "__main__":
    main()
