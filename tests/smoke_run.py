"""The smoke experiment through Snakemake as the README runs it, shared by the tests that read
a whole run: the pipeline tests and the SLURM tests, whose reference is this same local run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from aff import paths

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "workflow" / "Snakefile")]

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
