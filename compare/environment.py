"""Step-by-step environments in the manner of dm_control: a :class:`Task` (what is acted on, observed and
rewarded) on a :class:`Physics` (one model of one machine, stepped one control period at a time), wrapped as a
``dm_env.Environment`` by :class:`StepEnvironment`. Machine-specific tasks live in ``compare/<machine>/tasks.py``
(a module-level ``TASKS`` dict, found by :mod:`bondbench.compare.suite`); this module names no machine.

Actions: one float64 vector, one entry per actuator in the order of the spec's name (tab-separated
``"<actuator> [<unit>]"``). An actuator with a range in the MJCF gets a ``BoundedArray`` and out-of-range values
are clipped (MuJoCo clamps ``ctrl`` to ``ctrlrange`` the same way, and dm_control's suite relies on that); an
actuator without one gets an unbounded ``Array``. A wrong shape or a non-finite value is refused (ValueError).
Observations: an ordered dict of scalar float64 arrays keyed by the machine's signal names, each spec named
``"<signal> [<unit>]"``. Any model error while stepping (a MuJoCo warning, a non-finite state) is raised as
:class:`PhysicsError`, a dm_control ``PhysicsError``.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import dm_env
import numpy as np
from dm_control.rl.control import PhysicsError as _DmPhysicsError
from dm_env import specs

from bondbench.mjcf.errors import SimulationError


class PhysicsError(_DmPhysicsError):
    """The model failed while stepping (MuJoCo warning, non-finite state); the message names what and when."""


class Physics(Protocol):
    """One model stepped a period at a time: ``reset()``, ``step(action, n)``, ``signals()``, ``time`` (s). A
    stepper may also offer ``prepare(action)``: make ready what the next ``step(action)`` needs without
    advancing (``bondbench drive`` calls it in a tick's slack)."""

    time: float

    def reset(self) -> None: ...

    def step(self, action: dict[str, float] | None = None, n: int = 1) -> None: ...

    def signals(self) -> dict[str, float]: ...


@dataclass(frozen=True)
class Actuator:
    """An action entry: the MJCF actuator's name, unit and range (None: unbounded)."""

    name: str
    unit: str
    low: float | None = None
    high: float | None = None


@dataclass(frozen=True)
class Task:
    """What varies in one task: ``physics(model)`` builds the stepped model (``"reduced"`` or ``"fullbody"``),
    ``actuators`` and ``observations`` (signal name -> unit) define the specs, ``reward(signals)`` (in [0, 1])
    rates one step, an episode lasts ``duration`` s of ``period`` s steps."""

    name: str
    description: str
    physics: Callable[[str], Physics]
    actuators: tuple[Actuator, ...]
    observations: dict[str, str]
    reward: Callable[[dict[str, float]], float]
    duration: float
    period: float


class StepEnvironment(dm_env.Environment):
    """A task on one model as a ``dm_env.Environment`` (conventions in the module docstring)."""

    def __init__(self, task: Task, model: str) -> None:
        self.task, self.model = task, model
        self.physics = task.physics(model)
        self._n_steps = round(task.duration / task.period)
        self._k = 0
        self._reset_next = True
        names = "\t".join(f"{a.name} [{a.unit}]" for a in task.actuators)
        bounded = all(a.low is not None and a.high is not None for a in task.actuators)
        if bounded:
            self._action_spec = specs.BoundedArray(
                (len(task.actuators),), np.float64, [a.low for a in task.actuators],
                [a.high for a in task.actuators], name=names,
            )  # fmt: skip
        else:
            self._action_spec = specs.Array((len(task.actuators),), np.float64, name=names)

    def reset(self) -> dm_env.TimeStep:
        self.physics.reset()
        self._k = 0
        self._reset_next = False
        return dm_env.restart(self._observe())

    def step(self, action) -> dm_env.TimeStep:
        if self._reset_next:
            return self.reset()
        values = self._action(action)
        try:
            self.physics.step(dict(zip((a.name for a in self.task.actuators), values, strict=True)), 1)
            obs = self._observe()
        except SimulationError as err:
            raise PhysicsError(str(err)) from err
        self._k += 1
        reward = float(self.task.reward({k: float(v) for k, v in obs.items()}))
        if self._k >= self._n_steps:
            self._reset_next = True
            return dm_env.truncation(reward, obs)
        return dm_env.transition(reward, obs)

    def _action(self, action) -> np.ndarray:
        """The action as floats, checked (shape, finite) and clipped into a bounded spec."""
        values = np.asarray(action, dtype=np.float64).reshape(-1) if np.ndim(action) else np.array([action], float)
        if values.shape != self._action_spec.shape:
            raise ValueError(f"action: expected shape {self._action_spec.shape} ({self._action_spec.name}), "
                             f"got {np.shape(action)}")  # fmt: skip
        if not np.isfinite(values).all():
            raise ValueError(f"action: not finite ({values}) for {self._action_spec.name}")
        if isinstance(self._action_spec, specs.BoundedArray):
            values = np.clip(values, self._action_spec.minimum, self._action_spec.maximum)
        return values

    def _observe(self) -> OrderedDict:
        signals = self.physics.signals()
        return OrderedDict((name, np.asarray(signals[name], np.float64)) for name in self.task.observations)

    def observation_spec(self) -> OrderedDict:
        return OrderedDict((name, specs.Array((), np.float64, name=f"{name} [{unit}]"))
                           for name, unit in self.task.observations.items())  # fmt: skip

    def action_spec(self) -> specs.Array:
        return self._action_spec
