"""The loader's operator model on a uniform time grid: articulation request and cylinder lengths from the levers.

The same law as the full model (mjcf/loader/README.md, "Operator model"): the articulation request follows
``steer_gain * steer`` at no more than ``steer_rate``, clipped to the joint range; piston velocity = lever x
speed x (1 - k_load m_held / rated mass), the commanded extension integrated and stopped at the stroke ends.
Each hydraulic drive then follows its command with the first-order response time of its actuator in the MJCF
(kv/kp of the servo, the lag of a type-1 servo on a ramp).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .loader_params import LoaderParams


@dataclass(frozen=True)
class Commands:
    """Operator-driven kinematics sampled on the grid: articulation (rad), cylinder lengths (m), payload held."""

    artic: np.ndarray
    lift_length: np.ndarray
    tilt_length: np.ndarray
    held: np.ndarray


def commands(p: LoaderParams, u: dict[str, np.ndarray], h: float) -> Commands:
    """Evaluate the operator model on inputs ``u`` (LOADER_INPUTS arrays) sampled every ``h`` s from t = 0."""
    op = p.operator
    held = u["unload"] < 0.5
    factor = 1.0 - op.k_load * p.payload_mass * held / op.payload_rated_mass
    target = np.clip(op.steer_gain * u["steer"], -op.artic_limit, op.artic_limit)
    artic = _lag(_rate_limit(target, 0.0, op.steer_rate * h), h, op.steer_lag)
    lift_v = np.clip(u["lift_lever"], -1.0, 1.0) * op.lift_speed * factor
    tilt_v = np.clip(u["tilt_lever"], -1.0, 1.0) * op.tilt_speed * factor
    lift = _lag(_stroke(lift_v, h, *op.lift_stroke), h, op.lift_lag)
    tilt = _lag(_stroke(tilt_v, h, *op.tilt_stroke), h, op.tilt_lag)
    return Commands(artic, p.linkage.lift_length0 + lift, p.linkage.tilt_length0 + tilt, held)


@njit(cache=True)
def _rate_limit(target: np.ndarray, start: float, max_step: float) -> np.ndarray:
    """r_k = r_{k-1} + clip(target_k - r_{k-1}, +-max_step), from r_{-1} = start."""
    out = np.empty_like(target)
    r = start
    for k in range(target.shape[0]):
        r += min(max(target[k] - r, -max_step), max_step)
        out[k] = r
    return out


@njit(cache=True)
def _stroke(velocity: np.ndarray, h: float, low: float, high: float) -> np.ndarray:
    """Extension e_k = clip(e_{k-1} + v_{k-1} h, low, high) from e_0 = 0 (m)."""
    out = np.empty_like(velocity)
    e = 0.0
    out[0] = e
    for k in range(1, velocity.shape[0]):
        e = min(max(e + velocity[k - 1] * h, low), high)
        out[k] = e
    return out


def _lag(command: np.ndarray, h: float, tau: float) -> np.ndarray:
    """First-order response (time constant ``tau`` s) to ``command``, exact for a command held over each step."""
    if tau <= 0.0:
        return command
    return _filter(command, 1.0 - np.exp(-h / tau))


@njit(cache=True)
def _filter(command: np.ndarray, gain: float) -> np.ndarray:
    out = np.empty_like(command)
    y = command[0]
    out[0] = y
    for k in range(1, command.shape[0]):
        y += gain * (command[k - 1] - y)
        out[k] = y
    return out
