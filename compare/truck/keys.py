"""The truck driven live (``bondbench drive truck``): the rear suspensions' active forces (the MJCF's motors
``susp_act_rl/rr``, N, compression +) from the keyboard or a script, on the vertical rig of the scenario
:data:`SCENARIO` (one bump under the front tyres, then a flat road for as long as the session lasts), at the
controllers' period of the MJCF (``ctrl_rate_hz``) on both models.

The motors are unbounded in the MJCF; a command is held within +/- the rear suspension's static force (what
holds the body up at equilibrium, read from the reduced model at rest), stepped a tenth of that per key press.
"""

from __future__ import annotations

from functools import cache

from ..drive_spec import Control, DriveSpec
from ..registry import builtin
from . import runs

SCENARIO = "truck_rig_60kmh_passive"
KEYS = {"susp_act_rl": ("s", "w"), "susp_act_rr": ("k", "i")}  # (lower, raise)
STEPS = 10  # key presses from neutral to the end of the range


def _stepper(model: str):
    scenario, period = builtin()[SCENARIO], runs.full_truck().gains.ts
    truck = runs.reduced_truck() if model == "reduced" else runs.full_truck(scenario.options.rig)
    return truck.stepper(runs.inputs(scenario), period), period


@cache
def spec() -> DriveSpec:
    """The truck's controls and steppers (module docstring)."""
    rest, _ = _stepper("reduced")
    static = rest.signals()
    controls = []
    for name, keys in KEYS.items():
        limit = abs(static[name.replace("susp_act", "susp_force")])
        side = "left" if name.endswith("l") else "right"
        controls.append(Control(name, "N", -limit, limit, keys, limit / STEPS, f"rear {side} active force"))
    return DriveSpec(tuple(controls), _stepper, SCENARIO)
