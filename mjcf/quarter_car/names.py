"""The quarter-car's signals and inputs, shared by both models (units in each description)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ..errors import BondbenchError
from ..names import TIME, Signal

SIGNALS: tuple[Signal, ...] = (
    TIME,
    Signal("body_heave", "m", "sprung mass vertical displacement from equilibrium, up +"),
    Signal("wheel_heave", "m", "unsprung (wheel) mass vertical displacement from equilibrium, up +"),
    Signal("susp_defl", "m", "suspension deflection from equilibrium, compression +"),
    Signal("susp_force", "N", "total suspension force (spring + damper + active), compression +"),
    Signal("tyre_defl", "m", "tyre deflection from equilibrium, compression +"),
    Signal("tyre_load", "N", "total vertical tyre load on the road (spring + damper; linear: no lift-off)"),
)

INPUTS: dict[str, str] = {
    "road": "road height under the tyre (m)",
    "road_rate": "vertical road velocity under the tyre (m/s)",
}


def actuator_values(action: Mapping[str, float] | None, actuators: Sequence[str], who: str) -> dict[str, float]:
    """The ctrl values of ``action`` (actuator name -> value), each a float; an actuator not in ``actuators`` or a
    non-finite value raises a BondbenchError naming ``who`` (the model) and the actuator."""
    values = {}
    for name, value in (action or {}).items():
        if name not in actuators:
            raise BondbenchError(f"{who}: no actuator {name!r} to drive (actuators: {list(actuators)})")
        if not math.isfinite(value):
            raise BondbenchError(f"{who}: actuator {name!r}: ctrl is not finite ({value})")
        values[name] = float(value)
    return values
