"""One sweep point: ``python -m aff.apps.learn_point experiment=smoke cluster.object_k=7 ae.bottleneck=3``.

Reads ``paths.features``, ``<exp_dir>/effects/`` and (``cluster.space=ae``)
``<exp_dir>/ae/bottleneck~<B>/latent.parquet``; writes
``<exp_dir>/sweep/object_k~<K>/bottleneck~<B>/`` (categories.parquet, object_kmeans.joblib,
network.json, svm_object_from_effect_action.joblib, config.yaml).
"""

import hydra
from omegaconf import DictConfig, OmegaConf

import aff.config
from aff.learn import layout


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.learn.stages import learn_point

    exp, k, b = cfg.paths.exp_dir, cfg.cluster.object_k, cfg.ae.bottleneck
    learn_point(cfg.paths.features, layout.effects_dir(exp), layout.autoencoder_dir(exp, b),
                layout.point_dir(exp, k, b), cluster=cfg.cluster, bottleneck=b, bn=cfg.bn, svm=cfg.svm,
                resolved_config=OmegaConf.to_yaml(aff.config.to_container(cfg)))


if __name__ == "__main__":
    main()
