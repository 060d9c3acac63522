"""Planar motion of the articulated loader (kinematic, no slip) and the effective road under each wheel along the path.

The rear axle centre moves at the commanded speed V along the rear-frame heading psi; with the articulation
pin lr ahead of it and the front axle lf ahead of the pin, no lateral slip at either axle gives
``dpsi/dt = (V sin(alpha) - lf dalpha/dt) / (lr cos(alpha) + lf)``. The front frame heads psi + alpha.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from bondbench.mjcf.names import WHEELS

from .envelope import Profiles, envelope
from .loads import backward
from .params import LoaderParams


@dataclass(frozen=True)
class Path2D:
    """Rear-axle centre (m, world), rear-frame heading (rad) and wheel centres (x, y) (m, world) on the grid."""

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    wheels: dict[str, tuple[np.ndarray, np.ndarray]]


def path(
    p: LoaderParams,
    speed: np.ndarray,
    artic: np.ndarray,
    artic_rate: np.ndarray,
    h: float,
    start: tuple[float, ...] | None = None,
) -> Path2D:
    """Integrate the articulated-steering kinematics for ``speed`` (m/s), ``artic`` (rad) and its rate
    ``artic_rate`` (rad/s) sampled every h s (trapezoidal rule) from ``start``: x, y (m) and yaw (rad) at the first
    sample (None: the rear frame's origin heading along x)."""
    out = np.empty((11, len(speed)))
    x0, y0, yaw0 = start if start is not None else (*p.rear_frame_origin[:2], 0.0)
    _integrate(np.ascontiguousarray(speed), np.ascontiguousarray(artic), np.ascontiguousarray(artic_rate), h, p.lr,
               p.lf, p.track, x0, y0, yaw0, out)  # fmt: skip
    wheels = {w: (out[3 + 2 * k], out[4 + 2 * k]) for k, w in enumerate(WHEELS)}
    return Path2D(out[0], out[1], out[2], wheels)


@njit(cache=True)
def _integrate(speed, artic, artic_rate, h, lr, lf, track, x0, y0, yaw0, out) -> None:
    """Rows of ``out``: x, y, yaw, then (x, y) of the wheels fl, fr, rl, rr; the yaw rate at each sample from that
    sample alone."""
    n = speed.shape[0]
    x, y, yaw, last = x0, y0, yaw0, 0.0
    for k in range(n):
        now = (speed[k] * math.sin(artic[k]) - lf * artic_rate[k]) / (lr * math.cos(artic[k]) + lf)
        if k > 0:
            step = 0.5 * h
            yaw_new = yaw + step * (last + now)
            x += step * (speed[k - 1] * math.cos(yaw) + speed[k] * math.cos(yaw_new))
            y += step * (speed[k - 1] * math.sin(yaw) + speed[k] * math.sin(yaw_new))
            yaw = yaw_new
        last = now
        front = yaw + artic[k]
        fx = x + lr * math.cos(yaw) + lf * math.cos(front)
        fy = y + lr * math.sin(yaw) + lf * math.sin(front)
        out[0, k], out[1, k], out[2, k] = x, y, yaw
        for j, (cx, cy, heading, side) in enumerate(
            ((fx, fy, front, track), (fx, fy, front, -track), (x, y, yaw, track), (x, y, yaw, -track))
        ):
            out[3 + 2 * j, k] = cx - side * math.sin(heading)
            out[4 + 2 * j, k] = cy + side * math.cos(heading)


def road(
    profiles: Profiles,
    track: Path2D,
    h: float,
    radius: dict[str, float],
    compression: dict[str, float],
    start: dict[str, tuple[float, float]] | None = None,
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Effective road height (m) under each wheel (see :mod:`.loader_envelope`) for its tyre ``radius`` and
    static ``compression`` (m), and its rate along the path (m/s, causal differences, :func:`.loads.backward`);
    zero without bumps. ``start``: each wheel's effective road (m) two and one samples before the first (None:
    none, a flat start), the search starting from the second."""
    n = len(track.x)
    if not len(profiles.x):
        zero = np.zeros(n)
        return dict.fromkeys(WHEELS, zero), dict.fromkeys(WHEELS, zero)
    xs = np.stack([track.wheels[w][0] for w in WHEELS])
    ys = np.stack([track.wheels[w][1] for w in WHEELS])
    z, rate = np.empty((len(WHEELS), n)), np.empty((len(WHEELS), n))
    radii = np.array([radius[w] for w in WHEELS])
    depths = np.array([compression[w] for w in WHEELS])
    before = np.array([start[w] if start else (math.nan, math.nan) for w in WHEELS])
    _roads(profiles.x, profiles.z, profiles.y_low, profiles.y_high, xs, ys, radii, depths, h, before, z, rate)
    return dict(zip(WHEELS, z, strict=True)), dict(zip(WHEELS, rate, strict=True))


@njit(cache=True)
def _roads(px, pz, ylo, yhi, xs, ys, radii, depths, h, before, z, rate) -> None:
    """Rows of ``z`` and ``rate``: each wheel's effective road and its rate, one envelope pass per wheel; rows of
    ``before``: each wheel's road two and one samples before (NaN: none)."""
    for w in range(xs.shape[0]):
        envelope(px, pz, ylo, yhi, xs[w], ys[w], radii[w], depths[w], z[w], before[w, 1])
        backward(z[w], h, rate[w], before[w, 1], before[w, 0])
