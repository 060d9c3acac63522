"""The result shape both models return, so the harness treats them alike."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class RunStats:
    """How a run was computed: wall time (s) of the simulation itself, fixed steps taken, RHS evaluations."""

    wall_time_s: float
    steps: int
    rhs_calls: int
    integrator: str
    timestep_s: float


@dataclass
class SimResult:
    """Sampled trajectories of one model on one scenario.

    ``signals`` maps names from :mod:`bondbench.mjcf.names` to arrays aligned with ``t`` (s).
    ``poses`` maps body names to ``(n, 7)`` arrays ``[x, y, z, qw, qx, qy, qz]`` in the world frame (m, MuJoCo
    quaternion order), for the 3D view.
    """

    model: str
    t: np.ndarray
    signals: dict[str, np.ndarray]
    stats: RunStats
    poses: dict[str, np.ndarray] = field(default_factory=dict)
