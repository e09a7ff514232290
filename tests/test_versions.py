"""The software versions a summary and a shard record."""

import platform

import numpy as np

import aff
from aff.versions import environment, package_versions


def test_environment_lists_python_and_the_installed_packages():
    found = dict(environment())
    assert found["python"] == platform.python_version()
    assert found["numpy"] == np.__version__
    assert found["aff"] == aff.__version__
    names = [name for name, _ in environment()[2:]]
    assert names == sorted(names, key=str.lower) and len(names) == len(set(names))


def test_a_shard_records_the_simulators_packages():
    assert package_versions() == {"aff": aff.__version__, "pybullet": dict(environment())["pybullet"],
                                  "numpy": np.__version__, "pyarrow": dict(environment())["pyarrow"]}
