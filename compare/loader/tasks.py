"""The loader's step-by-step tasks (registered in :mod:`bondbench.compare.suite` by ``TASKS``).

Actions are the operator's levers (mjcf/loader/names.py INPUTS), one action per MJCF control period (the
timestep: the full model sets its controls every step) from the settled, loaded machine. Their ranges: ``steer``
the requests the operator law does not clip (the articulation limit of joint ``artic`` over ``steer_gain``, rad);
``speed``, ``lift_lever`` and ``tilt_lever`` the scenario files' ranges (compare/loader/options.py LIMITS; the
MJCF's drives have no ctrlrange and the law clips the levers to -1..1); ``unload`` 0..1 (released from 0.5).
The references are the reduced model's batch runs of built-in scenarios (milliseconds, computed once).

``drive_path``: follow the path the machine takes in ``loader_turn`` (speed up to 1.5 m/s, articulate 20 degrees),
at its pace; the actions are ``steer`` and ``speed``. Reward per step ``1 / (1 + (d / d_ok)^2)``, d the distance
(m) from the rear axle centre (``x``, ``y``) to the reference's at the same time, d_ok the half track (m, from
the MJCF's wheel sites).

``dig_and_dump``: the work cycle of ``loader_work_cycle``: carry the payload, raise it, dump it where the
reference does; all five levers. The payload counts as delivered when it is released (the tyres' total load falls
below the empty machine's weight plus half the payload's) with the rear axle centre within R of where the
reference stands at its ``unload_time`` and the payload centre (``load_z``) no lower than the reference's there
less the payload's half height; R is the payload's half width (geom ``payload``). Reward 1 on every step from a
delivery on, 0 before it and after a release anywhere else (the payload is then lost).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from bondbench.mjcf.loader.names import INPUTS, SIGNALS
from bondbench.mjcf.names import WHEELS

from ..environment import Actuator, Physics, Task
from ..registry import builtin
from . import runs
from .options import LIMITS

UNLOAD = (0.0, 1.0)  # the unload lever: 0 held, 1 released (the law releases from 0.5)
LEVER_UNITS = {"steer": "rad", "speed": "m/s", "lift_lever": "-", "tilt_lever": "-", "unload": "-"}
PATH_SCENARIO, CYCLE_SCENARIO = "loader_turn", "loader_work_cycle"
PATH_OBSERVED = ("t", "x", "y", "yaw", "artic", "roll", "pitch")
CYCLE_OBSERVED = ("t", "x", "y", "yaw", "artic", "pitch", "boom_angle", "bucket_angle", "lift_cyl_len",
                  "tilt_cyl_len", "load_x", "load_z", *(f"tyre_load_{w}" for w in WHEELS))  # fmt: skip


def actuators(names: tuple[str, ...]) -> tuple[Actuator, ...]:
    """The action entries for the levers ``names``, ranges as the module docstring says."""
    op = runs.full_loader().op
    ranges = {**LIMITS, "steer": (-op.artic_limit / op.steer_gain, op.artic_limit / op.steer_gain), "unload": UNLOAD}
    return tuple(Actuator(n, LEVER_UNITS[n], *ranges[n]) for n in names)


def _units(names: tuple[str, ...]) -> dict[str, str]:
    unit = {s.name: s.unit for s in SIGNALS}
    return {n: unit[n] for n in names}


@cache
def reference(scenario: str) -> dict[str, np.ndarray]:
    """The reduced model's batch run of the built-in ``scenario``: signal name -> samples."""
    result, _ = runs.simulate(builtin()[scenario], "reduced")
    return result.signals


def _physics(scenario: str):
    def physics(model: str) -> Physics:
        return runs.stepper(builtin()[scenario], model)

    return physics


@dataclass
class _PathReward:
    """drive_path's reward (module docstring): the reference's samples every ``dt`` s from t = 0, linear between
    (held after the last)."""

    dt: float
    x: list[float]
    y: list[float]
    d_ok: float

    def __call__(self, s: dict[str, float]) -> float:
        at = min(s["t"] / self.dt, len(self.x) - 1.0)
        i = min(int(at), len(self.x) - 2)
        f = at - i
        dx = s["x"] - (self.x[i] + f * (self.x[i + 1] - self.x[i]))
        dy = s["y"] - (self.y[i] + f * (self.y[i + 1] - self.y[i]))
        return 1.0 / (1.0 + (dx * dx + dy * dy) / self.d_ok**2)


@dataclass
class _Delivery:
    """dig_and_dump's reward (module docstring); its state starts again when time goes back (a new episode)."""

    x: float
    y: float
    z_low: float  # lowest payload centre (m, front frame) that counts
    radius: float  # m
    threshold: float  # N, total tyre load below which the payload has left the machine
    last_t: float = float("inf")
    state: str = "held"  # held, delivered, lost

    def __call__(self, s: dict[str, float]) -> float:
        if s["t"] <= self.last_t:
            self.state = "held"
        self.last_t = s["t"]
        if self.state == "held" and sum(s[f"tyre_load_{w}"] for w in WHEELS) < self.threshold:
            near = (s["x"] - self.x) ** 2 + (s["y"] - self.y) ** 2 <= self.radius**2
            self.state = "delivered" if near and s["load_z"] >= self.z_low else "lost"
        return 1.0 if self.state == "delivered" else 0.0


@cache
def drive_path() -> Task:
    """Follow the turning scenario's path at its pace (module docstring)."""
    ref = reference(PATH_SCENARIO)
    half_track = float(np.mean([abs(y) for _, y in runs.wheel_positions().values()]))
    period = float(runs.full_loader().model.opt.timestep)
    return Task(
        name="drive_path",
        description=__doc__.split("\n\n")[2],
        physics=_physics(PATH_SCENARIO),
        actuators=actuators(("steer", "speed")),
        observations=_units(PATH_OBSERVED),
        reward=_PathReward(1.0 / builtin()[PATH_SCENARIO].sample_rate, list(ref["x"]), list(ref["y"]), half_track),
        duration=builtin()[PATH_SCENARIO].duration,
        period=period,
    )


def dig_and_dump() -> Task:
    """Carry, raise and dump the payload where the work cycle does (module docstring); a new task (and reward
    state) for every environment."""
    scenario = builtin()[CYCLE_SCENARIO]
    ref = reference(CYCLE_SCENARIO)
    at = int(np.searchsorted(ref["t"], scenario.options.unload_time))
    model = runs.full_loader().model
    size = model.geom("payload").size
    payload = float(model.body("payload").mass[0])
    gravity = float(-model.opt.gravity[2])
    empty = float(model.body_mass[1:].sum()) - payload
    return Task(
        name="dig_and_dump",
        description=__doc__.split("\n\n")[3],
        physics=_physics(CYCLE_SCENARIO),
        actuators=actuators(tuple(INPUTS)),
        observations=_units(CYCLE_OBSERVED),
        reward=_Delivery(
            float(ref["x"][at]),
            float(ref["y"][at]),
            float(ref["load_z"][at] - size[2]),
            float(size[1]),
            (empty + 0.5 * payload) * gravity,
        ),  # fmt: skip
        duration=scenario.duration,
        period=float(model.opt.timestep),
    )


TASKS = {"drive_path": drive_path, "dig_and_dump": dig_and_dump}
