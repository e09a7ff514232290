# Sourced by tools/run-pipeline.sh and tools/run-tests.sh: makes sure the project's
# virtual environment exists and is current, then puts it first on PATH.
#   AFF_VENV         where the environment lives (default: <project>/.venv)
#   AFF_PYTHON       interpreter to build it with (default: python3.11, else python3)
#   AFF_CONSTRAINTS  pip constraints file; default: constraints/this-machine.txt on a
#                    machine whose disk holds the CPU torch wheel it pins, none elsewhere
set -euo pipefail

AFF_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
AFF_VENV=${AFF_VENV:-$AFF_ROOT/.venv}

if [ -z "${AFF_CONSTRAINTS+set}" ]; then
    AFF_CONSTRAINTS=""
    if compgen -G "/opt/wheels/torch-2.13.0+cpu-*.whl" >/dev/null; then
        AFF_CONSTRAINTS=$AFF_ROOT/constraints/this-machine.txt
    fi
fi

_aff_python=${AFF_PYTHON:-$(command -v python3.11 || command -v python3)}
if ! "$_aff_python" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
    echo "aff needs Python 3.11 (pybullet wheels stop at 3.11, Snakemake needs >= 3.11);" \
         "$_aff_python is $("$_aff_python" --version 2>&1). Set AFF_PYTHON to a 3.11 interpreter." >&2
    exit 1
fi

# Reinstall whenever the dependency declarations change, not on every run.
_aff_want=$(cat "$AFF_ROOT/pyproject.toml" ${AFF_CONSTRAINTS:+"$AFF_CONSTRAINTS"} | sha256sum | cut -d' ' -f1)
_aff_stamp=$AFF_VENV/.aff-installed
if [ ! -x "$AFF_VENV/bin/python" ] || [ "$(cat "$_aff_stamp" 2>/dev/null)" != "$_aff_want" ]; then
    echo "aff: setting up the environment in $AFF_VENV ..." >&2
    [ -x "$AFF_VENV/bin/python" ] || "$_aff_python" -m venv "$AFF_VENV"
    "$AFF_VENV/bin/python" -m pip install --quiet ${AFF_CONSTRAINTS:+-c "$AFF_CONSTRAINTS"} -e "$AFF_ROOT[dev]"
    echo "$_aff_want" > "$_aff_stamp"
fi

export PATH="$AFF_VENV/bin:$PATH"
# Matplotlib must never look for a display (headless machines, CI).
export MPLBACKEND=Agg
cd "$AFF_ROOT"
