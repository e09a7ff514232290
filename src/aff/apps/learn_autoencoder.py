"""Autoencoder per bottleneck: ``python -m aff.apps.learn_autoencoder experiment=smoke ae.bottleneck=3``.

Reads ``<exp_dir>/features.parquet``; writes ``<exp_dir>/ae/bottleneck~<B>/`` (autoencoder.pt, loss.csv, latent.parquet).
"""

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app(uses_torch=True)
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.learn.stages import learn_autoencoder

    learn_autoencoder(exp.features, exp.ae_dir(cfg.ae.bottleneck), cfg.ae, inputs=cfg.inputs)


if __name__ == "__main__":
    main()
