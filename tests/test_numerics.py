"""aff.numerics: the CPU's vector code pinned to its AVX2 paths, before numpy and torch load."""

import os
import subprocess
import sys

from aff import numerics

AVX2_CPU = "processor\t: 0\nflags\t\t: fpu sse sse2 avx fma avx2 bmi2\n"
OLD_CPU = "processor\t: 0\nflags\t\t: fpu sse sse2 sse4_2 avx\n"


def test_pins_only_what_is_unset_and_only_on_a_cpu_with_avx2():
    env = {"MKL_CBWR": "COMPATIBLE"}
    added = numerics.pin(env, cpuinfo=AVX2_CPU)
    assert env["MKL_CBWR"] == "COMPATIBLE" and "MKL_CBWR" not in added  # a user's own setting stays
    assert added == {k: v for k, v in numerics.PINS.items() if k != "MKL_CBWR"}
    assert env["ATEN_CPU_CAPABILITY"] == "avx2" and env["OPENBLAS_CORETYPE"] == "Haswell"
    old = {}
    assert numerics.pin(old, cpuinfo=OLD_CPU) == {} and old == {}  # no AVX2: nothing to pin to
    assert not numerics.has_avx2("processor\t: 0\n")  # no flags line at all


def test_importing_aff_pins_before_numpy_and_torch_load():
    env = {k: v for k, v in os.environ.items() if k not in numerics.PINS}
    code = ("import aff, os, sys; assert 'numpy' not in sys.modules and 'torch' not in sys.modules; "
            "print('|'.join(os.environ.get(k, '-') for k in sorted(aff.numerics.PINS)))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    expected = [numerics.PINS[k] if numerics.has_avx2() else "-" for k in sorted(numerics.PINS)]
    assert out.strip().split("|") == expected
