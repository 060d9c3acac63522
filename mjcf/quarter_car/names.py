"""The quarter-car's signals and inputs, shared by both models (units in each description)."""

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
