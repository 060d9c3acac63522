"""The reduced quarter-car one control period at a time (interface A of the step-by-step environments)."""

from __future__ import annotations

import numpy as np

from bondbench.mjcf.names import TIME
from bondbench.mjcf.quarter_car.names import actuator_values
from bondbench.mjcf.timing import steps_per

from .model import DT, ReducedQuarterCar


class QuarterCarStepper:
    """The reduced quarter-car stepped from its static equilibrium, sample for sample
    :meth:`ReducedQuarterCar.simulate` over the road ``inputs(t)`` (``road``, m; ``road_rate``, m/s).

    ``step(action, n)`` holds ``action`` (MJCF actuator name -> ctrl, N: positive pushes body and wheel apart,
    clamped to the actuator's ctrlrange as MuJoCo clamps it) for ``n`` periods of ``period`` s (a multiple of
    ``dt``); ``signals()`` and ``poses()`` read the present time. No horizon: the road function sets the only end.
    """

    def __init__(self, car: ReducedQuarterCar, inputs, period: float, dt: float = DT) -> None:
        self.car, self.dt = car, float(dt)
        self.steps = steps_per(period, self.dt, "reduced quarter_car: step period")
        self.period = self.steps * self.dt
        self.core = car.system.stepper(car.x_eq, self.dt, None, car.system_inputs(inputs))
        actuator = car.params.actuator
        self.actuators = (actuator.name,) if actuator else ()
        low, high = actuator.ctrlrange if actuator and actuator.ctrlrange else (-np.inf, np.inf)
        self._low, self._high = low, high
        self._poses: dict[str, np.ndarray] = {}

    def reset(self) -> None:
        """Back to static equilibrium at t = 0, ctrl zero."""
        self.core.reset()

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self.core.time

    def step(self, action: dict[str, float] | None = None, n: int = 1) -> None:
        """Advance ``n`` periods with ``action`` held (class docstring); a non-finite state raises
        :class:`~bondbench.mjcf.errors.SimulationError`."""
        values = actuator_values(action, self.actuators, "reduced quarter_car")
        self.core.step({k: min(max(v, self._low), self._high) for k, v in values.items()}, n * self.steps)

    def signals(self) -> dict[str, float]:
        """Every signal of ``SIGNALS`` (units there) at the present time."""
        x = self.core.state
        y = self.car.system.output_values(x, self.core.input_values())
        return {TIME.name: self.time, **{k: float(v) for k, v in self.car.signals_of(x, y).items()}}

    def poses(self) -> dict[str, np.ndarray]:
        """Body name -> (7,) world pose [x y z qw qx qy qz] at the present time (the batch run's bodies)."""
        poses = self.car.poses_of(self.car.heaves(self.core.state), self._poses)
        return {k: v.copy() for k, v in poses.items()}
