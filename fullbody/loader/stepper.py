"""The full MuJoCo loader one control period at a time, horizon-free: the operator's levers in, the signals out.

Step for step the loop of :meth:`~.model.FullLoader.simulate` from the same settled state: each MuJoCo step
takes its commands from the shared operator law (:func:`bondbench.mjcf.loader.operator.operate`, the request
carried from the last step) and its controls from :meth:`~.model.FullLoader._controls`; the payload's weld is
switched off at the first step the law releases it. Signals and poses are read by the batch run's recorder.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from bondbench.fullbody.engine import step
from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.loader.names import INPUTS
from bondbench.mjcf.loader.operator import operate
from bondbench.mjcf.results import RunStats
from bondbench.mjcf.timing import steps_per

from .model import FullLoader, _Recorder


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
        self._recorder = _Recorder(loader, 1)
        self._stats = RunStats(0.0, 0, 0, "", self.dt)
        self.reset()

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

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self._k * self.period

    def step(self, action: dict[str, float] | None = None, n: int = 1) -> None:
        """Advance ``n`` periods with ``action`` held (see the class docstring)."""
        for name, value in (action or {}).items():
            if name not in INPUTS:
                raise BondbenchError(f"full loader: no lever {name!r} (levers: {', '.join(INPUTS)})")
            if not math.isfinite(value):
                raise BondbenchError(f"full loader: lever {name!r} is not finite ({value})")
            self._levers[name] = float(value)
        ld, m, d = self.loader, self.model, self.data
        u = {k: np.full(self.steps, v) for k, v in self._levers.items()}
        if self._released:
            u["unload"][:] = 1.0  # a released payload stays released
        for _ in range(int(n)):
            cmd = operate(ld.op, u, self.dt, artic0=self._request)
            self._request = float(cmd.artic[-1])
            ctrl = ld._controls(cmd, u["speed"], self._radius)
            for k in range(self.steps):
                if not self._released and not cmd.held[k]:
                    d.eq_active[ld._hold] = 0
                    self._released = True
                d.ctrl[:] = ctrl[k]
                step(m, d, 1, ld.origin)
            if self._released:
                u["unload"][:] = 1.0
            self._k += 1
        self._now = None

    def _read(self) -> tuple[dict, dict]:
        """Signals and poses at the present time (read once per period)."""
        if self._now is None:
            rec = self._recorder
            rec.i = 0
            rec.sample(self.data)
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
