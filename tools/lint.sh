#!/usr/bin/env bash
# Create the environment if needed, then the linters CI runs before the tests: ruff (its rules
# in pyproject.toml, [tool.ruff]) and Snakemake's own linter of the workflow.
set -euo pipefail
source "$(dirname "$0")/env.sh"
ruff check .
snakemake --lint                                         # the pipeline
snakemake --lint --config experiment=smoke study=smoke   # the study rule, included only for a study
