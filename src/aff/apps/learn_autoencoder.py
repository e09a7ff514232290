"""Autoencoder per bottleneck: ``python -m aff.apps.learn_autoencoder experiment=smoke ae.bottleneck=3``.

Reads ``paths.features``; writes ``<exp_dir>/ae/bottleneck~<B>/`` (autoencoder.pt, loss.csv, latent.parquet).
"""

import hydra
from omegaconf import DictConfig

import aff.config
from aff.learn import layout


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.learn.stages import learn_autoencoder

    learn_autoencoder(cfg.paths.features, layout.autoencoder_dir(cfg.paths.exp_dir, cfg.ae.bottleneck), cfg.ae)


if __name__ == "__main__":
    main()
