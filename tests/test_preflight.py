"""Bad input of a scale-out run, caught before any job starts: a SLURM controller that does not
answer, a tracking server that does not answer (aff.preflight, the Snakefile's onstart).

None of this needs SLURM or a server: a dead controller is a configuration naming a port
nobody listens on (or no SLURM installed at all), a dead server a closed port. A stand-in
``sbatch`` first on PATH records any submission, so the tests see that nothing was submitted.
"""

from __future__ import annotations

import http.server
import os
import socket
import stat
import subprocess
import threading
from pathlib import Path

import pytest

from aff import preflight
from smoke_run import SLURM_PROFILE, SNAKEMAKE


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]  # free again once closed: nothing listens there


def _command(folder: Path, name: str, body: str) -> Path:
    """An executable shell script ``name`` in ``folder`` (a stand-in for a SLURM command)."""
    folder.mkdir(exist_ok=True)
    path = folder / name
    path.write_text(f"#!/bin/sh\n{body}\n")
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return path


def test_sinfo_that_fails_is_named_with_its_message(tmp_path, monkeypatch):
    bin_dir = tmp_path / "bin"
    _command(bin_dir, "sinfo", 'echo "slurm_load_partitions: Unable to contact slurm controller" >&2; exit 1')
    monkeypatch.setenv("PATH", f"{bin_dir}:{os.environ['PATH']}")
    with pytest.raises(preflight.PreflightError, match=r"sinfo .* failed \(exit 1: slurm_load_partitions: Unable"):
        preflight.check_slurm()


def test_sinfo_that_hangs_is_given_up_after_the_timeout(tmp_path, monkeypatch):
    bin_dir = tmp_path / "bin"
    _command(bin_dir, "sinfo", "exec sleep 60")
    monkeypatch.setenv("PATH", f"{bin_dir}:{os.environ['PATH']}")
    with pytest.raises(preflight.PreflightError, match=r"did not answer within 0.5 s.*tools/slurm-cluster.sh"):
        preflight.check_slurm(timeout=0.5)


def test_no_sinfo_at_all_is_named(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # an empty folder
    with pytest.raises(preflight.PreflightError, match="no `sinfo` on PATH"):
        preflight.check_slurm()


def test_sinfo_that_answers_lists_its_partitions(tmp_path, monkeypatch):
    bin_dir = tmp_path / "bin"
    _command(bin_dir, "sinfo", 'printf "local*\\ngpu\\n"')
    monkeypatch.setenv("PATH", f"{bin_dir}:{os.environ['PATH']}")
    assert preflight.check_slurm() == ["local", "gpu"]


def test_closed_tracking_port_is_named_with_its_uri():
    uri = f"http://127.0.0.1:{_closed_port()}"
    with pytest.raises(preflight.PreflightError, match=f"tracking server {uri} does not answer"):
        preflight.check_tracking_server(uri)


def test_a_server_that_is_not_mlflow_is_named():
    class NotMlflow(http.server.BaseHTTPRequestHandler):
        def do_GET(self):
            self.send_response(200)
            self.end_headers()
            self.wfile.write(b"<html>hello</html>")

        def log_message(self, *args):
            pass

    server = http.server.HTTPServer(("127.0.0.1", 0), NotMlflow)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    uri = f"http://127.0.0.1:{server.server_address[1]}"
    try:
        with pytest.raises(preflight.PreflightError, match=f"answered '<html>hello</html>'.*is {uri} an MLflow"):
            preflight.check_tracking_server(uri)
    finally:
        server.shutdown()


@pytest.mark.parametrize("uri, expected", [("http://h:5000", True), ("https://h", True),
                                           ("sqlite:////tmp/mlflow.db", False), ("postgresql://u@h/db", False)])
def test_only_http_uris_are_servers(uri, expected):
    assert preflight.is_server(uri) is expected


def _run(workdir: Path, *args: str, env: dict) -> subprocess.CompletedProcess:
    # `timeout -k` as the failure mode: a check that hangs fails the test instead of the suite
    return subprocess.run(["timeout", "-k", "15", "300", *SNAKEMAKE, "--directory", str(workdir), *args],
                          env=env, capture_output=True, text=True)


@pytest.mark.slow
def test_slurm_profile_without_an_answering_controller_submits_nothing(tmp_path):
    # a controller on a port nobody listens on; a SLURM client retries a refused connection for
    # MessageTimeout (10 s by default; sinfo gave up after 9 s, this test took 36 s): at 1 s at once
    dead = tmp_path / "slurm.conf"
    dead.write_text(f"ClusterName=dead\nSlurmctldHost=localhost(127.0.0.1)\nSlurmctldPort={_closed_port()}\n"
                    "MessageTimeout=1\nAuthType=auth/munge\nNodeName=localhost CPUs=1\n"
                    "PartitionName=local Nodes=localhost Default=YES\n")
    bin_dir = tmp_path / "bin"
    submitted = tmp_path / "submitted"
    _command(bin_dir, "sbatch", f'echo "$@" >> {submitted}; echo 1')
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "SLURM_CONF": str(dead)}
    done = _run(tmp_path / "work", "--workflow-profile", str(SLURM_PROFILE), "--config", "experiment=smoke", env=env)
    out = done.stdout + done.stderr
    assert done.returncode not in (0, 124, 137), out[-3000:]
    assert "not started:" in out and "sinfo" in out, out[-3000:]
    assert not submitted.exists(), submitted.read_text()
    assert not (tmp_path / "work" / "results" / "smoke" / "logs").exists()  # no job ran


@pytest.mark.slow
def test_tracking_server_that_does_not_answer_is_named_before_any_job(tmp_path):
    uri = f"http://127.0.0.1:{_closed_port()}"
    env = {**os.environ, "AFF_TRACKING_SERVER": uri}
    done = _run(tmp_path, "-j1", "--config", "experiment=smoke", "overrides=[tracking=server]", env=env)
    out = done.stdout + done.stderr
    assert done.returncode not in (0, 124, 137), out[-3000:]
    assert f"not started: the MLflow tracking server {uri} does not answer" in out, out[-3000:]
    assert not (tmp_path / "results" / "smoke" / "logs").exists()  # no job ran


def test_tracking_server_option_takes_its_uri_from_the_environment(monkeypatch):
    from aff.config import ConfigError, compose, validate

    monkeypatch.delenv("AFF_TRACKING_SERVER", raising=False)
    with pytest.raises(ConfigError, match=r"'tracking.uri'.*AFF_TRACKING_SERVER"):
        validate(compose("smoke", ["tracking=server"]))
    monkeypatch.setenv("AFF_TRACKING_SERVER", "http://mlflow.example:5000")
    assert validate(compose("smoke", ["tracking=server"])).tracking.uri == "http://mlflow.example:5000"
    given = compose("smoke", ["tracking=server", "tracking.uri=http://other:1"])
    assert validate(given).tracking.uri == "http://other:1"  # an explicit uri wins
