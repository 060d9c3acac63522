"""The truck's signals and inputs, shared by both models (units in each description).

Accelerations are measured in each model at the sample times (the reduced model from its momentum derivatives,
the full model from MuJoCo's ``qacc`` and site accelerations), never by differentiating samples. The points
``POINTS`` are sites of truck.xml on a body; their accelerations are the translational accelerations of the
point in world axes (x forward, y left, z up), gravity excluded.
"""

from ..names import TIME, WHEELS, Signal, per_wheel, rigid_body

SCENES: dict[str, str] = {"vertical": "scene_rig.xml", "drive": "scene.xml"}  # rig -> its scene file
BODIES: tuple[str, ...] = ("base", "cab", "cargo")
POINTS: dict[str, str] = {"seat": "cab", "cargo_floor": "cargo"}  # site name -> the body it is fixed to
AXES: tuple[str, ...] = ("x", "y", "z")


def body_accelerations(prefix: str, what: str) -> list[Signal]:
    """Heave (m/s^2), roll and pitch (rad/s^2) accelerations of a body, ``<prefix>_<dof>_acc``."""
    return [
        Signal(f"{prefix}_heave_acc", "m/s^2", f"{what} vertical acceleration of the centre of mass, up +"),
        Signal(f"{prefix}_roll_acc", "rad/s^2", f"{what} roll angular acceleration, left side up +"),
        Signal(f"{prefix}_pitch_acc", "rad/s^2", f"{what} pitch angular acceleration, nose down +"),
    ]


def point_accelerations(point: str, what: str) -> list[Signal]:
    """Fore-aft, lateral and vertical acceleration (m/s^2) of a point, ``<point>_<axis>_acc``."""
    sense = {"x": "fore-aft, forward +", "y": "lateral, left +", "z": "vertical, up +"}
    return [Signal(f"{point}_{a}_acc", "m/s^2", f"{what} {sense[a]} acceleration (world axes)") for a in AXES]


SIGNALS: tuple[Signal, ...] = tuple(
    [TIME]
    + rigid_body("base", "base frame")
    + rigid_body("cab", "cab")
    + rigid_body("cargo", "cargo")
    + per_wheel("susp_defl", "m", "suspension deflection from equilibrium, compression +")
    + per_wheel("susp_force", "N", "total suspension force (spring + damper + active), compression +")
    + per_wheel("tyre_defl", "m", "tyre deflection from equilibrium, compression +")
    + per_wheel("tyre_load", "N", "total vertical tyre load on the road")
    + body_accelerations("base", "base frame")
    + body_accelerations("cab", "cab")
    + body_accelerations("cargo", "cargo")
    + point_accelerations("seat", "driver's seat surface (site seat on the cab)")
    + point_accelerations("cargo_floor", "cargo floor (site cargo_floor on the cargo)")
)

INPUTS: dict[str, str] = {
    **{f"road_{w}": f"road height under wheel {w} (m)" for w in WHEELS},
    **{f"road_rate_{w}": f"vertical road velocity under wheel {w} (m/s)" for w in WHEELS},
}
