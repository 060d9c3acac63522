"""Every number the reduced quarter-car needs, read from the compiled quarter-car scene (the one source)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco

from bondbench.mjcf import model_path
from bondbench.mjcf.errors import ModelFileError
from bondbench.mjcf.files import compile_file
from bondbench.mjcf.quarter_car.contract import Actuator, suspension_actuator


@dataclass(frozen=True)
class QuarterCarParams:
    """Sprung and unsprung masses (kg), suspension and tyre stiffness (N/m) and damping (N s/m), gravity
    (m/s^2, positive), the two bodies' centres of mass at qpos0 (m, world) for the 3D view, and the active
    suspension force (None: a scene without one, a passive car)."""

    path: Path
    sprung_mass: float
    unsprung_mass: float
    susp_stiffness: float
    susp_damping: float
    tyre_stiffness: float
    tyre_damping: float
    gravity: float
    pos0: dict[str, tuple[float, float, float]]
    actuator: Actuator | None

    @classmethod
    def from_mjcf(cls, path: str | Path | None = None) -> QuarterCarParams:
        """Read from a quarter-car scene (default: the built-in ``mjcf/quarter_car/scene.xml``)."""
        path = Path(path) if path is not None else model_path("quarter_car", "scene.xml")
        model = compile_file(path)

        def get(kind: str, name: str):
            try:
                return getattr(model, kind)(name)
            except KeyError:
                raise ModelFileError(f"{path}: missing {kind} '{name}' (quarter-car contract)") from None

        body, wheel = get("body", "body"), get("body", "wheel")
        susp, tyre = get("tendon", "susp"), get("tendon", "tyre")
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        return cls(
            path=path,
            sprung_mass=float(body.mass[0]),
            unsprung_mass=float(wheel.mass[0]),
            susp_stiffness=float(model.tendon_stiffness[susp.id]),
            susp_damping=float(model.tendon_damping[susp.id]),
            tyre_stiffness=float(model.tendon_stiffness[tyre.id]),
            tyre_damping=float(model.tendon_damping[tyre.id]),
            gravity=float(-model.opt.gravity[2]),
            pos0={b: tuple(float(v) for v in data.body(b).xpos) for b in ("body", "wheel")},
            actuator=suspension_actuator(model, path),
        )
