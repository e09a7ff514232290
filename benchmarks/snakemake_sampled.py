"""Snakemake with every job's benchmark sampled every 0.5 s, not only its first 15 s.

Snakemake samples a job's processes every 0.5 s for its first 30 samples, then every 30 s
(``snakemake.benchmark``), and a job's ``cpu_time`` is its processes' CPU seconds at the last
sample: a job longer than 15 s loses up to 30 s of its CPU time at its end. Run the workflow
through this to time jobs of any length to half a second (the growth measurement of
benchmarks/bench_growth.py); arguments are Snakemake's:

    python benchmarks/snakemake_sampled.py -j1 --config overrides='[...]'
"""

import sys

import snakemake.benchmark as benchmark
from snakemake.cli import main

# the interval is a default argument of the context manager's function, bound when it was defined
benchmark.benchmarked.__wrapped__.__defaults__ = (None, None, benchmark.BENCHMARK_INTERVAL_SHORT)

if __name__ == "__main__":
    if "-h" in sys.argv or "--help" in sys.argv:
        print(__doc__)  # what this wrapper does, before Snakemake's own options
    sys.exit(main())
