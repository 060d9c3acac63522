"""Static equilibrium of a MuJoCo model by Newton's method on the inverse-dynamics residual."""

from __future__ import annotations

import mujoco
import numpy as np

from bondbench.mjcf.errors import SimulationError


def residual(model: mujoco.MjModel, data: mujoco.MjData, dofs: np.ndarray) -> np.ndarray:
    """Generalised force (N or N m) still needed on ``dofs`` to hold ``data.qpos`` at rest (qvel = qacc = 0)."""
    data.qvel[:] = 0.0
    data.qacc[:] = 0.0
    mujoco.mj_inverse(model, data)
    return data.qfrc_inverse[dofs].copy()


def static_equilibrium(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    dofs: np.ndarray,
    tol: float,
    max_iter: int = 30,
    step: float = 1e-6,
    name: str = "model",
) -> int:
    """Move ``data.qpos`` along ``dofs`` (others held) until the residual is below ``tol``; return iterations.

    The Jacobian is a central difference (``step`` m or rad) in the tangent space; raises
    :class:`SimulationError` if Newton has not converged after ``max_iter`` iterations.
    """
    dofs = np.asarray(dofs, dtype=int)
    for iteration in range(max_iter):
        r = residual(model, data, dofs)
        if np.max(np.abs(r)) < tol:
            return iteration
        jac = np.empty((dofs.size, dofs.size))
        base = data.qpos.copy()
        for col, dof in enumerate(dofs):
            sides = []
            for sign in (1.0, -1.0):
                dq = np.zeros(model.nv)
                dq[dof] = sign * step
                data.qpos[:] = base
                mujoco.mj_integratePos(model, data.qpos, dq, 1.0)
                sides.append(residual(model, data, dofs))
            jac[:, col] = (sides[0] - sides[1]) / (2.0 * step)
        data.qpos[:] = base
        dq = np.zeros(model.nv)
        dq[dofs] = np.linalg.solve(jac, -r)
        mujoco.mj_integratePos(model, data.qpos, dq, 1.0)
    raise SimulationError(f"{name}: static equilibrium not found in {max_iter} Newton iterations")
