# Conda environment for `snakemake --sdm conda`: Python 3.11 plus this project from PyPI
# dependencies (pyproject.toml). Paths in the pip section are relative to this file.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
