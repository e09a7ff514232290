"""The smoke experiment through Snakemake as the README runs it, shared by the tests that read
a whole run: the pipeline tests and the SLURM tests, whose reference is this same local run;
and the same experiment through the SLURM profile, which runs beside it in the background."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from aff import paths, preflight

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "workflow" / "Snakefile")]
SLURM_PROFILE = ROOT / "workflow" / "profiles" / "slurm"
# The smoke experiment took 5 to 7.5 min on SLURM here, on 2 cores shared with other work (README).
SLURM_RUN_TIMEOUT_S = 1800

SMOKE = ("-j2", "--config", "experiment=smoke")  # README: bash tools/run-pipeline.sh --config experiment=smoke


def snakemake(workdir: Path, *args: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run([*SNAKEMAKE, "--directory", str(workdir), *args], env=env,
                          capture_output=True, text=True, timeout=900)


def interrupt_when(path_glob: str, workdir: Path, *args: str, env: dict[str, str]) -> str:
    """Start Snakemake and Ctrl-C it (SIGINT to its process group, as a terminal does) once a
    file matching ``path_glob`` exists; return its output."""
    log = workdir.parent / f"{workdir.name}-interrupted.log"
    with open(log, "w") as out:
        # A shell starts background commands with SIGINT ignored, and Python keeps an ignored
        # SIGINT ignored: restore the default, or a suite run in the background never interrupts
        proc = subprocess.Popen([*SNAKEMAKE, "--directory", str(workdir), *args], env=env, stdout=out,
                                stderr=subprocess.STDOUT, start_new_session=True,
                                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        try:
            deadline = time.monotonic() + 600
            while not [p for p in workdir.glob(path_glob) if not p.name.startswith(".")]:  # .name.tmp: atomic writes
                assert proc.poll() is None, f"Snakemake ended before {path_glob} appeared:\n{log.read_text()[-3000:]}"
                assert time.monotonic() < deadline, f"no {path_glob} after 600 s"
                time.sleep(0.2)
            os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C
            proc.wait(timeout=120)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    return log.read_text()


def resumed_smoke_run(work: Path) -> tuple[Path, dict[str, str]]:
    """``snakemake -j2 --config experiment=smoke`` in a scratch directory, interrupted with Ctrl-C
    mid-way and then run again, as a user would after a Ctrl-C (the default workflow profile
    must make that plain rerun complete the work)."""
    env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{work / 'mlflow.db'}", "MPLBACKEND": "Agg"}
    interrupted = interrupt_when("results/smoke/ae/bottleneck~*/*", work, *SMOKE, env=env)
    assert "Using workflow specific profile" in interrupted, interrupted[-3000:]
    assert list((work / "results/smoke/shards").glob("*.parquet")), interrupted[-3000:]  # some jobs finished,
    assert not (work / "results/smoke" / paths.REPORT).exists()  # but not all
    # the state the profile is for: under Snakemake's own defaults the plain rerun refuses to start
    bare = snakemake(work, "-n", "--workflow-profile", "none", "--config", "experiment=smoke", env=env)
    assert bare.returncode != 0 and "IncompleteFilesException" in bare.stdout + bare.stderr, bare.stderr[-3000:]
    done = snakemake(work, *SMOKE, env=env)
    assert done.returncode == 0, done.stderr[-4000:]
    assert (work / "results/smoke/planning/planning.md").is_file()  # the plan job's last output
    return work, env


def slurm_unavailable() -> str | None:
    """Why the SLURM tests cannot run here (no controller answers), or None."""
    try:
        preflight.check_slurm(timeout=15)
    except preflight.PreflightError as exc:
        return f"SLURM tests skipped: {exc}"
    return None


def tracking_server() -> tuple[str | None, str | None]:
    """(the tracking server's URI from AFF_TRACKING_SERVER, which ``tools/mlflow-server.sh``
    prints, None) when it answers; otherwise (None, why the tests that need it cannot run)."""
    uri = os.environ.get("AFF_TRACKING_SERVER")
    if not uri:
        return None, ("tracking server tests skipped: AFF_TRACKING_SERVER is not set "
                      "(bash tools/mlflow-server.sh start prints the line to export)")
    try:
        preflight.check_tracking_server(uri)
    except preflight.PreflightError as exc:
        return None, f"tracking server tests skipped: {exc}"
    return uri, None


@dataclass
class SlurmRun:
    """The smoke experiment through the SLURM profile, every run tracked on ``server``, started
    in the background under ``timeout -k`` (the plugin ignores SIGTERM while it waits for a
    status it never gets, so a hang must end in a kill)."""

    work: Path
    server: str
    began_ms: int  # when it was started: the server's runs of this run start later
    process: subprocess.Popen
    log: Path

    def finished(self) -> Path:
        """Its folder, once it has finished; fails the test if it failed or timed out."""
        code = self.process.wait()
        out = self.log.read_text()
        assert code not in (124, 137), f"timed out after {SLURM_RUN_TIMEOUT_S} s:\n{out[-4000:]}"
        assert code == 0, out[-4000:]
        return self.work

    def stop(self) -> None:
        """Kill it if it still runs (the suite ended, or failed, before reading it)."""
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()


def start_slurm_smoke_run(work: Path, server: str) -> SlurmRun:
    """``snakemake --workflow-profile workflow/profiles/slurm --config experiment=smoke
    overrides=[tracking=server]`` in ``work``, without waiting for it. Its jobs spend most of
    their time in SLURM's start-ups and status polls, so it overlaps well with the local run."""
    work.mkdir(parents=True, exist_ok=True)
    log = work.parent / f"{work.name}.log"
    began = int(time.time() * 1000)
    with open(log, "w") as out:
        process = subprocess.Popen(
            ["timeout", "-k", "15", str(SLURM_RUN_TIMEOUT_S), *SNAKEMAKE, "--directory", str(work),
             "--workflow-profile", str(SLURM_PROFILE), "--config", "experiment=smoke", "overrides=[tracking=server]"],
            env={**os.environ, "AFF_TRACKING_SERVER": server}, stdout=out, stderr=subprocess.STDOUT,
            start_new_session=True)
    return SlurmRun(work, server, began, process, log)
