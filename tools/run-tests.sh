#!/usr/bin/env bash
# Create the environment if needed, then run the test suite. Extra arguments go to pytest.
set -euo pipefail
source "$(dirname "$0")/env.sh"
exec python -m pytest "$@"
