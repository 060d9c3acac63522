"""The reduced loader's prescribed kinematics on a uniform time grid: articulation and cylinder lengths.

The operator law is the shared one (:func:`bondbench.mjcf.loader.operator.operate`): articulation request,
piston velocities and the payload held. This model then integrates each piston velocity to its extension,
stopped at the stroke ends, and lets each hydraulic drive follow its command with the first-order response time
of its actuator in the MJCF (kv/kp of the servo, the lag of a type-1 servo on a ramp).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from bondbench.mjcf.loader.operator import operate

from .params import LoaderParams


@dataclass(frozen=True)
class Kinematics:
    """Operator-driven kinematics sampled on the grid: articulation (rad), cylinder lengths (m), payload held."""

    artic: np.ndarray
    lift_length: np.ndarray
    tilt_length: np.ndarray
    held: np.ndarray
    request: np.ndarray | None = None  # articulation request before the steering drive's lag (rad)
    extension: tuple[np.ndarray, np.ndarray] | None = None  # lift, tilt piston extension from qpos0 (m)
    followed: tuple[np.ndarray, np.ndarray] | None = None  # the extensions through the drives' lags (m)


@dataclass(frozen=True)
class Start:
    """Where a stretch of the grid starts (a step interface's stretch; the defaults: at rest at t = 0): the
    articulation request one sample before (rad); at the first sample the lagged articulation (rad), each piston's
    extension from qpos0 and its lagged extension (m; NaN: the command itself, as at t = 0)."""

    request: float = 0.0
    artic: float = math.nan
    lift_extension: float = 0.0
    lift: float = math.nan
    tilt_extension: float = 0.0
    tilt: float = math.nan


def kinematics(p: LoaderParams, u: dict[str, np.ndarray], h: float, start: Start = Start()) -> Kinematics:
    """The operator law and the drives on inputs ``u`` (INPUTS arrays) sampled every ``h`` s from ``start``
    (default: at rest at t = 0)."""
    op, drives, lk = p.operator, p.drives, p.linkage
    cmd = operate(op, u, h, start.request)
    lift, tilt = cmd.lift_velocity, cmd.tilt_velocity  # become the lagged extensions, in place
    n = len(lift)
    request, extension, lengths = np.empty(n), (np.empty(n), np.empty(n)), (np.empty(n), np.empty(n))
    gains = (_gain(h, drives.steer_lag), _gain(h, drives.lift_lag), _gain(h, drives.tilt_lag))
    begin = (start.artic, start.lift_extension, start.lift, start.tilt_extension, start.tilt)
    follow(cmd.artic, lift, tilt, h, *gains, *op.lift_stroke, *op.tilt_stroke, *begin, lk.lift_length0,
           lk.tilt_length0, request, *extension, *lengths)  # fmt: skip
    return Kinematics(cmd.artic, *lengths, cmd.held, request, extension, (lift, tilt))


@njit(cache=True)
def follow(artic, lift, tilt, h, steer_gain, lift_gain, tilt_gain, lift_low, lift_high, tilt_low, tilt_high, artic0,
           lift_extension0, lift0, tilt_extension0, tilt0, lift_length0, tilt_length0, request, lift_extension,
           tilt_extension, lift_length, tilt_length) -> None:  # fmt: skip
    """The drives on the operator law's commands, in place: the articulation request ``artic`` (rad, kept in
    ``request``) through the steering drive's lag, the piston velocities ``lift``, ``tilt`` (m/s) integrated to
    their extensions (``lift_extension``, ``tilt_extension``; m from qpos0, within the strokes) and those through
    the cylinders' drives' lags (per-step ``*_gain``, :func:`_gain`), from the start values (:class:`Start`), and
    the lagged cylinder lengths ``lift_length``, ``tilt_length`` (m, qpos0 lengths plus the lagged extensions)."""
    request[:] = artic
    _follow(artic, steer_gain, artic0)
    _stroke(lift, h, lift_low, lift_high, lift_extension0)
    _stroke(tilt, h, tilt_low, tilt_high, tilt_extension0)
    lift_extension[:] = lift
    tilt_extension[:] = tilt
    _follow(lift, lift_gain, lift0)
    _follow(tilt, tilt_gain, tilt0)
    for i in range(artic.shape[0]):
        lift_length[i] = lift_length0 + lift[i]
        tilt_length[i] = tilt_length0 + tilt[i]


def _gain(h: float, tau: float) -> float:
    """Per-step gain of a first-order lag of time constant ``tau`` (s), exact for a command held over each step;
    -1 for no lag (tau <= 0)."""
    return float(1.0 - np.exp(-h / tau)) if tau > 0.0 else -1.0


@njit(cache=True)
def _stroke(velocity: np.ndarray, h: float, low: float, high: float, e0: float) -> None:
    """In place: piston velocities (m/s) -> extension from qpos0 e_k = clip(e_{k-1} + v_{k-1} h, low, high) from
    e_0 = ``e0`` (m)."""
    e, last = e0, velocity[0]
    velocity[0] = e
    for k in range(1, velocity.shape[0]):
        e = min(max(e + last * h, low), high)
        last = velocity[k]
        velocity[k] = e


@njit(cache=True)
def _follow(command: np.ndarray, gain: float, y0: float) -> None:
    """In place: first-order response y_k = y_{k-1} + gain (c_{k-1} - y_{k-1}) from y_0 = ``y0`` (NaN: c_0); none
    for ``gain`` < 0."""
    if gain < 0.0:
        return
    y, last = (command[0] if math.isnan(y0) else y0), command[0]
    command[0] = y
    for k in range(1, command.shape[0]):
        y += gain * (last - y)
        last = command[k]
        command[k] = y
