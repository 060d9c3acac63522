"""Bare MuJoCo stepping of one driver run: the same steps from the same start state with nothing around them, the
yardstick of a driver's overhead (``bondbench bench``)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import mujoco
import numpy as np

from . import rollout


@dataclass
class BareRun:
    """``nstep`` MuJoCo steps of ``model`` from ``state0`` (``mjSTATE_FULLPHYSICS``): one ``mj_step`` call, or,
    with per-step ``control`` rows (the ``control_spec`` components, e.g. ctrl and eq_active), one
    ``mujoco.rollout`` call on one thread. Calling it takes the steps and returns their wall time (s)."""

    model: mujoco.MjModel
    state0: np.ndarray
    nstep: int
    control: np.ndarray | None = None
    control_spec: int = 0

    @classmethod
    def of(cls, model: mujoco.MjModel, data: mujoco.MjData, nstep: int, control: np.ndarray | None = None,
           control_spec: int = 0) -> BareRun:  # fmt: skip
        """From ``data``'s present state."""
        return cls(model, rollout.initial_state(model, data), nstep, control, control_spec)

    @property
    def how(self) -> str:
        """What the steps are, in words."""
        if self.control is None:
            return f"one mj_step call of {self.nstep} steps"
        return f"one mujoco.rollout call of {self.nstep} steps with their open-loop inputs"

    def __call__(self) -> float:
        if self.control is not None:
            return rollout.run([self.model], self.state0[None], self.control[None], self.control_spec, threads=1,
                               name="bare run").wall_time_s  # fmt: skip
        data = mujoco.MjData(self.model)
        mujoco.mj_setState(self.model, data, self.state0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        start = time.perf_counter()
        mujoco.mj_step(self.model, data, self.nstep)
        return time.perf_counter() - start
