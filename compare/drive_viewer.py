"""dm_control's interactive viewer on a full-model environment of the suite (where a display exists).

``dm_control.viewer.launch`` needs ``env.physics`` to be a dm_control ``mujoco.Physics``. The suite's full-model
environments step the plain ``mujoco`` bindings (their ``physics`` is bondbench's stepper), so
:class:`ViewerEnvironment` hands the viewer a ``Physics`` wrapped around the stepper's own ``MjData``
(``dm_control.mujoco.wrapper.MjData`` takes an existing ``mujoco.MjData`` without copying): the viewer draws,
and its mouse perturbations push, exactly what the stepper steps. (``Physics.from_model`` with a plain
``mujoco.MjModel`` fails, spec-built or XML-built alike: it wants dm_control's own ``wrapper.MjModel``.)
The viewer paces by ``physics.data.time``; an unbounded action spec is shown as bounded by the largest floats,
so that its default action (the middle of the range) is zero.
"""

from __future__ import annotations

from collections.abc import Callable

import dm_env
import numpy as np
from dm_control.mujoco import Physics, wrapper
from dm_env import specs

from bondbench.mjcf.errors import BondbenchError

from .environment import StepEnvironment


class ViewerEnvironment(dm_env.Environment):
    """``env`` (a full-model :class:`StepEnvironment`) with a dm_control ``physics`` sharing its MjData."""

    def __init__(self, env: StepEnvironment) -> None:
        if getattr(env.physics, "data", None) is None:
            raise BondbenchError(f"viewer: the {env.model} model of task {env.task.name} has no MuJoCo data to show "
                                 "(the viewer shows full models: model='fullbody')")  # fmt: skip
        self.env = env
        self._physics: Physics | None = None

    @property
    def physics(self) -> Physics:
        """A dm_control ``Physics`` on the stepper's present ``MjData`` (a reset may replace it: wrapped anew)."""
        data = self.env.physics.data
        if self._physics is None or self._physics.data.ptr is not data:
            self._physics = Physics(wrapper.MjData(data))
        return self._physics

    def reset(self) -> dm_env.TimeStep:
        return self.env.reset()

    def step(self, action) -> dm_env.TimeStep:
        return self.env.step(action)

    def observation_spec(self):
        return self.env.observation_spec()

    def action_spec(self) -> specs.BoundedArray:
        spec = self.env.action_spec()
        if isinstance(spec, specs.BoundedArray):
            return spec
        big = np.finfo(spec.dtype).max  # unbounded, with a finite midpoint: the viewer's default action is zero
        return specs.BoundedArray(spec.shape, spec.dtype, -big, big, name=spec.name)


def launch(machine: str, task: str, policy: Callable[[dm_env.TimeStep], np.ndarray] | None = None) -> None:
    """Open dm_control's viewer on ``task`` of ``machine`` on the full model (needs a display; ``policy(time_step)``
    gives each action, None: the viewer's default, each action at the middle of its range or zero)."""
    from dm_control import viewer  # noqa: PLC0415 - GLFW is loaded only when a window is opened

    from .suite import load  # noqa: PLC0415

    viewer.launch(lambda: ViewerEnvironment(load(machine, task, "fullbody")), policy=policy,
                  title=f"bondbench {machine}/{task} (full model)")  # fmt: skip
