# Sourced by tools/run-pipeline.sh and tools/run-tests.sh: makes sure the project's
# virtual environment exists and is current, then puts it first on PATH.
#   AFF_VENV         where the environment lives (default: <project>/.venv; a relative path is
#                    relative to the current folder)
#   AFF_PYTHON       interpreter to build it with (default: python3.11, else python3)
#   AFF_LOCK         the exact lock to install (default: <project>/requirements.lock, written
#                    by tools/lock.sh). On a machine whose /opt/wheels holds the CPU torch
#                    wheel it pins, every package is installed as pinned and hash-checked,
#                    and nothing else stays in the environment. Elsewhere the same pins act
#                    as constraints (torch as the same release from PyPI, without "+cpu").
#                    Set it empty to resolve pyproject.toml's ranges instead.
#   AFF_WHEELS       the folder that may hold that torch wheel (default: /opt/wheels)
#   AFF_CONSTRAINTS  only with AFF_LOCK empty: pip constraints file; default:
#                    constraints/this-machine.txt on a machine whose disk holds the CPU torch
#                    wheel it pins, none elsewhere
# CDPATH empty and cd's output dropped: with CDPATH set, cd prints the folder it went to
AFF_ROOT=$(CDPATH= cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.." >/dev/null && pwd)
AFF_VENV=${AFF_VENV:-$AFF_ROOT/.venv}
# relative to where the caller is: this file cds to the project before it returns
case $AFF_VENV in /*) ;; *) AFF_VENV=$PWD/$AFF_VENV ;; esac

# The set-up runs in a subshell with strict options of its own: this file is sourced, also into
# an interactive shell (README, "On a SLURM cluster"), whose options it leaves as they were and
# which a failed set-up must not close. (Not as the condition of an `if` or an `||`: bash
# ignores `set -e` there, down into the subshell.)
(
    set -euo pipefail
    AFF_LOCK=${AFF_LOCK-$AFF_ROOT/requirements.lock}
    _aff_wheels=${AFF_WHEELS:-/opt/wheels}
    _aff_local_torch=""
    compgen -G "$_aff_wheels/torch-2.13.0+cpu-*.whl" >/dev/null && _aff_local_torch=yes

    _aff_mode=ranges
    if [ -n "$AFF_LOCK" ]; then
        AFF_CONSTRAINTS=""
        _aff_mode=lock-constraints
        [ -z "$_aff_local_torch" ] || _aff_mode=lock-exact
    elif [ -z "${AFF_CONSTRAINTS+set}" ]; then
        AFF_CONSTRAINTS=${_aff_local_torch:+$AFF_ROOT/constraints/this-machine.txt}
    fi

    _aff_is_311() { "$1" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; }
    _aff_python=${AFF_PYTHON:-$(command -v python3.11 || command -v python3 || true)}
    if [ -z "$_aff_python" ] || ! command -v "$_aff_python" >/dev/null; then
        echo "aff needs Python 3.11, and ${_aff_python:-neither python3.11 nor python3} is no interpreter" \
             "on this machine. Set AFF_PYTHON to a 3.11 interpreter." >&2
        exit 1
    fi
    if ! _aff_is_311 "$_aff_python"; then
        echo "aff needs Python 3.11 (pybullet wheels stop at 3.11, Snakemake needs >= 3.11);" \
             "$_aff_python is $("$_aff_python" --version 2>&1). Set AFF_PYTHON to a 3.11 interpreter." >&2
        exit 1
    fi

    # Reinstall whenever the dependency declarations (pyproject.toml, the lock or the
    # constraints) or the way of installing them change, not on every run.
    _aff_want=$( { echo "$_aff_mode"; cat "$AFF_ROOT/pyproject.toml" ${AFF_LOCK:+"$AFF_LOCK"} \
        ${AFF_CONSTRAINTS:+"$AFF_CONSTRAINTS"}; } | sha256sum | cut -d' ' -f1)
    _aff_stamp=$AFF_VENV/.aff-installed
    if [ ! -x "$AFF_VENV/bin/python" ] || [ "$(cat "$_aff_stamp" 2>/dev/null)" != "$_aff_want" ]; then
        echo "aff: setting up the environment in $AFF_VENV ($_aff_mode) ..." >&2
        if [ -x "$AFF_VENV/bin/python" ] && ! _aff_is_311 "$AFF_VENV/bin/python"; then
            echo "aff: $AFF_VENV was made with $("$AFF_VENV/bin/python" --version 2>&1), not Python 3.11;" \
                 "remove it (rm -rf $AFF_VENV) to have it made again, or set AFF_VENV elsewhere" >&2
            exit 1
        fi
        # a venv whose making was interrupted has its python but no pip: made again, from empty
        if [ ! -x "$AFF_VENV/bin/python" ]; then
            "$_aff_python" -m venv "$AFF_VENV"
        elif ! "$AFF_VENV/bin/python" -m pip --version >/dev/null 2>&1; then
            "$_aff_python" -m venv --clear "$AFF_VENV"
        fi
        _aff_pip=("$AFF_VENV/bin/python" -m pip --disable-pip-version-check)
        rm -f "$_aff_stamp"
        case $_aff_mode in
        lock-exact)
            # Every package at its pinned version and hash (torch from the disk wheel), then aff
            # itself without touching them, then away with whatever the lock does not list.
            "${_aff_pip[@]}" install --quiet --require-hashes --no-deps --find-links "$_aff_wheels" -r "$AFF_LOCK"
            "${_aff_pip[@]}" install --quiet --no-deps --no-build-isolation --no-index -e "$AFF_ROOT[dev]"
            "$AFF_VENV/bin/python" - "$AFF_LOCK" <<'PY'
import re, subprocess, sys
from importlib.metadata import distributions, requires, version
from packaging.requirements import Requirement
norm = lambda name: re.sub(r"[-_.]+", "-", name).lower()
locked = {norm(n) for n in re.findall(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==", open(sys.argv[1]).read(), re.M)}
extra = sorted({norm(d.metadata["Name"]) for d in distributions()} - locked - {"pip", "aff"})
if extra:
    print("aff: removing packages the lock does not list:", *extra, file=sys.stderr)
    subprocess.check_call([sys.executable, "-m", "pip", "uninstall", "--quiet", "--yes", *extra])
# A lock older than pyproject.toml (a dependency added, a range moved) fails here, loudly.
stale = []
for req in map(Requirement, requires("aff")):
    if req.marker is None or req.marker.evaluate({"extra": "dev"}):
        try:
            ok = req.specifier.contains(version(req.name), prereleases=True)
        except Exception:
            ok = False
        stale += [] if ok else [str(req)]
broken = subprocess.run([sys.executable, "-m", "pip", "check"], capture_output=True, text=True)
if stale or broken.returncode:
    print("aff:", sys.argv[1], "does not satisfy pyproject.toml (run bash tools/lock.sh):",
          *stale, broken.stdout if broken.returncode else "", file=sys.stderr)
    sys.exit(1)
PY
            ;;
        lock-constraints)
            # No CPU torch wheel on disk: the lock's versions as constraints, without hashes (the
            # platform may need other files or extra packages, e.g. torch's CUDA libraries).
            sed -n 's/^\([A-Za-z0-9][^ =]*==[^ ;\\]*\).*/\1/p' "$AFF_LOCK" | sed 's/^\(torch==[^+]*\)+cpu$/\1/' \
                > "$AFF_VENV/aff-lock-constraints.txt"
            "${_aff_pip[@]}" install --quiet -c "$AFF_VENV/aff-lock-constraints.txt" -e "$AFF_ROOT[dev]"
            ;;
        ranges)
            "${_aff_pip[@]}" install --quiet ${AFF_CONSTRAINTS:+-c "$AFF_CONSTRAINTS"} -e "$AFF_ROOT[dev]"
            ;;
        esac
        echo "$_aff_want" > "$_aff_stamp"
    fi
)
if [ $? -ne 0 ]; then   # a caller under its own `set -e` has exited already, as it asked
    echo "aff: the environment in $AFF_VENV could not be set up (see above)" >&2
    return 1 2>/dev/null || exit 1
fi

export PATH="$AFF_VENV/bin:$PATH"
# Matplotlib must never look for a display (headless machines, CI).
export MPLBACKEND=Agg
# Some machines (these among them) set PYTHONDONTWRITEBYTECODE. Then no job keeps aff's compiled
# modules, and pytest keeps none of its rewritten test modules: each test worker rewrote all 52
# again, about 1.8 s of its collection.
unset PYTHONDONTWRITEBYTECODE
cd "$AFF_ROOT"
