"""The loader's signals and inputs, shared by both models (units in each description)."""

from __future__ import annotations

import math
from collections.abc import Mapping

from ..errors import BondbenchError
from ..names import TIME, Signal, per_wheel, rigid_body

SIGNALS: tuple[Signal, ...] = tuple(
    [TIME]
    + rigid_body("", "chassis (rear frame)")
    + [
        Signal("yaw", "rad", "rear-frame heading, anticlockwise from above +"),
        Signal("x", "m", "rear-frame reference point, world x"),
        Signal("y", "m", "rear-frame reference point, world y"),
        Signal("axle_roll", "rad", "oscillating rear axle roll relative to the rear frame, left wheel up +"),
        Signal("artic", "rad", "articulation angle, front frame relative to rear, left turn +"),
        Signal("boom_angle", "rad", "lift arm angle above horizontal in the front frame"),
        Signal("bucket_angle", "rad", "bucket angle relative to the lift arm"),
        Signal("lift_cyl_len", "m", "lift cylinder length, pin to pin"),
        Signal("tilt_cyl_len", "m", "tilt cylinder length, pin to pin"),
        Signal("load_x", "m", "payload centre, forward of the front-frame origin"),
        Signal("load_z", "m", "payload centre, above the front-frame origin"),
    ]
    + per_wheel("tyre_defl", "m", "tyre deflection from equilibrium, compression +")
    + per_wheel("tyre_load", "N", "total vertical tyre load on the ground")
)

INPUTS: dict[str, str] = {
    "steer": "steering-wheel command, as the articulation angle it asks for (rad, left +)",
    "speed": "commanded travel speed of the rear frame (m/s, forward +)",
    "lift_lever": "lift lever, -1 (lower) .. +1 (raise)",
    "tilt_lever": "tilt lever, -1 (dump) .. +1 (roll back)",
    "unload": "0 while the payload is held, 1 once it is released",
}


def hold_levers(levers: dict[str, float], action: Mapping[str, float] | None, who: str) -> bool:
    """Hold the levers of ``action`` (names of ``INPUTS``) in ``levers``; whether any changed. An unknown or
    non-finite lever raises a BondbenchError naming ``who`` (the model) and the lever."""
    changed = False
    for name, value in (action or {}).items():
        if name not in INPUTS:
            raise BondbenchError(f"{who}: no lever {name!r} (levers: {', '.join(INPUTS)})")
        if not math.isfinite(value):
            raise BondbenchError(f"{who}: lever {name!r} is not finite ({value})")
        changed |= float(value) != levers[name]
        levers[name] = float(value)
    return changed
