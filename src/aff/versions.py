"""The software a result was made with: Python, the platform and the installed packages."""

from __future__ import annotations

import importlib.metadata
import platform

import aff

SIMULATOR_PACKAGES = ("pybullet", "numpy", "pyarrow")  # what a shard's metadata records


def package_versions(names=SIMULATOR_PACKAGES) -> dict[str, str]:
    """aff's version and those of ``names``."""
    return {"aff": aff.__version__, **{n: importlib.metadata.version(n) for n in names}}


def environment() -> list[tuple[str, str]]:
    """(name, version) of Python, the platform and every installed distribution, by name."""
    installed = {d.metadata["Name"]: d.version for d in importlib.metadata.distributions() if d.metadata["Name"]}
    return [("python", platform.python_version()), ("platform", platform.platform()),
            *sorted(installed.items(), key=lambda item: item[0].lower())]
