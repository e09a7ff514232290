"""The smoke experiment through the SLURM profile with every run tracked on an MLflow server on
PostgreSQL, against the same configuration run locally with ``-j2``; a failing SLURM job; many
clients logging to the server at once.

These need a SLURM controller and a tracking server that answer (``tools/scaleout-ci.sh`` brings
up a one-node cluster, PostgreSQL 15 and the server, and runs the suite, as CI does); elsewhere
they are skipped with the reason. Every Snakemake run is under ``timeout -k``: a run that hangs
fails its test (the plugin ignores SIGTERM while it waits for a status it never gets).
"""

from __future__ import annotations

import json
import multiprocessing
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from aff import paths, track
from smoke_run import SLURM_PROFILE, slurm_unavailable, tracking_server

pytestmark = [pytest.mark.slow, pytest.mark.scaleout, pytest.mark.xdist_group("smoke")]  # beside the smoke run


@pytest.fixture(scope="module")
def slurm():
    reason = slurm_unavailable()
    if reason:
        pytest.skip(reason)


@pytest.fixture(scope="module")
def server():
    """The tracking server's URI, from AFF_TRACKING_SERVER (tools/mlflow-server.sh prints it)."""
    uri, reason = tracking_server()
    if uri is None:
        pytest.skip(reason)
    return uri


@pytest.fixture(scope="module")
def runs(slurm, server, slurm_smoke, request):
    """(SLURM run's folder, local run's folder, the local run's SQLite URI, when the SLURM run
    began): one configuration, the SLURM run tracked on the server; the local one is the suite's
    ``-j2`` smoke run (conftest.py), tracked in SQLite. The SLURM run was started beside the
    local one (conftest.py, ``slurm_smoke``) and is waited for here. (The session's smoke run is
    asked for only now: as an argument, pytest would make it before the checks that may skip.)"""
    local, local_env = request.getfixturevalue("smoke")
    assert slurm_smoke is not None and slurm_smoke.server == server, "SLURM and the server answered only now"
    return slurm_smoke.finished(), local, local_env["MLFLOW_TRACKING_URI"], slurm_smoke.began_ms


def _main_log(workdir: Path) -> str:
    logs = sorted((workdir / ".snakemake" / "log").glob("*.snakemake.log"))
    assert logs, f"no Snakemake log in {workdir}"
    return logs[-1].read_text()


def rule_jobs(log: str) -> set[tuple[str, str]]:
    """(rule, outputs) of every job a Snakemake log shows, on its own or inside a group job
    (whose members are indented below "Group job <name>")."""
    return set(re.findall(r"^ *(?:local)?rule (\w+):\n(?: +.*\n)*? +output: (.+)$", log, re.M))


def test_every_job_ran_as_a_slurm_job(runs):
    remote, *_ = runs
    log = _main_log(remote)
    planned = rule_jobs(log)  # all of them but `all`, which has no output
    submitted = re.findall(r"^Job (\S+) has been submitted with SLURM jobid (\d+) \(log: (.+)\)\.$", log, re.M)
    assert planned and submitted, log[-3000:]
    slurm_ids = [slurm_id for _, slurm_id, _ in submitted]
    assert len(set(slurm_ids)) == len(slurm_ids)
    ran = []  # the jobs each SLURM job's own log shows its inner Snakemake running
    for _, slurm_id, slurm_log in submitted:
        assert Path(slurm_log).name == f"{slurm_id}.log"
        ran.append(rule_jobs(Path(slurm_log).read_text()))
        assert ran[-1], slurm_log
    assert sum(len(jobs) for jobs in ran) == len(set().union(*ran)), "a job ran in two SLURM jobs"
    assert set().union(*ran) == planned, "jobs that SLURM never ran"
    assert len(submitted) < len(planned)  # the profile's groups: a shard's featurize rides in its simulate job
    assert "localrule all:" in log  # the only job that did not go to SLURM: it runs nothing


# The wall-clock seconds of the structure search: the one figure two runs of one configuration
# never share. It is blanked in every table, file format by file format, and nothing else is.
CLOCK = {"search seconds", "search_seconds"}


def _without_clock(path: Path) -> str:
    text = path.read_text()
    if path.suffix == ".json":
        data = json.loads(text)
        return json.dumps({k: v for k, v in data.items() if k not in CLOCK}, sort_keys=True)
    if path.suffix == ".csv":
        table = pd.read_csv(path)
        return text if not CLOCK & set(table.columns) else table.drop(columns=list(CLOCK & set(table.columns))).to_csv()
    lines, blank = text.splitlines(), None  # markdown: the clock column of any table
    for i, line in enumerate(lines):
        cells = line.split("|")
        if not line.startswith("|"):
            blank = None
        elif blank is None and CLOCK & {c.strip() for c in cells}:
            blank = next(j for j, c in enumerate(cells) if c.strip() in CLOCK)
        elif blank is not None:
            cells[blank] = ""
            lines[i] = "|".join(cells)
    return "\n".join(lines)


def test_metrics_and_report_tables_match_the_local_run(runs):
    remote, local, *_ = runs
    exp = Path("results") / "smoke"
    compared = sorted(p.relative_to(local) for pattern in ("**/metrics.json", "**/*.csv", paths.REPORT)
                      for p in (local / exp).glob(pattern) if "benchmarks" not in p.parts)
    assert len([p for p in compared if p.name == paths.METRICS]) == 4 + 3  # 4 sweep points, 3 structures
    assert sum(p.suffix == ".csv" for p in compared) > 50 and exp / paths.REPORT in compared
    for relative in compared:
        assert (remote / relative).is_file(), relative
        assert _without_clock(remote / relative) == _without_clock(local / relative), relative


def _runs_by_name(client, experiment_name: str, since_ms: int = 0) -> dict:
    experiment = client.get_experiment_by_name(experiment_name)
    assert experiment is not None, experiment_name
    found = client.search_runs([experiment.experiment_id], f"attributes.start_time >= {since_ms}",
                               max_results=1000)
    by_name = {r.info.run_name: r for r in found}
    assert len(by_name) == len(found), "two runs of one name"
    return by_name


def test_every_run_is_on_the_server(runs, server):
    from mlflow import MlflowClient

    remote, local, sqlite, began = runs
    expected = _runs_by_name(MlflowClient(sqlite), "smoke")
    logged = _runs_by_name(MlflowClient(server), "smoke", since_ms=began)
    # 4 sweep points, their sweep, planning, 3 structures: what the local run logged, by name
    assert len(expected) == 9 and set(logged) == set(expected)
    client = MlflowClient(server)
    for name, run in logged.items():
        want = expected[name]
        assert run.info.status == "FINISHED", name
        assert {k: v for k, v in run.data.tags.items() if k.startswith("aff.")} == \
            {k: v for k, v in want.data.tags.items() if k.startswith("aff.")}, name
        clock = {k for k in want.data.metrics if k in CLOCK}
        assert {k: v for k, v in run.data.metrics.items() if k not in clock} == \
            {k: v for k, v in want.data.metrics.items() if k not in clock}, name
        # where a run is logged is no part of its params: the same config_hash on either store
        assert run.data.params == want.data.params and "config_hash" in run.data.params, name
        # every artifact, read back through the server
        assert [a.path for a in client.list_artifacts(run.info.run_id)] == \
            [a.path for a in MlflowClient(sqlite).list_artifacts(want.info.run_id)], name
    point = logged["object_k~7/bottleneck~3"]
    table = json.loads(Path(client.download_artifacts(point.info.run_id, "tables/table1_argmax.json",
                                                      str(remote))).read_text())
    assert table["data"], "Table 1 came back empty"


def test_a_failing_slurm_job_fails_the_workflow(slurm, tmp_path):
    """A job that exits 3 on SLURM: the workflow exits non-zero (the timeout, not a clock
    assertion, is what catches a hang), naming the rule and the SLURM job."""
    workflow = tmp_path / "Snakefile"
    workflow.write_text('rule all:\n    input: "never.txt"\n\n'
                        'rule fails:\n    output: "never.txt"\n    resources: mem_mb=100, runtime=2\n'
                        '    shell: "echo failing on purpose; exit 3"\n')
    done = subprocess.run(["timeout", "-k", "15", "300", sys.executable, "-m", "snakemake", "-s", str(workflow),
                           "--directory", str(tmp_path), "--workflow-profile", str(SLURM_PROFILE)],
                          capture_output=True, text=True)
    out = done.stdout + done.stderr
    assert done.returncode not in (0, 124, 137), out[-3000:]
    assert re.search(r"Error in rule fails:.*\n(?:.*\n)*?.*external_jobid: \d+", out), out[-3000:]
    assert not (tmp_path / "never.txt").exists()


def _log_many(uri: str, experiment: str, client_id: int, n_runs: int, folder: str) -> list[str]:
    """One client: ``n_runs`` runs, each with params, metrics, a table and a file artifact."""
    ids = []
    for i in range(n_runs):
        artifact = Path(folder) / f"client{client_id}_run{i}.txt"
        artifact.write_text(f"client {client_id} run {i}\n")
        ids.append(track.log_point(experiment, f"client{client_id}/run{i}", {"client": str(client_id), "run": str(i)},
                                   {"value": client_id * 1000 + i, "half": (client_id * 1000 + i) / 2},
                                   {"table": pd.DataFrame({"client": [client_id], "run": [i]})},
                                   [(artifact, "files")], uri=uri))
    return ids


def test_concurrent_clients_lose_no_run_metric_or_artifact(server, tmp_path):
    """N processes log to one fresh experiment on the server at once; every run arrives with
    its metrics, its table and its file (../shared/SCALE-OUT.md: 100/100 on the server, crashes
    and a broken store on SQLite)."""
    from mlflow import MlflowClient

    n_clients, n_runs = 4, 10
    experiment = f"concurrency_{os.getpid()}_{time.time_ns()}"
    track.ensure_experiment(experiment, server)  # the experiment once; the clients race on runs only
    with multiprocessing.get_context("spawn").Pool(n_clients) as pool:
        ids = pool.starmap(_log_many, [(server, experiment, c, n_runs, str(tmp_path)) for c in range(n_clients)])
    assert sum(map(len, ids)) == len({i for client in ids for i in client}) == n_clients * n_runs
    client = MlflowClient(server)
    runs = _runs_by_name(client, experiment)
    (tmp_path / "back").mkdir()
    assert len(runs) == n_clients * n_runs
    for c in range(n_clients):
        for i in range(n_runs):
            run = runs[f"client{c}/run{i}"]
            assert run.info.status == "FINISHED"
            assert run.data.metrics == {"value": c * 1000 + i, "half": (c * 1000 + i) / 2}
            assert run.data.params == {"client": str(c), "run": str(i)}
            text = Path(client.download_artifacts(run.info.run_id, f"files/client{c}_run{i}.txt",
                                                  str(tmp_path / "back"))).read_text()
            assert text == f"client {c} run {i}\n"
            table = json.loads(Path(client.download_artifacts(run.info.run_id, "tables/table.json",
                                                              str(tmp_path / "back"))).read_text())
            assert table["data"] == [[c, i]]


def test_the_ui_app_points_to_the_servers_own_ui_and_starts_nothing(server, tmp_path):
    """MLflow cannot serve a UI over another server; the server has its own."""
    exp_name = f"ui_{os.getpid()}"
    _, experiment_id = track.ensure_experiment(exp_name, server)  # the UI app opens it, and creates none
    done = subprocess.run([sys.executable, "-m", "aff.apps.track_ui", "experiment=smoke", f"exp_name={exp_name}",
                           "tracking=server", f"tracking.uri={server}", "tracking.ui_port=5099",
                           f"paths.results={tmp_path}"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (f"the tracking server {server} serves the MLflow UI itself; experiment {exp_name}: "
            f"{track.experiment_page(server, experiment_id)}") in done.stderr
