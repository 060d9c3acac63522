"""Terrain shared by both loader models: bumps on flat ground (z = 0), as plain data.

The full model turns each bump into collision geometry (see ``bondbench.fullbody.loader``); the reduced model
evaluates :func:`terrain_height` under each wheel.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bondbench.mjcf.errors import BondbenchError

SHAPES = ("halfsine", "block")
# Facets along x of the full model's half-sine bump mesh, and so the reduced model's profile vertices: chord
# error H (1 - cos(pi / 64)) = 0.12 % of the bump's height.
HALFSINE_SEGMENTS = 32


@dataclass(frozen=True)
class Bump:
    """A bump on flat ground.

    ``x``, ``y``: world centre (m); ``length`` along x, ``width`` along y, ``height`` (m);
    ``shape``: ``"halfsine"`` (z = height * sin(pi * (x - x0) / length) along x, constant across y) or
    ``"block"`` (a box of that height).
    """

    x: float
    y: float
    length: float
    width: float
    height: float
    shape: str = "halfsine"

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise BondbenchError(f"Bump at x = {self.x} m: unknown shape {self.shape!r} (use one of {SHAPES})")
        if self.length <= 0 or self.width <= 0 or self.height <= 0:
            raise BondbenchError(f"Bump at x = {self.x} m: length, width and height must be > 0")


def terrain_height(bumps: Sequence[Bump], x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
    """Ground height (m) at world points ``(x, y)`` (broadcast together); overlapping bumps take the highest."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    z = np.zeros(x.shape)
    for b in bumps:
        u = (x - b.x) / b.length + 0.5  # 0..1 along the bump
        inside = (u >= 0.0) & (u <= 1.0) & (np.abs(y - b.y) <= 0.5 * b.width)
        h = b.height * np.sin(np.pi * u) if b.shape == "halfsine" else np.full(x.shape, b.height)
        z = np.maximum(z, np.where(inside, h, 0.0))
    return z
