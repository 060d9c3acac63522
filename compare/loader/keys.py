"""The wheel loader driven live (``bondbench drive loader``): the operator's five levers (mjcf/loader/names.py
INPUTS: steer, speed, lift, tilt, unload) from the keyboard or a script, on the flat ground of :data:`SCENARIO`
from the settled, loaded machine. The reduced model steps at :data:`REDUCED_RATE_HZ`, the full model one MJCF
timestep per tick (400 Hz at the built-in 2.5 ms). The levers' ranges are the loader tasks' action ranges
(compare/loader/tasks.py ``actuators``); a key press moves a lever by 1/:data:`PRESSES` of its range, and the
dump key releases the payload (released, it stays released: the operator law's rule).
"""

from __future__ import annotations

from functools import cache

from bondbench.mjcf.loader.names import INPUTS

from ..drive_spec import Control, DriveSpec
from ..registry import builtin
from . import runs

SCENARIO = "loader_static"  # flat ground, bucket carried low and loaded
REDUCED_RATE_HZ = 1000.0  # a training simulator's control rate
# lever -> (lower key, raise key); unload has one key, a toggle
KEYS = {"steer": ("d", "a"), "speed": ("s", "w"), "lift_lever": ("f", "r"), "tilt_lever": ("g", "t"),
        "unload": ("", "u")}  # fmt: skip
PRESSES = 20  # key presses across a lever's whole range


def _stepper(model: str):
    period = 1.0 / REDUCED_RATE_HZ if model == "reduced" else None
    stepper = runs.stepper(builtin()[SCENARIO], model, period=period)
    return stepper, stepper.period


@cache
def spec() -> DriveSpec:
    """The loader's levers, keys and steppers (module docstring)."""
    from .tasks import actuators  # noqa: PLC0415 - the suite's modules load only when the loader is driven

    controls = []
    for lever in actuators(tuple(INPUTS)):
        toggle = lever.name == "unload"
        step = lever.high - lever.low if toggle else (lever.high - lever.low) / PRESSES
        neutral = max(lever.low, min(0.0, lever.high))  # zero, or the range's end nearest it
        controls.append(Control(lever.name, lever.unit, lever.low, lever.high, KEYS[lever.name], step,
                                INPUTS[lever.name], neutral=neutral, toggle=toggle))  # fmt: skip
    return DriveSpec(tuple(controls), _stepper, SCENARIO)
