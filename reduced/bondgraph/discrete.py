"""Discrete-time linear controllers evaluated inside the compiled integration loop (zero-order hold).

At every sample t_k = k*period: ``e_k = ref - y_k`` (``y``: named model outputs), ``v_k = C z_k + D e_k``,
``z_{k+1} = A z_k + B e_k`` with ``z_0 = Z0 e_0``; ``v_k`` drives the named model inputs on [t_k, t_{k+1}).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import block_diag

from .errors import GraphError


@dataclass(frozen=True)
class DiscreteController:
    """A discrete LTI controller: ``period`` (s), measured outputs, driven inputs, references and matrices."""

    period: float
    measure: tuple[str, ...]
    drive: tuple[str, ...]
    ref: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Z0: np.ndarray


def pid(
    kp: float, ki: float, kd: float, period: float, measure: str, drive: str, ref: float = 0.0, sign: float = 1.0
) -> DiscreteController:
    """PID on one channel: ``I_k = I_{k-1} + e_k*Ts``, ``D_k = (e_k - e_{k-1})/Ts`` with ``e_{-1} = e_0``.

    The driven input is ``sign*(kp*e_k + ki*I_k + kd*D_k)``. With ``ki = kd = 0`` it has no state (a P law).
    """
    ts = float(period)
    if not ts > 0:
        raise GraphError(f"PID on '{measure}': sample period must be positive, got {period}")
    ref_arr = np.array([ref], dtype=float)
    if ki == 0.0 and kd == 0.0:
        empty = np.zeros((0, 0))
        return DiscreteController(
            ts, (measure,), (drive,), ref_arr, empty, np.zeros((0, 1)), np.zeros((1, 0)),
            np.array([[sign * kp]]), np.zeros((0, 1)),
        )  # fmt: skip
    return DiscreteController(
        ts,
        (measure,),
        (drive,),
        ref_arr,
        A=np.array([[1.0, 0.0], [0.0, 0.0]]),
        B=np.array([[ts], [1.0]]),
        C=sign * np.array([[ki, -kd / ts]]),
        D=np.array([[sign * (kp + ki * ts + kd / ts)]]),
        Z0=np.array([[0.0], [1.0]]),
    )


def combine(*controllers: DiscreteController) -> DiscreteController:
    """Run several controllers with one sample period side by side (block-diagonal)."""
    periods = {c.period for c in controllers}
    if len(periods) != 1:
        raise GraphError(f"controllers to combine need one sample period, got {sorted(periods)}")

    def diag(attr: str) -> np.ndarray:
        blocks = [getattr(c, attr) for c in controllers]
        rows, cols = sum(b.shape[0] for b in blocks), sum(b.shape[1] for b in blocks)
        return block_diag(*blocks).reshape(rows, cols)

    return DiscreteController(
        periods.pop(),
        sum((c.measure for c in controllers), ()),
        sum((c.drive for c in controllers), ()),
        np.concatenate([c.ref for c in controllers]),
        diag("A"), diag("B"), diag("C"), diag("D"), diag("Z0"),
    )  # fmt: skip
