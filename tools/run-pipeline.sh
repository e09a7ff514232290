#!/usr/bin/env bash
# Create the environment if needed, then run the whole pipeline on 2 cores.
# Extra arguments go to Snakemake, e.g.  --config experiment=smoke
set -euo pipefail
source "$(dirname "$0")/env.sh"
exec snakemake -j2 "$@"
