"""Shared test helpers, as fixtures."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import pytest

from bondbench.compare.registry import builtin, get
from bondbench.mjcf import model_path

LOADER_DIR = model_path("loader", "")
SOURCE = (LOADER_DIR / "loader.xml").read_text()

SceneMaker = Callable[..., Path]


def make_bad_scene(tmp_path: Path, *edits: tuple[str, str], name: str = "bad") -> Path:
    """A copy of the built-in scene whose loader.xml has each ``(old, new)`` text edit applied once."""
    text = SOURCE
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    (tmp_path / f"{name}_loader.xml").write_text(text)
    scene = (LOADER_DIR / "scene.xml").read_text().replace("loader.xml", f"{name}_loader.xml")
    path = tmp_path / f"{name}.xml"
    path.write_text(scene)
    return path


@pytest.fixture(scope="session")
def bad_scene() -> SceneMaker:
    """``bad_scene(tmp_path, (old, new), ..., name="bad")``: a loader scene with text edits (see make_bad_scene)."""
    return make_bad_scene


def kernel_cache_in_new_process(machine: str, scenario: str, kernels: tuple[str, ...]) -> tuple[int, int]:
    """Disk-cache hits and misses of ``fullbody.<machine>.loop``'s ``kernels`` in a fresh process running the first
    0.05 s of ``scenario`` on the full model, after this process has compiled (and cached) them."""
    get(machine).simulate(replace(builtin()[scenario], duration=0.05), "fullbody", None, None, poses=False)
    kernels_of = ", ".join(f"loop.{k}" for k in kernels)
    code = (f"from dataclasses import replace\nfrom bondbench.compare.registry import builtin, get\n"
            f"from bondbench.fullbody.{machine} import loop\n"
            f"get({machine!r}).simulate(replace(builtin()[{scenario!r}], duration=0.05), 'fullbody', None, None, "
            "poses=False)\n"
            f"print(sum(sum(f.stats.cache_hits.values()) for f in ({kernels_of},)),"
            f" sum(sum(f.stats.cache_misses.values()) for f in ({kernels_of},)))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    return int(out[0]), int(out[1])


@pytest.fixture(scope="session")
def kernel_cache() -> Callable[[str, str, tuple[str, ...]], tuple[int, int]]:
    """``kernel_cache(machine, scenario, kernels)``: see :func:`kernel_cache_in_new_process`."""
    return kernel_cache_in_new_process
