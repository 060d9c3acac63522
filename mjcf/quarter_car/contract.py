"""The quarter-car's active suspension force as both models read it from the compiled scene (the contract's
actuator rule, written once)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco

from ..errors import ModelFileError
from ..files import numeric


@dataclass(frozen=True)
class Actuator:
    """The active suspension force: the MJCF motor's name and id, its force on the suspension per unit ctrl
    (N/ctrl, gain times gear: positive pushes body and wheel apart), its ctrl range (None: unlimited) and the
    control period (s, ``1 / ctrl_rate_hz``: one action each)."""

    name: str
    id: int
    gain: float
    ctrlrange: tuple[float, float] | None
    period: float


def suspension_actuator(model: mujoco.MjModel, origin: str | Path) -> Actuator | None:
    """The scene's active suspension force, None without one (a passive car); contract: at most one actuator,
    a motor (fixed gain, no bias, no activation) on tendon ``susp``, and custom numeric ``ctrl_rate_hz`` (Hz,
    positive) with it; else :class:`ModelFileError`."""
    if model.nu == 0:
        return None
    names = [model.actuator(i).name for i in range(model.nu)]
    i = 0
    if model.nu > 1 or not (
        model.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_TENDON
        and model.actuator_trnid[i, 0] == model.tendon("susp").id
        and model.actuator_dyntype[i] == mujoco.mjtDyn.mjDYN_NONE
        and model.actuator_gaintype[i] == mujoco.mjtGain.mjGAIN_FIXED
        and model.actuator_biastype[i] == mujoco.mjtBias.mjBIAS_NONE
    ):
        raise ModelFileError(f"{origin}: actuators {names}: the quarter-car contract allows one, a motor on tendon "
                             "'susp'")  # fmt: skip
    rate = numeric(model, "ctrl_rate_hz", origin)
    if not rate > 0:
        raise ModelFileError(f"{origin}: custom numeric 'ctrl_rate_hz' must be positive, got {rate:g}")
    limited = bool(model.actuator_ctrllimited[i])
    return Actuator(
        name=names[i],
        id=i,
        gain=float(model.actuator_gainprm[i, 0] * model.actuator_gear[i, 0]),
        ctrlrange=(float(model.actuator_ctrlrange[i, 0]), float(model.actuator_ctrlrange[i, 1])) if limited else None,
        period=1.0 / rate,
    )
