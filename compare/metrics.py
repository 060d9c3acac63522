"""Per-signal comparison metrics between a reference trajectory and another model's."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SignalMetrics:
    """How far ``other`` is from ``ref`` on one signal, in the signal's unit (NRMSE is a fraction).

    NRMSE = RMSE / max(range(ref), floor): the nominal ``floor`` keeps near-zero signals from failing on noise.
    ``worst_t`` is the time (s) of the largest absolute error ``peak_error``.
    """

    signal: str
    rmse: float
    nrmse: float
    peak_error: float
    worst_t: float
    peak_ref: float
    peak_other: float
    settle_ref: float
    settle_other: float
    range_ref: float
    floor: float


def resample(t_from: np.ndarray, values: np.ndarray, t_to: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``values`` (on ``t_from``) onto ``t_to``; both time bases increasing (s)."""
    return np.interp(t_to, t_from, values)


def compare_signal(signal: str, t: np.ndarray, ref: np.ndarray, other: np.ndarray, floor: float) -> SignalMetrics:
    """Metrics of ``other`` against ``ref``, both sampled on ``t``; settling values are the last-10% means."""
    err = other - ref
    rmse = float(np.sqrt(np.mean(err**2)))
    span = float(np.ptp(ref))
    worst = int(np.argmax(np.abs(err)))
    tail = max(1, len(t) // 10)
    return SignalMetrics(
        signal=signal,
        rmse=rmse,
        nrmse=rmse / max(span, floor),
        peak_error=float(abs(err[worst])),
        worst_t=float(t[worst]),
        peak_ref=float(ref[np.argmax(np.abs(ref))]),
        peak_other=float(other[np.argmax(np.abs(other))]),
        settle_ref=float(np.mean(ref[-tail:])),
        settle_other=float(np.mean(other[-tail:])),
        range_ref=span,
        floor=floor,
    )
