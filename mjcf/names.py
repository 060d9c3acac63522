"""The one documented list of signal and input names shared by both models of each machine.

Conventions (SPEC §2): SI units; world x forward, y left, z up; roll and pitch are right-handed rotations
about x and y (positive roll lifts the left side, positive pitch lowers the nose); springs and suspension
deflections are positive in compression; every displacement is measured from static equilibrium; forces and
loads are totals (static + dynamic). Wheel suffixes: ``fl fr rl rr``.
"""

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from .errors import BondbenchError

WHEELS: tuple[str, ...] = ("fl", "fr", "rl", "rr")


@dataclass(frozen=True)
class Signal:
    """A named scalar signal with its unit and meaning (goes into the MCAP JSON schema)."""

    name: str
    unit: str
    description: str


def _per_wheel(prefix: str, unit: str, what: str) -> list[Signal]:
    return [Signal(f"{prefix}_{w}", unit, f"{what}, wheel {w}") for w in WHEELS]


def _body(prefix: str, what: str) -> list[Signal]:
    p = f"{prefix}_" if prefix else ""
    return [
        Signal(f"{p}heave", "m", f"{what} vertical displacement of the centre of mass from equilibrium, up +"),
        Signal(f"{p}roll", "rad", f"{what} roll angle from equilibrium, left side up +"),
        Signal(f"{p}pitch", "rad", f"{what} pitch angle from equilibrium, nose down +"),
    ]


TIME = Signal("t", "s", "simulated time")

TRUCK_SIGNALS: tuple[Signal, ...] = tuple(
    [TIME]
    + _body("base", "base frame")
    + _body("cab", "cab")
    + _body("cargo", "cargo")
    + _per_wheel("susp_defl", "m", "suspension deflection from equilibrium, compression +")
    + _per_wheel("susp_force", "N", "total suspension force (spring + damper + active), compression +")
    + _per_wheel("tyre_defl", "m", "tyre deflection from equilibrium, compression +")
    + _per_wheel("tyre_load", "N", "total vertical tyre load on the road")
)

LOADER_SIGNALS: tuple[Signal, ...] = tuple(
    [TIME]
    + _body("", "chassis (rear frame)")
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
    + _per_wheel("tyre_defl", "m", "tyre deflection from equilibrium, compression +")
    + _per_wheel("tyre_load", "N", "total vertical tyre load on the ground")
)

SIGNALS: dict[str, tuple[Signal, ...]] = {"truck": TRUCK_SIGNALS, "loader": LOADER_SIGNALS}

# Inputs: a scenario gives a vectorised function of time returning these arrays by name.
TRUCK_INPUTS: dict[str, str] = {
    **{f"road_{w}": f"road height under wheel {w} (m)" for w in WHEELS},
    **{f"road_rate_{w}": f"vertical road velocity under wheel {w} (m/s)" for w in WHEELS},
}
LOADER_INPUTS: dict[str, str] = {
    "steer": "steering-wheel command, as the articulation angle it asks for (rad, left +)",
    "speed": "commanded travel speed of the rear frame (m/s, forward +)",
    "lift_lever": "lift lever, -1 (lower) .. +1 (raise)",
    "tilt_lever": "tilt lever, -1 (dump) .. +1 (roll back)",
    "unload": "0 while the payload is held, 1 once it is released",
}
INPUTS: dict[str, dict[str, str]] = {"truck": TRUCK_INPUTS, "loader": LOADER_INPUTS}


def signal_names(machine: str) -> list[str]:
    """Names of every signal of ``machine`` ("truck" or "loader"), ``t`` first."""
    return [s.name for s in SIGNALS[machine]]


def evaluate_inputs(
    inputs: Callable[[np.ndarray], dict[str, np.ndarray]], t: np.ndarray, names: Iterable[str], who: str
) -> dict[str, np.ndarray]:
    """The named inputs of a vectorised ``inputs(t)``, each finite and shaped like ``t`` (s).

    A missing or non-finite input raises :class:`BondbenchError` naming ``who``, the input and the time.
    """
    values = inputs(t)
    out = {}
    for name in names:
        if name not in values:
            raise BondbenchError(f"{who}: input {name!r} is missing (given: {sorted(values)})")
        v = np.broadcast_to(np.asarray(values[name], dtype=float), t.shape)
        bad = ~np.isfinite(v)
        if bad.any():
            raise BondbenchError(f"{who}: input {name!r} is not finite at t = {t[bad][0]:.6g} s")
        out[name] = v
    return out
