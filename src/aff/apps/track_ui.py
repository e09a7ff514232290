"""The MLflow UI on this project's runs: ``python -m aff.apps.track_ui``.

Serves the store of ``tracking.uri`` / ``MLFLOW_TRACKING_URI`` / ``<project>/mlflow.db``
(the same one the pipeline logs to, whatever the working directory) on
``tracking.ui_host``:``tracking.ui_port`` until interrupted. Artifacts are read from
where the runs put them (the experiments' absolute artifact locations).
"""

import os
import sys

import hydra
from omegaconf import DictConfig

import aff.config


@hydra.main(config_path=str(aff.config.CONF_DIR), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    aff.config.validate(cfg)
    from aff import track

    uri, root = track.configured_store(cfg.tracking)
    command = [sys.executable, "-m", "mlflow", "server", "--backend-store-uri", uri,
               "--host", cfg.tracking.ui_host, "--port", str(cfg.tracking.ui_port), "--workers", "1"]
    if root is not None:
        command += ["--default-artifact-root", root]
    print(f"MLflow UI on http://{cfg.tracking.ui_host}:{cfg.tracking.ui_port} over {uri}", file=sys.stderr, flush=True)
    # replace this process: Ctrl-C and signals go straight to the server
    os.execv(sys.executable, command)


if __name__ == "__main__":
    main()
