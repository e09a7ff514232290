"""Create the MLflow store and experiment once: ``python -m aff.apps.track_init experiment=smoke``.

Every tracking job depends on this one, so parallel jobs never race on creating a fresh
SQLite store. Writes ``<exp_dir>/tracking/store.json`` (uri, experiment id).
"""

import json
from pathlib import Path

import hydra
from omegaconf import DictConfig

import aff.config


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff.data.atomic import write_text
    from aff.evaluate.files import STORE_FILE
    from aff.evaluate.tracking import create_store

    uri, experiment_id = create_store(cfg)
    write_text(json.dumps({"uri": uri, "experiment": cfg.exp_name, "experiment_id": experiment_id}, indent=1),
               Path(cfg.paths.exp_dir) / STORE_FILE)


if __name__ == "__main__":
    main()
