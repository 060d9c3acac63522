"""The full truck's discrete rear-suspension controllers, stepped beside MuJoCo: the law of
:mod:`bondbench.mjcf.truck.control` (P and PID, zero-order hold) evaluated one sample at a time.

:func:`law` is the one statement of it: interpreted here for the step interface and the sweeps' rollout, and
compiled into the driver's stepping loop (:mod:`bondbench.fullbody.truck.loop`), bit for bit the same arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bondbench.fullbody.truck.loop import law
from bondbench.mjcf.truck.control import Gains, laws


@dataclass
class RearControl:
    """The controllers of one run: call :meth:`force` once per sample, in order, from k = 0."""

    gains: Gains
    mode: str
    loops: dict[str, str] = field(init=False)  # wheel -> controller kind ("p" or "pid")
    _state: dict[str, list[float]] = field(init=False)

    def __post_init__(self) -> None:
        self.loops = dict(laws(self.mode, "full truck"))
        self._state = {wheel: [0.0, 0.0, 0.0] for wheel in self.loops}

    def force(self, wheel: str, deflection: float) -> float:
        """Active force f_k (N, compression +) on ``wheel`` from its deflection y_k (m, compression +)."""
        kind = self.loops[wheel]
        return law(kind == "pid", *self.gains.of(kind), self.gains.ts, deflection, self._state[wheel])

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A fresh run's controllers for a compiled loop, one row per wheel of :attr:`loops`: PID flags,
        gains (kp, ki, kd) and the cleared states."""
        kinds = list(self.loops.values())
        gains = np.array([self.gains.of(k) for k in kinds], dtype=float).reshape(len(kinds), 3)
        return np.array([k == "pid" for k in kinds], dtype=bool), gains, np.zeros((len(kinds), 3))
