"""The truck's discrete rear-suspension controllers (P and PID, zero-order hold), as the truck contract fixes them.

Sample period ``Ts = 1 / ctrl_rate_hz``; at ``t_k = k Ts`` the measurement ``y_k`` is the suspension deflection
(m, compression +, from equilibrium), ``e_k = -y_k``; P: ``u_k = p_kp e_k``; PID: ``I_k = I_{k-1} + e_k Ts``,
``D_k = (e_k - e_{k-1}) / Ts`` with ``e_{-1} = e_0``, ``u_k = pid_kp e_k + pid_ki I_k + pid_kd D_k``. The
active force, compression +, is ``f_k = -u_k``, held on ``[t_k, t_{k+1})``. Gains are the MJCF's numerics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco

from bondbench.mjcf.errors import BondbenchError

# Which controller acts on which rear suspension in each mode.
MODES: dict[str, dict[str, str]] = {
    "passive": {},
    "p": {"rl": "p", "rr": "p"},
    "pid": {"rl": "pid", "rr": "pid"},
    "paper": {"rl": "pid", "rr": "p"},
}


@dataclass(frozen=True)
class Gains:
    """Controller gains (N/m, N/(m s), N s/m) and sample period ``ts`` (s), read from the MJCF numerics."""

    ts: float
    p_kp: float
    pid_kp: float
    pid_ki: float
    pid_kd: float

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> Gains:
        """Read ``ctrl_rate_hz``, ``p_kp``, ``pid_kp``, ``pid_ki``, ``pid_kd`` from the compiled model."""

        def num(name: str) -> float:
            return float(model.numeric(name).data[0])

        return cls(1.0 / num("ctrl_rate_hz"), num("p_kp"), num("pid_kp"), num("pid_ki"), num("pid_kd"))


@dataclass
class _Loop:
    kind: str
    integral: float = 0.0
    previous: float | None = None


@dataclass
class RearControl:
    """The controllers of one run: call :meth:`force` once per sample, in order, from k = 0."""

    gains: Gains
    mode: str
    loops: dict[str, _Loop] = field(init=False)

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise BondbenchError(f"control: unknown mode '{self.mode}' (valid: {', '.join(MODES)})")
        self.loops = {wheel: _Loop(kind) for wheel, kind in MODES[self.mode].items()}

    def force(self, wheel: str, deflection: float) -> float:
        """Active force f_k (N, compression +) on ``wheel`` from its deflection y_k (m, compression +)."""
        loop, g = self.loops[wheel], self.gains
        error = -deflection
        if loop.kind == "p":
            return -g.p_kp * error
        loop.integral += error * g.ts
        derivative = 0.0 if loop.previous is None else (error - loop.previous) / g.ts
        loop.previous = error
        return -(g.pid_kp * error + g.pid_ki * loop.integral + g.pid_kd * derivative)
