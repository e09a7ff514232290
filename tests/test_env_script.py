"""tools/env.sh is sourced, also into an interactive shell (README, "On a SLURM cluster"): it
must leave that shell's options alone, and a failed set-up must not close it."""

import subprocess
from pathlib import Path

ENV_SH = Path(__file__).resolve().parents[1] / "tools" / "env.sh"


def _bash(script: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-c", script], capture_output=True, text=True, cwd="/",
                          env={"PATH": "/usr/bin:/bin", **env})


def test_a_failed_set_up_returns_to_the_sourcing_shell_with_its_options_unchanged():
    # /bin/false is no Python 3.11, so the set-up stops at its first check, before installing anything
    done = _bash(f'source {ENV_SH}; echo "status $?"; echo "options $-"; false; echo "still here"',
                 AFF_PYTHON="/bin/false")
    assert done.returncode == 0
    assert "status 1" in done.stdout and "still here" in done.stdout
    options = done.stdout.split("options ", 1)[1].split()[0]
    assert "e" not in options and "u" not in options
    assert "aff needs Python 3.11" in done.stderr and "could not be set up" in done.stderr


def test_a_script_under_set_e_stops_where_the_set_up_fails():
    done = _bash(f"set -e; source {ENV_SH}; echo reached", AFF_PYTHON="/bin/false")
    assert done.returncode != 0
    assert "reached" not in done.stdout


def test_a_cdpath_of_the_sourcing_shell_does_not_change_where_the_project_is():
    # with CDPATH set, cd prints the folder it went to; env.sh must not take that as its root
    done = _bash(f"cd {ENV_SH.parents[1]}; source tools/env.sh", AFF_PYTHON="/bin/false", CDPATH="/usr:.")
    assert f"the environment in {ENV_SH.parents[1]}/.venv could not be set up" in done.stderr
