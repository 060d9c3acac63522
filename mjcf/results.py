"""The result shape both models return, so the harness treats them alike."""

from __future__ import annotations

from collections.abc import Callable, Sequence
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

    def part(self, start: int, stop: int, stats: RunStats | None = None) -> SimResult:
        """Samples ``start:stop`` (times, signals, poses) as a result of their own, with ``stats`` (default: these)."""
        return SimResult(self.model, self.t[start:stop], {k: v[start:stop] for k, v in self.signals.items()},
                         stats or self.stats, {k: v[start:stop] for k, v in self.poses.items()})  # fmt: skip

    @classmethod
    def joined(cls, parts: Sequence[SimResult], stats: RunStats) -> SimResult:
        """The consecutive ``parts`` of one run as one result with ``stats``."""
        first = parts[0]

        def cat(key: str, name: str) -> np.ndarray:
            return np.concatenate([getattr(p, key)[name] for p in parts])

        return cls(first.model, np.concatenate([p.t for p in parts]), {k: cat("signals", k) for k in first.signals},
                   stats, {k: cat("poses", k) for k in first.poses})  # fmt: skip


Sink = Callable[[SimResult], None]  # takes a run's consecutive parts as they are computed (see ``mjcf.timing``)
