"""Planar motion of the articulated loader (kinematic, no slip) and the terrain under each wheel along the path.

The rear axle centre moves at the commanded speed V along the rear-frame heading psi; with the articulation
pin lr ahead of it and the front axle lf ahead of the pin, no lateral slip at either axle gives
``dpsi/dt = (V sin(alpha) - lf dalpha/dt) / (lr cos(alpha) + lf)``. The front frame heads psi + alpha.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bondbench.mjcf.names import WHEELS
from bondbench.mjcf.terrain import Bump, terrain_height

from .loader_params import LoaderParams


@dataclass(frozen=True)
class Path2D:
    """Rear-axle centre (m, world), rear-frame heading (rad) and wheel centres (x, y) (m, world) on the grid."""

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    wheels: dict[str, tuple[np.ndarray, np.ndarray]]


def _cumulative(rate: np.ndarray, h: float) -> np.ndarray:
    """Trapezoidal running integral from 0."""
    out = np.zeros_like(rate)
    np.cumsum(0.5 * h * (rate[1:] + rate[:-1]), out=out[1:])
    return out


def path(p: LoaderParams, speed: np.ndarray, artic: np.ndarray, h: float) -> Path2D:
    """Integrate the articulated-steering kinematics for ``speed`` (m/s) and ``artic`` (rad) sampled every h s."""
    rate = np.gradient(artic, h) if len(artic) > 1 else np.zeros_like(artic)
    yaw = _cumulative((speed * np.sin(artic) - p.lf * rate) / (p.lr * np.cos(artic) + p.lf), h)
    x = p.rear_frame_origin[0] + _cumulative(speed * np.cos(yaw), h)
    y = p.rear_frame_origin[1] + _cumulative(speed * np.sin(yaw), h)
    front = yaw + artic
    px, py = x + p.lr * np.cos(yaw), y + p.lr * np.sin(yaw)
    fx, fy = px + p.lf * np.cos(front), py + p.lf * np.sin(front)
    wheels = {}
    for w in WHEELS:
        side = p.track if w[1] == "l" else -p.track
        cx, cy, heading = (fx, fy, front) if w[0] == "f" else (x, y, yaw)
        wheels[w] = (cx - side * np.sin(heading), cy + side * np.cos(heading))
    return Path2D(x, y, yaw, wheels)


def road(bumps: Sequence[Bump], track: Path2D, h: float) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Terrain height (m) under each wheel and its rate along the path (m/s, central differences)."""
    height = {w: terrain_height(bumps, *track.wheels[w]) for w in WHEELS}
    rate = {w: np.gradient(z, h) if len(z) > 1 else np.zeros_like(z) for w, z in height.items()}
    return height, rate
