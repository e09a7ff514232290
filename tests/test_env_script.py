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


def _fake_python(path: Path, version: str = "3.11.9", pip: bool = True) -> Path:
    """An executable that answers env.sh's questions as a Python of ``version`` would, and logs
    every other call (``-m venv ...``) to ``<path>.log`` and fails it, so nothing is installed."""
    is_311 = 0 if version.startswith("3.11.") else 1
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"""#!/bin/bash
case "$1 $2" in
  "-c "*) exit {is_311} ;;
  "--version "*) echo "Python {version}"; exit 0 ;;
  "-m pip") exit {0 if pip else 1} ;;
esac
echo "$@" >> "{path}.log"; exit 1
""")
    path.chmod(0o755)
    return path


def test_a_relative_venv_is_relative_to_where_the_caller_is(tmp_path):
    done = _bash(f"cd {tmp_path}; source {ENV_SH}", AFF_PYTHON="/bin/false", AFF_VENV="here/venv")
    assert f"the environment in {tmp_path}/here/venv could not be set up" in done.stderr


def test_a_missing_interpreter_is_named_as_such():
    done = _bash(f"source {ENV_SH}", AFF_PYTHON="/nowhere/python3.11")
    assert "aff needs Python 3.11, and /nowhere/python3.11 is no interpreter on this machine" in done.stderr
    assert "No such file" not in done.stderr


def test_a_venv_made_with_another_python_is_refused_and_left_alone(tmp_path):
    venv_python = _fake_python(tmp_path / "venv/bin/python", version="3.12.1")
    done = _bash(f"source {ENV_SH}", AFF_PYTHON=str(_fake_python(tmp_path / "py311")), AFF_VENV=str(tmp_path / "venv"))
    assert f"{tmp_path}/venv was made with Python 3.12.1, not Python 3.11; remove it" in done.stderr
    assert venv_python.is_file() and not (tmp_path / "py311.log").exists()  # nothing made or installed


def test_a_venv_whose_making_was_interrupted_is_made_again(tmp_path):
    _fake_python(tmp_path / "venv/bin/python", pip=False)  # python there, pip not yet
    python = _fake_python(tmp_path / "py311")
    _bash(f"source {ENV_SH}", AFF_PYTHON=str(python), AFF_VENV=str(tmp_path / "venv"))
    assert (tmp_path / "py311.log").read_text().split() == ["-m", "venv", "--clear", str(tmp_path / "venv")]
