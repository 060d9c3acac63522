"""The full quarter-car one control period at a time (interface A of the step-by-step environments)."""

from __future__ import annotations

import mujoco
import numpy as np

from bondbench.fullbody.engine import step
from bondbench.mjcf.names import TIME, evaluate_inputs
from bondbench.mjcf.quarter_car.names import INPUTS, actuator_values
from bondbench.mjcf.timing import steps_per

from .model import BODIES, FullQuarterCar


class FullQuarterCarStepper:
    """The quarter-car rig in MuJoCo stepped from its static equilibrium, step for step the loop of
    :meth:`FullQuarterCar.simulate` over the road ``inputs(t)`` (``road``, m; ``road_rate``, m/s): before every
    MuJoCo step the road plate gets the road's position and velocity and the mean-acceleration force.

    ``step(action, n)`` sets ``ctrl`` (MJCF actuator name -> ctrl, N: positive pushes body and wheel apart;
    MuJoCo clamps it to the actuator's ctrlrange), held for ``n`` periods of ``period`` s (a multiple of the
    timestep); ``signals()`` and ``poses()`` read the present time with the present ``ctrl``. No horizon: the
    road function sets the only end. Any MuJoCo warning raises :class:`~bondbench.fullbody.engine.PhysicsError`.
    """

    def __init__(self, car: FullQuarterCar, inputs, period: float) -> None:
        self.car, self.inputs = car, inputs
        model, lay = car.model, car.layout
        self.model, self.dt = model, float(model.opt.timestep)
        self.chunk = steps_per(period, self.dt, "full quarter_car: step period")
        self.period = self.chunk * self.dt
        self.actuators = (lay.actuator.name,) if lay.actuator else ()
        self._mass = model.body_mass[model.dof_bodyid[lay.road_dof]] + model.dof_armature[lay.road_dof]
        self._name = car.origin.name
        self._rec = np.empty((1, 2 + 2 * model.ntendon))
        self._poses = {b: np.array([*car.xpos0[b], 1.0, 0.0, 0.0, 0.0]) for b in BODIES}
        self.data = mujoco.MjData(model)
        self.reset()

    def reset(self) -> None:
        """Back to static equilibrium at t = 0, ctrl zero."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = self.car.qpos_eq
        self._n = 0  # MuJoCo steps taken

    @property
    def time(self) -> float:
        """Simulated time (s): periods taken over the control rate, as the batch run's ``k / sample_rate``."""
        return (self._n // self.chunk) / (1.0 / self.period)

    def _road(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """Road height (m) and rate (m/s) at the next ``count + 1`` step times, from the present one."""
        t = np.arange(self._n, self._n + count + 1) * self.dt
        road = evaluate_inputs(self.inputs, t, INPUTS, "full quarter_car")
        return road["road"], road["road_rate"]

    def step(self, action: dict[str, float] | None = None, n: int = 1) -> None:
        """Advance ``n`` periods with ``action`` held (class docstring)."""
        model, data = self.model, self.data
        for value in actuator_values(action, self.actuators, "full quarter_car").values():
            data.ctrl[self.car.layout.actuator.id] = value
        count = n * self.chunk
        if count <= 0:
            return
        q_road, v_road = self._road(count)
        f_road = self._mass * np.diff(v_road) / self.dt
        lay = self.car.layout
        qpos, qvel, qfrc = data.qpos, data.qvel, data.qfrc_applied
        for j in range(count):
            qpos[lay.road_qpos] = q_road[j]
            qvel[lay.road_dof] = v_road[j]
            qfrc[lay.road_dof] = f_road[j]
            step(model, data, 1, self._name)
            self._n += 1

    def signals(self) -> dict[str, float]:
        """Every signal of ``SIGNALS`` (units there) at the present time."""
        model, data, lay = self.model, self.data, self.car.layout
        q_road, v_road = self._road(0)
        data.qpos[lay.road_qpos] = q_road[0]
        data.qvel[lay.road_dof] = v_road[0]
        mujoco.mj_forward(model, data)
        rec = self._rec
        rec[0, 0], rec[0, 1] = data.qpos[lay.qpos["body"]], data.qpos[lay.qpos["wheel"]]
        nt = model.ntendon
        rec[0, 2 : 2 + nt], rec[0, 2 + nt :] = data.ten_length, data.ten_velocity
        active = float(data.actuator_force[lay.actuator.id] * model.actuator_gear[lay.actuator.id, 0]) \
            if lay.actuator else 0.0  # fmt: skip
        return {TIME.name: self.time, **{k: float(v[0]) for k, v in self.car.signals_of(rec, active).items()}}

    def poses(self) -> dict[str, np.ndarray]:
        """Body name -> (7,) world pose [x y z qw qx qy qz] at the present time (the batch run's bodies)."""
        lay, qpos = self.car.layout, self.data.qpos
        out = {}
        for b in BODIES:
            pose = self._poses[b].copy()
            pose[2] += qpos[lay.qpos[b]] - self.car.qpos_eq[lay.qpos[b]]
            out[b] = pose
        return out
