"""Create the MLflow store and experiment once: ``python -m aff.apps.track_init experiment=smoke``.

Every tracking job depends on this one, so parallel jobs never race on creating a fresh
SQLite store. Writes ``<exp_dir>/tracking/store.json`` (uri, experiment, its id and creation time).
"""

import json

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff.data.atomic import write_text
    from aff.evaluate.tracking import create_store

    write_text(json.dumps(create_store(cfg), indent=1), exp.store)


if __name__ == "__main__":
    main()
