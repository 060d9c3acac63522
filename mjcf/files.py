"""Opening MJCF files with one-line errors, for every package that compiles a model."""

from __future__ import annotations

from pathlib import Path

import mujoco

from .errors import ModelFileError


def require_file(path: str | Path) -> Path:
    """``path`` as a Path; a directory or a missing file raises :class:`ModelFileError`."""
    path = Path(path)
    if path.is_dir():
        raise ModelFileError(f"{path}: is a directory, not an MJCF file")
    if not path.is_file():
        raise ModelFileError(f"{path}: no such MJCF file")
    return path


def one_line(err: Exception) -> str:
    """MuJoCo's (multi-line) error message on one line."""
    return " ".join(str(err).split())


def compile_file(path: str | Path) -> mujoco.MjModel:
    """Compile an MJCF file; a missing file or a parse/compile error raises :class:`ModelFileError`."""
    path = require_file(path)
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as err:
        raise ModelFileError(f"{path}: {one_line(err)}") from None
