#!/usr/bin/env bash
# Refresh requirements.lock, the exact environment tools/env.sh installs: every package,
# transitive ones included, pinned with its sha256 hashes, for Python 3.11 on Linux x86_64
# with the CPU torch wheel these machines hold (constraints/this-machine.txt).
#
#   bash tools/lock.sh                           # keep every pin, add/drop only what pyproject.toml changed
#   bash tools/lock.sh --upgrade                 # re-resolve everything to the newest allowed versions
#   bash tools/lock.sh --upgrade-package mlflow  # move one package (and what it needs)
#
# Extra arguments go to pip-compile. Run it on a build machine (it needs the torch wheel in
# /opt/wheels) and commit what it writes: requirements.lock, and environment.yml plus
# workflow/envs/aff.yaml (conda), which it regenerates with the same pins. The next
# tools/env.sh reinstalls from the new lock.
set -euo pipefail

root=$(CDPATH= cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.." >/dev/null && pwd)
cd "$root"

python=${AFF_PYTHON:-$(command -v python3.11 || command -v python3)}
if ! "$python" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
    echo "tools/lock.sh needs Python 3.11 (set AFF_PYTHON)" >&2
    exit 1
fi
if ! compgen -G "/opt/wheels/torch-2.13.0+cpu-*.whl" >/dev/null; then
    echo "tools/lock.sh: no /opt/wheels/torch-2.13.0+cpu-*.whl here; the lock pins that CPU wheel," \
         "so refresh it on a build machine" >&2
    exit 1
fi

# pip-compile in a throwaway environment, its own version pinned so the lock's format is stable.
tools=$(mktemp -d)
trap 'rm -rf "$tools"' EXIT
"$python" -m venv "$tools"
"$tools/bin/python" -m pip install --quiet --disable-pip-version-check "pip==26.3" "pip-tools==7.7.0"

# The previous requirements.lock is pip-compile's starting point: its pins stay unless
# pyproject.toml no longer allows them or --upgrade / --upgrade-package says otherwise.
CUSTOM_COMPILE_COMMAND="bash tools/lock.sh" \
"$tools/bin/pip-compile" --quiet \
    --extra dev \
    --constraint constraints/this-machine.txt \
    --find-links /opt/wheels \
    --generate-hashes --allow-unsafe --strip-extras \
    --no-emit-index-url --no-emit-find-links --no-emit-trusted-host \
    --output-file requirements.lock \
    "$@" pyproject.toml

# The conda files take their versions from the lock, so the lock is the one place they live.
"$python" "$root/tools/lock_to_conda.py"
