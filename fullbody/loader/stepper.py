"""The full MuJoCo loader one control period at a time, horizon-free: the operator's levers in, the signals out.

Step for step the loop of :meth:`~.model.FullLoader.simulate` from the same settled state: each MuJoCo step
takes its commands from the shared operator law (:func:`bondbench.mjcf.loader.operator.operate`, the request
carried from the last step) and its controls from :meth:`~.model.FullLoader._controls`; the payload's weld is
switched off at the first step the law releases it. Signals and poses are read by the batch run's recorder.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from bondbench.fullbody.engine import step
from bondbench.mjcf.loader.names import INPUTS, hold_levers
from bondbench.mjcf.loader.operator import operate
from bondbench.mjcf.results import RunStats
from bondbench.mjcf.timing import steps_per

from .model import FullLoader, _Recorder

MAX_PERIODS = 64  # the most periods one plan of controls covers


@dataclass
class _Plan:
    """Controls planned ahead: actuator controls (a row a MuJoCo step), whether the payload is held, and the
    articulation request (rad) at each step; ``next``, the row the next step takes."""

    ctrl: np.ndarray
    held: np.ndarray
    artic: np.ndarray
    next: int = 0


class FullLoaderStepper:
    """The full loader stepped a period at a time (the Physics protocol of ``compare/environment.py``).

    ``step(action, n)`` holds ``action`` (names of ``INPUTS``; a name left out keeps its last value, all 0 at
    the start) for ``n`` periods of ``period`` s (a whole number of MJCF timesteps); ``signals()`` and ``poses()``
    read the present time, ``time`` (s). A MuJoCo warning raises the engine's PhysicsError (named, with its time).
    """

    def __init__(self, loader: FullLoader, period: float | None = None) -> None:
        self.loader = loader
        self.model = loader.model
        self.dt = float(self.model.opt.timestep)
        self.steps = steps_per(period or self.dt, self.dt, "full loader: step period")
        self.period = self.steps * self.dt
        settled = loader._settle()
        self._artic0 = float(settled.qpos[loader._qadr["artic"]])
        self._radius = float(settled.hub_height.mean())
        self.data = mujoco.MjData(self.model)
        self._stats = RunStats(0.0, 0, 0, "", self.dt)
        self.reset()
        self._recorder = _Recorder(loader, self.data, 1)  # its views stay the data's through resets

    def reset(self) -> None:
        """Back to the settled state at t = 0, every lever 0, the payload held."""
        s = self.loader._settle()
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[:], d.qvel[:], d.act[:] = s.qpos, s.qvel, s.act
        mujoco.mj_forward(m, d)
        self._levers = dict.fromkeys(INPUTS, 0.0)
        self._request = self._artic0
        self._released = False
        self._k = 0
        self._now: tuple[dict, dict] | None = None
        self._plan: _Plan | None = None
        self._periods = 0  # periods in the last plan
        self._changed = False  # a lever changed since the last plan

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self._k * self.period

    def step(self, action: dict[str, float] | None = None, n: int = 1) -> None:
        """Advance ``n`` periods with ``action`` held (see the class docstring)."""
        self._set(action)
        m, d, origin, hold = self.model, self.data, self.loader.origin, self.loader._hold
        for _ in range(int(n)):
            plan = self._plan
            if self._stale():
                plan = self._replan()
            for j in range(plan.next, plan.next + self.steps):
                if not self._released and not plan.held[j]:
                    d.eq_active[hold] = 0
                    self._released = True
                d.ctrl[:] = plan.ctrl[j]
                step(m, d, 1, origin)
            plan.next += self.steps
            self._k += 1
        self._now = None

    def prepare(self, action: dict[str, float] | None = None) -> None:
        """Make ready the controls the next ``step(action)`` needs (a new plan after a lever change or at the end
        of the last one) without advancing (a real-time loop calls this in a tick's slack); the same result."""
        self._set(action)
        if self._stale():
            self._replan()

    def _set(self, action: dict[str, float] | None) -> None:
        """Hold the levers of ``action`` (:func:`~bondbench.mjcf.loader.names.hold_levers`)."""
        self._changed |= hold_levers(self._levers, action, "full loader")

    def _stale(self) -> bool:
        """Whether the next period needs a new plan."""
        plan = self._plan
        return self._changed or plan is None or plan.next + self.steps > len(plan.held)

    def _replan(self) -> _Plan:
        """The controls of the periods ahead with the levers held: one period after a lever change, then twice as
        many each time up to :data:`MAX_PERIODS` (the operator law is a causal recursion, so a plan of many
        periods gives each step the controls that period by period would); the request carried on."""
        last = self._plan
        if last is not None and last.next > 0:
            self._request = float(last.artic[last.next - 1])
        self._periods = 1 if last is None or self._changed else min(2 * self._periods, MAX_PERIODS)
        self._changed = False
        ld, size = self.loader, self._periods * self.steps
        u = {k: np.full(size, v) for k, v in self._levers.items()}
        if self._released:
            u["unload"][:] = 1.0  # a released payload stays released
        cmd = operate(ld.op, u, self.dt, artic0=self._request)
        self._plan = _Plan(ld._controls(cmd, u["speed"], self._radius), cmd.held, cmd.artic)
        return self._plan

    def _read(self) -> tuple[dict, dict]:
        """Signals and poses at the present time (read once per period)."""
        if self._now is None:
            rec = self._recorder
            rec.i = 0
            rec.sample()
            result = rec.result(self._stats)
            self._now = ({k: float(v[0]) for k, v in result.signals.items()},
                         {k: v[0] for k, v in result.poses.items()})  # fmt: skip
        return self._now

    def signals(self) -> dict[str, float]:
        """Every signal of ``SIGNALS`` (units there) at the present time."""
        return dict(self._read()[0])

    def poses(self) -> dict[str, np.ndarray]:
        """World pose [x, y, z, qw, qx, qy, qz] of each body of the batch run's poses at the present time."""
        return {k: v.copy() for k, v in self._read()[1].items()}
