"""The MLflow UI on this project's runs: ``python -m aff.apps.track_ui``.

Serves the store of ``tracking.uri`` / ``MLFLOW_TRACKING_URI`` / ``mlflow.db`` in the
working directory (the one the pipeline logs to when it runs in the same folder) on
``tracking.ui_host``:``tracking.ui_port`` until interrupted, and prints the address of the
experiment's page. Artifacts are read from where the runs put them (the experiments'
absolute artifact locations). A tracking server (``tracking=server``) serves its own UI, and
MLflow cannot serve one over another server: then this prints the server's page of the
experiment and starts nothing. An experiment the store does not hold is refused, naming those it
does (``experiment=smoke`` in a folder of the smoke run): it is not created empty.
"""

import os
import sys

from omegaconf import DictConfig

from aff.apps import stage_app
from aff.paths import ExperimentPaths


def existing_experiment(exp_name: str, uri: str) -> str:
    """The id of the MLflow experiment ``exp_name`` in the store ``uri``, creating neither;
    LookupError naming the store and the experiments it holds where it has no such experiment."""
    from mlflow import MlflowClient

    from aff.track import sqlite_path

    db = sqlite_path(uri)
    if db is not None and not db.is_file():
        raise LookupError(f"no MLflow store at {uri}: nothing was logged from this folder; run the pipeline here "
                          "first (its runs go to mlflow.db in the working directory), or name the store with "
                          "tracking.uri")
    client = MlflowClient(tracking_uri=uri)
    experiment = client.get_experiment_by_name(exp_name)
    if experiment is None:
        names = sorted(e.name for e in client.search_experiments() if e.name != "Default")
        raise LookupError(f"MLflow store {uri} has no experiment {exp_name!r}; it has {names}: expected "
                          f"experiment=<name> (or exp_name=<name>) of one of them")
    return experiment.experiment_id


@stage_app
def main(cfg: DictConfig, exp: ExperimentPaths) -> None:
    from aff import track
    from aff.preflight import is_server

    uri, root = track.configured_store(cfg.tracking)
    experiment_id = existing_experiment(cfg.exp_name, uri)
    if is_server(uri):
        print(f"the tracking server {uri} serves the MLflow UI itself; experiment {cfg.exp_name}: "
              f"{track.experiment_page(uri, experiment_id)}", file=sys.stderr, flush=True)
        return
    command = [sys.executable, "-m", "mlflow", "server", "--backend-store-uri", uri,
               "--host", cfg.tracking.ui_host, "--port", str(cfg.tracking.ui_port), "--workers", "1"]
    if root is not None:
        command += ["--default-artifact-root", root]
    ui = f"http://{cfg.tracking.ui_host}:{cfg.tracking.ui_port}"
    # MLflow 3.18 opens an experiment on its GenAI page unless the address says otherwise
    print(f"MLflow UI on {ui} over {uri}; experiment {cfg.exp_name}: {track.experiment_page(ui, experiment_id)}",
          file=sys.stderr, flush=True)
    # replace this process: Ctrl-C and signals go straight to the server
    os.execv(sys.executable, command)


if __name__ == "__main__":
    main()
