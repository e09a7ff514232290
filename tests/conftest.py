import os

import pytest

# Tests never open a display and never log into the project's own MLflow store.
os.environ.setdefault("MPLBACKEND", "Agg")
# One thread for BLAS, OpenMP and torch (read when they load, so before any test imports them):
# the tests' arrays are small, and on a 2-core machine spinning worker threads only slow them.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def pytest_collection_modifyitems(items):
    """Under ``--dist loadgroup`` (pyproject.toml) the tests of a module with module-scoped
    fixtures run in one worker, so those fixtures are built once; the other modules' tests go
    to whichever worker is free, which keeps the workers' loads even. A module marked
    ``xdist_group("smoke")`` runs in the worker that holds the session's smoke run (``smoke`` below)."""
    shared = {item.module.__name__ for item in items if _uses_module_fixtures(item)}
    for item in items:
        if item.get_closest_marker("xdist_group") is None and item.module.__name__ in shared:
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))


def _uses_module_fixtures(item) -> bool:
    # pytest keeps a test's fixture definitions, with their scopes, only in this attribute
    return any(d.scope in ("module", "class", "package")
               for defs in item._fixtureinfo.name2fixturedefs.values() for d in defs)


def _sqlite_uri(folder) -> str:
    return f"sqlite:///{folder / 'mlflow.db'}"  # an absolute path: sqlite:////tmp/.../mlflow.db


@pytest.fixture(scope="session", autouse=True)
def _session_mlflow_store(tmp_path_factory):
    """A scratch store for module- and session-scoped fixtures, which start before any
    function-scoped fixture: nothing in a test run reaches ``<project>/mlflow.db``."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MLFLOW_TRACKING_URI", _sqlite_uri(tmp_path_factory.mktemp("mlflow")))
        yield


@pytest.fixture(autouse=True)
def _mlflow_store(tmp_path, monkeypatch):
    """Each test its own MLflow store (``aff.track.tracking_uri`` reads MLFLOW_TRACKING_URI when
    ``tracking.uri`` is unset; subprocesses inherit it). Tests that name a store keep theirs."""
    monkeypatch.setenv("MLFLOW_TRACKING_URI", _sqlite_uri(tmp_path))


@pytest.fixture(scope="session")
def smoke(request, tmp_path_factory):
    """(folder, environment) of ``snakemake -j2 --config experiment=smoke``, interrupted mid-way
    and resumed (``smoke_run.resumed_smoke_run``): read by the pipeline tests, and the local
    reference of the SLURM run. Read it, never change it (``smoke_copy`` is a private copy).

    When this session runs the scale-out tests (in this worker: they share the ``smoke`` group),
    the SLURM run starts first (``slurm_smoke``), so that it runs beside this one and the
    pipeline tests instead of after them."""
    from smoke_run import resumed_smoke_run

    if any(item.get_closest_marker("scaleout") for item in request.session.items):
        request.getfixturevalue("slurm_smoke")
    return resumed_smoke_run(tmp_path_factory.mktemp("pipeline"))


@pytest.fixture(scope="session")
def slurm_smoke(tmp_path_factory):
    """The smoke experiment through the SLURM profile with every run on the tracking server,
    running in the background (``smoke_run.SlurmRun``); None where SLURM or the server does not
    answer (the scale-out tests then skip with the reason). Killed at the end of the session if
    it still runs."""
    from smoke_run import slurm_unavailable, start_slurm_smoke_run, tracking_server

    server, _ = tracking_server()
    if server is None or slurm_unavailable():
        yield None
        return
    run = start_slurm_smoke_run(tmp_path_factory.mktemp("slurm") / "work", server)
    try:
        yield run
    finally:
        run.stop()
