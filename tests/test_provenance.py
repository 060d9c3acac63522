"""The versions written into logs and sweep keys: the running modules' own, else the installed metadata."""

from importlib import metadata

import mujoco
import numpy as np

from bondbench.compare.provenance import PACKAGES, version, versions


def test_a_loaded_module_reports_its_own_version():
    assert version("numpy") == np.__version__
    assert version("mujoco") == mujoco.__version__


def test_bondbench_has_no_module_version_and_reads_its_distribution():
    assert version("bondbench") == metadata.version("bondbench")


def test_a_missing_package_is_named_not_installed():
    assert version("bondbench-no-such-package") == "not installed"


def test_versions_name_python_and_every_package():
    out = versions()
    assert list(out) == ["python", *PACKAGES] and all(isinstance(v, str) and v for v in out.values())
