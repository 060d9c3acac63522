"""The quarter-car driven live (``bondbench drive quarter_car``): the suspension actuator's force (``susp_act``,
N, positive pushes body and wheel apart; its range the MJCF's, as the ``active_suspension`` task reads it) from
the keyboard or a script, on the vertical rig of :data:`SCENARIO` (one bump, then a flat road for as long as the
session lasts), at the MJCF's control period (``ctrl_rate_hz``) on both models.
"""

from __future__ import annotations

from functools import cache

from ..drive_spec import Control, DriveSpec
from ..registry import builtin
from . import runs

SCENARIO = "quarter_car_bump_30kmh"
KEYS = {"susp_act": ("s", "w")}  # (lower, raise)
PRESSES = 20  # key presses across the force's whole range


def _stepper(model: str):
    stepper = runs.stepper(builtin()[SCENARIO], model)
    return stepper, stepper.period


@cache
def spec() -> DriveSpec:
    """The quarter-car's control and steppers (module docstring)."""
    from .tasks import active_suspension  # noqa: PLC0415 - the suite's modules load only when it is driven

    words = "active suspension force, body and wheel apart +"
    controls = tuple(Control(a.name, a.unit, a.low, a.high, KEYS[a.name], (a.high - a.low) / PRESSES, words)
                     for a in active_suspension().actuators)  # fmt: skip
    return DriveSpec(controls, _stepper, SCENARIO)
