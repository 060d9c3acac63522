"""Kernels on the RK4 stage grid of the reduced loader: causal differences and the d'Alembert loads.

Both run once per simulation on the whole grid (step ``h`` s), in one compiled pass each, so a short run costs
little more than a long one. Every rate on the grid is causal (a stage's value from that stage and the ones before
it), so a step interface computing the grid a stretch at a time gives the batch run's values.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .linkage import POSE, RATES

LOADS = ("cos_half_artic", "sin_half_artic", "implement_x", "implement_y", "implement_z", "payload_x", "payload_y",
         "payload_z", "implement_weight", "payload_weight", "roll_moment", "pitch_moment")  # fmt: skip
_LOAD_X, _LOAD_Z, _IMPL_X, _IMPL_Z = (POSE.index(k) for k in ("load_x", "load_z", "implement_x", "implement_z"))
_RATE = len(POSE)  # first of the RATES rows: load_x, load_z, implement_x, implement_z per lift, then per tilt
assert RATES[:4] == ("load_x_per_lift", "load_z_per_lift", "implement_x_per_lift", "implement_z_per_lift")


class LoadConstants(NamedTuple):
    """The constants of :func:`loads`: the front frame origin from the centre of mass (m, chassis axes at
    alpha = 0), the machine's, the payload's and the implement's mass (kg), the centre of mass's height above
    the ground (m) and gravity (m/s^2)."""

    front_x: float
    front_y: float
    front_z: float
    mass: float
    payload_mass: float
    implement_mass: float
    com_height: float
    gravity: float


@njit(cache=True)
def backward(f: np.ndarray, h: float, out: np.ndarray, before: float = math.nan, earlier: float = math.nan) -> None:
    """``out`` = the derivative of ``f`` sampled every ``h``, causal: the three-point backward difference
    (3 f_i - 4 f_(i-1) + f_(i-2)) / 2h (second order, as central differences), from ``before`` and ``earlier`` (f one
    and two samples before the first; NaN: none, the run's start), one-sided (f_i - f_(i-1)) / h where one sample
    before is all there is, zero where there is none."""
    for i in range(f.shape[0]):
        a = f[i - 1] if i >= 1 else before
        b = f[i - 2] if i >= 2 else (before if i == 1 else earlier)
        if a != a:
            out[i] = 0.0
        elif b != b:
            out[i] = (f[i] - a) / h
        else:
            out[i] = (3.0 * f[i] - 4.0 * a + b) / (2.0 * h)


@njit(cache=True)
def lag(u: np.ndarray, tau: np.ndarray, h: float, v0: float) -> np.ndarray:  # pragma: no cover - compiled
    """First-order lag tau dv/dt = u - v from v = ``v0`` (NaN: u[0]), trapezoidal on a grid of step ``h`` s."""
    v = np.empty_like(u)
    v[0] = u[0] if math.isnan(v0) else v0
    for k in range(1, len(u)):
        a = 0.5 * h / tau[k]
        v[k] = (v[k - 1] * (1.0 - a) + a * (u[k - 1] + u[k])) / (1.0 + a)
    return v


@njit(cache=True)
def loads(artic, speed, yaw, lift, tilt, held, link, const: LoadConstants, h, out) -> None:
    """Rows LOADS of ``out`` on the grid from the articulation (rad), the machine's speed (m/s) and heading
    (rad), the commanded cylinder lengths (m), the payload held, and ``link``: the linkage's POSE and RATES rows
    (front frame, m), with the constants ``const``.

    The points are in chassis axes (the front half turned by alpha/2); the weights (N) carry the vertical
    accelerations of the implement and payload, the roll and pitch moments (N m) the d'Alembert forces of the
    machine's planar acceleration and of the implement's horizontal one at their heights above the ground. The
    implement's accelerations come from the cylinder accelerations through the linkage's derivatives (the
    velocity-squared terms neglected)."""
    n = artic.shape[0]
    fx, fy, fz, total, payload = const.front_x, const.front_y, const.front_z, const.mass, const.payload_mass
    implement, height, g = const.implement_mass, const.com_height, const.gravity
    along, turn, rate, a_lift, a_tilt = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    backward(speed, h, along)
    backward(yaw, h, turn)
    backward(lift, h, rate)
    backward(rate, h, a_lift)
    backward(tilt, h, rate)
    backward(rate, h, a_tilt)
    for i in range(n):
        c, s = math.cos(0.5 * artic[i]), math.sin(0.5 * artic[i])
        across = speed[i] * turn[i]
        on = 1.0 if held[i] else 0.0
        mass = total - payload * (1.0 - on)
        roll = mass * (c * across - s * along[i]) * height
        pitch = -mass * (c * along[i] + s * across) * height
        out[0, i], out[1, i] = c, s
        for j in range(2):  # the implement, then the payload
            if j == 0:
                px, pz, m, r = link[_IMPL_X, i], link[_IMPL_Z, i], implement, _RATE + 2
            else:
                px, pz, m, r = link[_LOAD_X, i], link[_LOAD_Z, i], payload * on, _RATE
            ax = 0.0 + link[r, i] * a_lift[i] + link[r + 4, i] * a_tilt[i]
            az = 0.0 + link[r + 1, i] * a_lift[i] + link[r + 5, i] * a_tilt[i]
            x = fx + px
            z = fz + pz
            out[2 + 3 * j, i], out[3 + 3 * j, i], out[4 + 3 * j, i] = c * x - s * fy, s * x + c * fy, z
            lever = m * (z + height)
            roll = roll + lever * s * ax
            pitch = pitch - lever * c * ax
            out[8 + j, i] = m * (g + az)
        out[10, i], out[11, i] = roll, pitch


@njit(cache=True)
def mass_properties(artic, points, turns, masses, inertias, pin_x, pin_y, axle_inertia, out) -> None:
    """The extended variant's mass properties on the grid, in one pass. ``points`` (parts, 3, n): each rigid part's
    centre (m, from the home centre of mass, rear-frame axes) with the front half at alpha = 0; ``turns`` (parts):
    1 for a part of the front half, which turns by ``artic`` (rad) about the hinge at (``pin_x``, ``pin_y``) (m);
    ``masses`` (parts, n) (kg); ``inertias`` (parts, 3, 3): each part's own inertia about its centre at alpha = 0
    (kg m^2). Rows of ``out``: total mass (kg); centre of mass x, y, z (m); jx (about the centre of mass, less
    ``axle_inertia``), jy, jz and jxy (the tensor's xy element) (kg m^2); then per part its turned centre x, y,
    z (m) and its own yaw inertia (kg m^2)."""
    parts, n = points.shape[0], artic.shape[0]
    for i in range(n):
        c, s = math.cos(artic[i]), math.sin(artic[i])
        mass, mx, my, mz = 0.0, 0.0, 0.0, 0.0
        for j in range(parts):
            x, y, z = points[j, 0, i], points[j, 1, i], points[j, 2, i]
            if turns[j]:
                dx, dy = x - pin_x, y - pin_y
                x, y = pin_x + c * dx - s * dy, pin_y + s * dx + c * dy
            r = 8 + 4 * j
            out[r, i], out[r + 1, i], out[r + 2, i] = x, y, z
            out[r + 3, i] = inertias[j, 2, 2]
            m = masses[j, i]
            mass += m
            mx += m * x
            my += m * y
            mz += m * z
        cx, cy, cz = mx / mass, my / mass, mz / mass
        jx, jy, jz, jxy = -axle_inertia, 0.0, 0.0, 0.0
        for j in range(parts):
            m, inertia = masses[j, i], inertias[j]
            ixx, iyy, ixy = inertia[0, 0], inertia[1, 1], inertia[0, 1]
            if turns[j]:  # R I R^T for R the turn about z
                ixx = c * c * inertia[0, 0] - 2.0 * c * s * inertia[0, 1] + s * s * inertia[1, 1]
                iyy = s * s * inertia[0, 0] + 2.0 * c * s * inertia[0, 1] + c * c * inertia[1, 1]
                ixy = c * s * (inertia[0, 0] - inertia[1, 1]) + (c * c - s * s) * inertia[0, 1]
            on = 1.0 if m > 0.0 else 0.0  # a part's own inertia only while it has its mass (the payload held)
            r = 8 + 4 * j
            dx, dy, dz = out[r, i] - cx, out[r + 1, i] - cy, out[r + 2, i] - cz
            jx += on * ixx + m * (dy * dy + dz * dz)
            jy += on * iyy + m * (dx * dx + dz * dz)
            jz += on * inertia[2, 2] + m * (dx * dx + dy * dy)
            jxy += on * ixy - m * dx * dy
            out[r + 3, i] = on * inertia[2, 2]
        out[0, i], out[1, i], out[2, i], out[3, i] = mass, cx, cy, cz
        out[4, i], out[5, i], out[6, i], out[7, i] = jx, jy, jz, jxy


@njit(cache=True)
def planar_loads(props, turns, masses, artic_rate, turn, turn_rate, artic_accel, speed, along, origin_x, origin_y,
                 pin_x, pin_y, out) -> None:  # fmt: skip
    """The d'Alembert loads of the path's planar motion (see :func:`.pipeline.inputs`) in one pass, from
    the rows of :func:`mass_properties` ``props``, the parts' ``turns`` and ``masses``, the articulation's rate
    and acceleration, the path's yaw rate and acceleration, its speed and acceleration, the rear axle's centre O and
    the hinge from the home centre of mass. Rows of ``out``: force x, y (N), roll, pitch, yaw moments (N m)."""
    n = speed.shape[0]
    for i in range(n):
        ax0, ay0 = along[i], speed[i] * turn[i]
        w2, dw = turn[i] * turn[i], turn_rate[i]
        wf = turn[i] + artic_rate[i]
        wf2, dwf = wf * wf, turn_rate[i] + artic_accel[i]
        cx, cy, cz = props[1, i], props[2, i], props[3, i]
        fx_sum, fy_sum, roll, pitch, yaw = 0.0, 0.0, 0.0, 0.0, 0.0
        for j in range(turns.shape[0]):
            r = 8 + 4 * j
            x, y, z = props[r, i], props[r + 1, i], props[r + 2, i]
            if turns[j]:
                bx, by = pin_x - origin_x, pin_y - origin_y
                dx, dy = x - pin_x, y - pin_y
                ax = ax0 - dw * by - w2 * bx - dwf * dy - wf2 * dx
                ay = ay0 + dw * bx - w2 * by + dwf * dx - wf2 * dy
                spin = dwf
            else:
                dx, dy = x - origin_x, y - origin_y
                ax = ax0 - dw * dy - w2 * dx
                ay = ay0 + dw * dx - w2 * dy
                spin = dw
            m = masses[j, i]
            fx, fy = -m * ax, -m * ay
            rx, ry, rz = x - cx, y - cy, z - cz
            fx_sum += fx
            fy_sum += fy
            roll -= rz * fy
            pitch += rz * fx
            yaw += rx * fy - ry * fx - props[r + 3, i] * spin
        out[0, i], out[1, i], out[2, i], out[3, i], out[4, i] = fx_sum, fy_sum, roll, pitch, yaw
