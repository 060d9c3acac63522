"""Loading MJCF with clear errors and stepping MuJoCo so that a diverged run can never pass as a result."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from bondbench.mjcf.errors import BondbenchError, ModelFileError, SimulationError
from bondbench.mjcf.files import one_line, require_file

INTEGRATORS: dict[str, mujoco.mjtIntegrator] = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}


class PhysicsError(SimulationError):
    """MuJoCo raised a warning (e.g. ``mjWARN_BADQACC``) while stepping; names the warning and the time."""


def load_spec(path: str | Path) -> mujoco.MjSpec:
    """Parse an MJCF file into an editable spec; a missing or malformed file raises :class:`ModelFileError`."""
    path = require_file(path)
    try:
        return mujoco.MjSpec.from_file(str(path))
    except ValueError as err:
        raise ModelFileError(f"{path}: {one_line(err)}") from None


def apply_setting(spec: mujoco.MjSpec, integrator: str | None = None, timestep: float | None = None) -> None:
    """Override the spec's integrator (a name of :data:`INTEGRATORS`) and timestep (s); None keeps the MJCF's.
    An unknown integrator or a timestep that is not positive raises :class:`BondbenchError`."""
    if integrator is not None:
        if integrator not in INTEGRATORS:
            raise BondbenchError(f"integrator: unknown '{integrator}' (valid: {', '.join(INTEGRATORS)})")
        spec.option.integrator = INTEGRATORS[integrator]
    if timestep is not None:
        if not timestep > 0.0:
            raise BondbenchError(f"timestep: must be > 0 s (got {timestep})")
        spec.option.timestep = timestep


def integrator_name(model: mujoco.MjModel) -> str:
    """The model's integrator as a name of :data:`INTEGRATORS` (lower case, e.g. ``euler``)."""
    return mujoco.mjtIntegrator(model.opt.integrator).name.removeprefix("mjINT_").lower()


def compile_spec(spec: mujoco.MjSpec, origin: str | Path = "<spec>") -> mujoco.MjModel:
    """Compile a spec; a compile error raises :class:`ModelFileError` naming ``origin`` and MuJoCo's reason."""
    try:
        model = spec.compile()
    except ValueError as err:
        raise ModelFileError(f"{origin}: {one_line(err)}") from None
    # Never let MuJoCo silently reset a diverged state: we check warnings after every step instead.
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
    return model


def step(model: mujoco.MjModel, data: mujoco.MjData, nstep: int = 1, name: str = "") -> None:
    """Advance ``nstep`` steps; raise :class:`PhysicsError` on any MuJoCo warning or non-finite state."""
    mujoco.mj_step(model, data, nstep)
    check(model, data, name)


def check(model: mujoco.MjModel, data: mujoco.MjData, name: str = "") -> None:
    """Raise :class:`PhysicsError` if MuJoCo warned since the last check.

    MuJoCo's own checks after each step (``mj_checkPos/Vel/Acc``) flag NaN, inf and huge values as
    ``mjWARN_BADQPOS/BADQVEL/BADQACC``; with autoreset disabled the state is kept, so the warning is final.
    """
    counts = data.warning.number
    if np.count_nonzero(counts):
        i = int(np.flatnonzero(counts)[0])
        kind = mujoco.mjtWarning(i).name
        info = int(data.warning.lastinfo[i])
        counts[:] = 0
        raise PhysicsError(f"{name or 'model'}: MuJoCo warning {kind} (index {info}) at t = {data.time:.6g} s")
