"""What produced a result: bondbench's version and the versions of the packages that decide the numbers (written
into every log's ``versions`` metadata, a sweep's code key and ``bondbench --version``)."""

from __future__ import annotations

import platform
import sys
from functools import cache
from importlib import metadata

PACKAGES = ("bondbench", "mujoco", "numpy", "scipy", "numba", "mcap")  # the packages whose versions decide numbers


@cache
def version(package: str = "bondbench") -> str:
    """``package``'s version: the ``__version__`` of its module where the process has imported it already (the code
    that runs, and no metadata to read), else its installed distribution's; "not installed" if it has neither."""
    loaded = getattr(sys.modules.get(package), "__version__", None)
    if isinstance(loaded, str):
        return loaded
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "not installed"


def versions() -> dict[str, str]:
    """Python's version and each of :data:`PACKAGES`'."""
    return {"python": platform.python_version(), **{pkg: version(pkg) for pkg in PACKAGES}}
