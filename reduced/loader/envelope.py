"""Effective road height under a tyre: how far a sphere pressed into the floor and the bumps rides above flat ground.

The loader's reduced model calls it with no static penetration (``RIGID_CONTACT`` in :mod:`.model`): the full
loader's tyre is now a tread body on three spring-damper slide joints whose sphere meets the ground through
near-rigid contacts, so the sphere rests on the terrain and its compression is the tread's vertical spring, in
series; the effective road is then the resting sphere's envelope. The soft-contact case below (compression d0
in the contacts themselves) is what the loader's earlier full model did.

The full loader's tyre is a sphere of the unloaded radius R; its contact with the floor and its contact with each
bump each push with the tyre stiffness times their own penetration, along their own normal. A point follower
misses that the sphere meets a bump before its centre is over it (the contact patch of a tyre compressed by
d0 reaches sqrt(2 R d0) ahead) and that it rides a bump lower than the bump is high while it still presses on the
floor. The reduced tyre keeps its one vertical spring-damper and is excited by the effective road height: the
rise of the hub above its flat-ground height at which the vertical parts of the penetrations add up to the static
compression d0 (the quasi-static contact at the static load). Over a bump much longer than the contact patch it
is the terrain height under the hub; over a short one it is lower and wider.

Every bump is a prism along y (``bondbench.mjcf.terrain``): its centre-line profile, sampled by
:func:`~bondbench.mjcf.terrain.terrain_height`, is a polyline closed down to the floor at its ends.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from bondbench.mjcf.terrain import HALFSINE_SEGMENTS, Bump, terrain_height

PROFILE_POINTS = HALFSINE_SEGMENTS + 1  # the vertices of the full model's bump mesh (mjcf/terrain.py)
TOLERANCE = 1e-7  # m, on the hub height


@dataclass(frozen=True)
class Profiles:
    """Bump profiles for the kernel: vertex x and z (m, world; one row per bump) and the y extent of each."""

    x: np.ndarray
    z: np.ndarray
    y_low: np.ndarray
    y_high: np.ndarray

    @classmethod
    def of(cls, bumps: Sequence[Bump]) -> Profiles:
        """Sample each bump's centre-line profile and close it down to the floor at both ends."""
        xs, zs = [], []
        for b in bumps:
            x = b.x + np.linspace(-0.5, 0.5, PROFILE_POINTS) * b.length
            z = terrain_height([b], x, np.full_like(x, b.y))
            xs.append(np.concatenate([x[:1], x, x[-1:]]))
            zs.append(np.concatenate([[0.0], z, [0.0]]))
        n = (len(bumps), PROFILE_POINTS + 2)
        return cls(
            np.array(xs).reshape(n),
            np.array(zs).reshape(n),
            np.array([b.y - 0.5 * b.width for b in bumps]),
            np.array([b.y + 0.5 * b.width for b in bumps]),
        )


def effective_road(profiles: Profiles, x: np.ndarray, y: np.ndarray, radius: float, compression: float) -> np.ndarray:
    """Effective road height (m) for a tyre of unloaded ``radius`` (m) statically compressed by ``compression``
    (m), its centre at world ``x``, ``y`` (m, arrays alike, in path order: each sample starts from the last)."""
    out = np.zeros(len(x))
    if len(profiles.x):
        envelope(profiles.x, profiles.z, profiles.y_low, profiles.y_high, np.ascontiguousarray(x),
                  np.ascontiguousarray(y), radius, compression, out)  # fmt: skip
    return out


@njit(cache=True)
def _press(px, pz, ylo, yhi, x, y, z, radius):
    """Vertical penetration sum (m) of a sphere centred at (x, y, z) into the floor and the bumps, and its
    derivative with respect to z (the curvature of the contacts neglected)."""
    total, slope = 0.0, 0.0
    if z < radius:
        total, slope = radius - z, -1.0
    for i in range(px.shape[0]):
        dy = max(ylo[i] - y, 0.0, y - yhi[i])
        if dy >= radius or x < px[i, 0] - radius or x > px[i, -1] + radius:
            continue
        best, best_z = 1e30, 0.0
        for j in range(px.shape[1] - 1):
            ax, az, bx, bz = px[i, j], pz[i, j], px[i, j + 1], pz[i, j + 1]
            if max(ax, bx) < x - radius or min(ax, bx) > x + radius:
                continue
            ex, ez = bx - ax, bz - az
            span = ex * ex + ez * ez
            s = 0.0 if span == 0.0 else min(max(((x - ax) * ex + (z - az) * ez) / span, 0.0), 1.0)
            cx, cz = ax + s * ex, az + s * ez
            d2 = (x - cx) ** 2 + (z - cz) ** 2
            if d2 < best:
                best, best_z = d2, cz
        dist = math.sqrt(best + dy * dy)
        if dist < radius:
            nz = (z - best_z) / dist
            total += (radius - dist) * nz
            slope -= nz * nz
    return total, slope


@njit(cache=True)
def envelope(px, pz, ylo, yhi, xs, ys, radius, d0, out, before=math.nan) -> None:
    """Per sample: the hub height z with penetration sum = d0, by Newton kept inside a bisection bracket, each
    search from the last sample's z (the first from ``before``, the value of ``out`` one sample earlier; NaN:
    flat)."""
    flat = radius - d0
    top = radius + pz.max()
    z = flat if math.isnan(before) else flat + before
    for k in range(xs.shape[0]):
        lo, hi = flat, top  # the sum is >= d0 at the flat height and 0 above every bump
        for _ in range(60):
            f, df = _press(px, pz, ylo, yhi, xs[k], ys[k], z, radius)
            f -= d0
            if f > 0.0:
                lo = z
            else:
                hi = z
            new = z - f / df if df < 0.0 else 0.5 * (lo + hi)
            if not lo <= new <= hi:
                new = 0.5 * (lo + hi)
            done = abs(new - z) < TOLERANCE
            z = new
            if done:
                break
        out[k] = z - flat
