"""The quarter-car's step-by-step tasks (registered in :mod:`bondbench.compare.suite` by ``TASKS``).

``active_suspension``: the suspension actuator of quarter_car.xml (N, positive pushes body and wheel apart,
range from the MJCF) over the left track of an ISO 8608 class C road (seed 1) at 40 km/h, one action per
control period of the MJCF (``ctrl_rate_hz``) for 10 s. Reward per step: ``1 / (1 + (a_z / a_ok)^2)`` with
``a_z = (susp_force - m_s g) / m_s`` the sprung mass's vertical acceleration (m/s^2; the suspension's total
force and the weight are the only forces on it, masses and gravity from the MJCF) and ``a_ok`` the upper limit
of ISO 2631-1's "not uncomfortable" band (Annex C.2.3).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import TIME, Inputs
from bondbench.mjcf.quarter_car.names import SIGNALS

from ..comfort import BANDS
from ..environment import Actuator, Physics, Task
from ..roads import RoadProfile
from . import runs

ROAD_CLASS, ROAD_SEED, SPEED_KMH = "C", 1, 40.0
DURATION = 10.0  # s, one episode
TRACK = 1.0  # m: the car rides the left track, whose profile the track width does not change
COMFORT_LIMIT = BANDS[0][1]  # m/s^2, "not uncomfortable" below it (ISO 2631-1 Annex C.2.3)


@cache
def road() -> Inputs:
    """Road height (m) and rate (m/s) under the tyre: the class C profile at 40 km/h, profile start at t = 0."""
    speed = SPEED_KMH / 3.6
    profile = RoadProfile.generate(ROAD_CLASS, ROAD_SEED, speed * DURATION, TRACK)

    def inputs(t: np.ndarray) -> dict[str, np.ndarray]:
        height, slope = profile.height("left", speed * np.asarray(t, dtype=float))
        return {"road": height, "road_rate": speed * slope}

    return inputs


def _physics(model: str) -> Physics:
    return runs.road_stepper(road(), model)


@cache
def active_suspension() -> Task:
    """Ride comfort over a class C road with the active suspension force (module docstring)."""
    params = runs.reduced_model().params
    actuator = params.actuator
    if actuator is None or actuator.ctrlrange is None:
        raise BondbenchError(f"{params.path}: active_suspension needs the suspension actuator with a ctrlrange")
    weight, mass = params.sprung_mass * params.gravity, params.sprung_mass

    def reward(signals: dict[str, float]) -> float:
        return 1.0 / (1.0 + ((signals["susp_force"] - weight) / mass / COMFORT_LIMIT) ** 2)

    units = {s.name: s.unit for s in SIGNALS}
    return Task(
        name="active_suspension",
        description=__doc__.split("\n\n")[1],
        physics=_physics,
        actuators=(Actuator(actuator.name, "N", *actuator.ctrlrange),),
        observations={s.name: units[s.name] for s in SIGNALS if s.name != TIME.name},
        reward=reward,
        duration=DURATION,
        period=actuator.period,
    )


TASKS = {"active_suspension": active_suspension}
