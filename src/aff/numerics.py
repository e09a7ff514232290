"""The same floating-point code paths on every x86-64 CPU with AVX2, so a run's results are the same bytes there.

numpy, OpenBLAS, torch's own kernels and MKL each pick their vector code for the CPU at run
time, and the paths round differently: on this project's machines (AVX2) a torch matrix
product differs in its last bits once ATen is kept to its scalar kernels, so the autoencoder,
and with it the categories, the tables and the plans, would differ on a machine whose torch
picks AVX-512 (README, "Reproducible across machines"). Each library has a switch that keeps
it to one path; ``pin`` sets them to the AVX2 paths, which every such CPU has:

- ``ATEN_CPU_CAPABILITY=avx2``: torch's own kernels;
- ``MKL_CBWR=AVX2``: MKL's conditional numerical reproducibility, torch's BLAS;
- ``NPY_DISABLE_CPU_FEATURES``: numpy's AVX-512 loops (sorting and math functions);
- ``OPENBLAS_CORETYPE=Haswell``: numpy's and scipy's BLAS kernels.

Each is read when its library loads, so ``pin`` must run before numpy or torch is imported:
``aff/__init__.py`` calls it, and the Snakefile's jobs and the tests' workers inherit the
variables. A variable already set is left as it is; so is a CPU without AVX2 and FMA, or
one that is not x86-64, where these paths do not exist.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping

PINS = {
    "ATEN_CPU_CAPABILITY": "avx2",
    "MKL_CBWR": "AVX2",
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    "OPENBLAS_CORETYPE": "Haswell",
}
_NEEDED_FLAGS = {"avx2", "fma"}


def has_avx2(cpuinfo: str | None = None) -> bool:
    """Whether this is an x86-64 CPU with AVX2 and FMA (Linux's ``/proc/cpuinfo`` flags)."""
    if cpuinfo is None:
        if not hasattr(os, "uname") or os.uname().machine not in ("x86_64", "AMD64"):
            return False
        try:
            with open("/proc/cpuinfo") as f:
                cpuinfo = f.read()
        except OSError:
            return False
    for line in cpuinfo.splitlines():
        if line.startswith("flags"):
            return _NEEDED_FLAGS <= set(line.split(":", 1)[1].split())
    return False


def pin(environ: MutableMapping[str, str] = os.environ, cpuinfo: str | None = None) -> dict[str, str]:
    """Set the variables of ``PINS`` that ``environ`` lacks, on a CPU with AVX2; returns those set."""
    if not has_avx2(cpuinfo):
        return {}
    added = {k: v for k, v in PINS.items() if k not in environ}
    environ.update(added)
    return added
