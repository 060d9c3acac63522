"""The ``bondbench`` console script: :func:`.cli.main`, with MuJoCo's OpenGL left unloaded by every command that
draws nothing through it (loading it costs a start-up 50-70 ms, measured with ``farm-bench``)."""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping

DRAWING = ("render",)  # the commands that draw through MuJoCo's OpenGL context (an offscreen video)


def gl_backend(argv: list[str], environ: Mapping[str, str]) -> str | None:
    """The ``MUJOCO_GL`` to set before MuJoCo is imported for command line ``argv``: "disable" for a command that
    draws nothing, None (leave it) for one that draws or where the user has chosen a backend."""
    if "MUJOCO_GL" in environ or any(arg in DRAWING for arg in argv[:1]):
        return None
    return "disable"


def main() -> int:
    backend = gl_backend(sys.argv[1:], os.environ)
    if backend is not None:
        os.environ["MUJOCO_GL"] = backend  # child processes (validate's and sweep's workers) draw nothing either
    from .cli import main as cli_main  # noqa: PLC0415 - after MUJOCO_GL is decided

    return cli_main()
