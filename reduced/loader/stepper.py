"""The reduced loader one control period at a time, horizon-free: the operator's levers in, the signals out.

Each :meth:`ReducedLoaderStepper.step` takes its stage inputs from the model's own stage-input pipeline
(:meth:`~.model.ReducedLoader._stage_inputs`: the operator law, the drives, the linkage, the path, the road,
the loads) on a stretch of the RK4 stage grid and advances the compiled bond graph over the period with the
system's step kernel (:meth:`~bondbench.reduced.bondgraph.System.stepper`). Lever ``k`` acts on the stages of
period ``k``, ``(kP, (k+1)P]``, the first stage of the run on lever 0. A stretch starts two stages before a
period (the recursions of the operator, drives, path, speed lag and road search continue from the last stretch's
values there, :class:`.operator.Start`) and runs AHEAD stages past the last period it covers with the levers
held, so the central differences of the pipeline are interior at every stage a period integrates. A lever change
starts a stretch of one period; while the levers stay, each new stretch covers twice as many (the pipeline's cost
is mostly per call), and the values are the same as one stretch a period would give.

Against the batch run of the same lever samples (:meth:`~.model.ReducedLoader.simulate`) what differs is what
the batch sees ahead. Its central differences at a period's last stage take the next period's lever (a speed
step, a release's jump of the linkage): that stage ends one period (RK4's k4) and starts the next (k1), and the
stepper, causal, learns the lever only for the second; it adds what the first missed to the second (k1 takes
2 u_new - u_old), so a lever step's impulse is the batch's and only its timing within the step differs. And the
batch solves its linkage on every LINKAGE_EVERY-th stage of the whole run and interpolates between; the stepper
solves it on every stage of its stretch. Measured on the built-in scenarios in the README ("Step by step");
tests/test_loader_step.py holds the exact cases.
"""

from __future__ import annotations

import math

import numpy as np

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.loader.names import INPUTS
from bondbench.mjcf.names import WHEELS
from bondbench.mjcf.timing import steps_per

from .model import ReducedLoader
from .operator import Start

MAX_BLOCK = 64  # periods a stretch covers at most while the levers stay
BACK = 2  # stages of the last stretch the next one starts from (central differences of rates: two)
AHEAD = 4  # stages past the period's end, the lever held (the extended variant's passes on bumps move its one-sided
# end a stage in each: central differences of rates need two, each of two passes one more)


class ReducedLoaderStepper:
    """The reduced loader stepped a period at a time (the Physics protocol of ``compare/environment.py``).

    ``step(action, n)`` holds ``action`` (names of ``INPUTS``: steer rad, speed m/s, lift_lever and tilt_lever
    -1..1, unload 0/1; a name left out keeps its last value, all 0 at the start) for ``n`` periods of
    ``period`` s; ``signals()`` and ``poses()`` read the present time, ``time`` (s).
    """

    def __init__(self, loader: ReducedLoader, period: float) -> None:
        if not period > 0:
            raise BondbenchError(f"reduced loader: step period must be > 0 s (got {period})")
        self.loader, self.period = loader, float(period)
        self.dt = loader.step_for(self.period)
        self.steps = steps_per(self.period, self.dt, "reduced loader: step period")
        self._h = 0.5 * self.dt
        self._pending: dict[str, np.ndarray] = {}
        home = dict(zip(loader.system.inputs, loader.u_home, strict=True))
        self._home = {k: np.full(1, v) for k, v in home.items()}
        self.core = loader.system.stepper(loader.x_eq, self.dt, None, self._stage_values)
        self._rest_sample: tuple[dict, dict] | None = None
        self.reset()

    def _stage_values(self, t: np.ndarray) -> dict[str, np.ndarray]:
        """The bond graph's inputs the core asks for: the period's stages (its step), else the home row (its
        stability check at reset)."""
        return self._pending if len(t) > 1 else self._home

    def reset(self) -> None:
        """Back to static equilibrium at t = 0, every lever 0, the payload held."""
        self.core.reset()
        self._k = 0  # periods taken
        self._levers = dict.fromkeys(INPUTS, 0.0)
        self._grid: dict | None = None  # the last stretch's pipeline values
        self._u: dict[str, np.ndarray] | None = None  # ... and its levers
        self._first = 0  # global stage index of the last stretch's first sample
        self._values: dict[str, np.ndarray] | None = None  # the stretch's stage inputs
        self._covered = 0  # global stage index of the last period end the stretch covers
        self._block = 1  # periods of the stretch
        self._changed = True  # a lever changed since the stretch was made
        self._ended: tuple[dict, int] | None = None  # the stage inputs the last period ended on: stretch, index
        self._present: tuple[int, dict] | None = None  # the present stage in the stretch, its stage inputs
        self._now: tuple[dict, dict | None] | None = None

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self._k * self.period

    def step(self, action: dict[str, float] | None = None, n: int = 1) -> None:
        """Advance ``n`` periods with ``action`` held (see the class docstring); a BondbenchError for an unknown
        or non-finite lever, a SimulationError (time and state) for a non-finite state."""
        for name, value in (action or {}).items():
            if name not in INPUTS:
                raise BondbenchError(f"reduced loader: no lever {name!r} (levers: {', '.join(INPUTS)})")
            if not math.isfinite(value):
                raise BondbenchError(f"reduced loader: lever {name!r} is not finite ({value})")
            self._changed |= float(value) != self._levers[name]
            self._levers[name] = float(value)
        for _ in range(int(n)):
            self._period()

    def _period(self) -> None:
        """One period: its stage inputs (from the stretch that covers it, a new one after a lever change), then the
        bond graph over it."""
        two_n = 2 * self.steps
        begin = two_n * self._k  # global stage index of the period's start
        fresh = self._changed or self._values is None or begin + two_n > self._covered
        if fresh:
            self._stretch(begin)
        row = begin - self._first
        pending = {k: v[row : row + two_n + 1] for k, v in self._values.items()}
        if fresh and self._ended is not None:  # its first stage ended the last period too, before this stretch
            ended, at = self._ended
            pending = {k: v.copy() for k, v in pending.items()}
            for k, v in pending.items():
                v[0] += v[0] - ended[k][at]
        self._ended = (self._values, row + two_n)
        self._pending = pending
        self.core.step(None, self.steps)
        self._present = (begin + two_n - self._first, self._values)
        self._k += 1
        self._now = None

    def _stretch(self, begin: int) -> None:
        """The stage inputs from two stages before ``begin`` (a global stage index) for as many periods as the
        levers have stayed (doubling up to MAX_BLOCK: they are what a stretch a period would give) and AHEAD
        stages more, the stretch's recursions started from the last stretch's values."""
        self._block = 1 if self._changed else min(2 * self._block, MAX_BLOCK)
        self._changed = False
        two_n = 2 * self.steps
        first = max(begin - BACK, 0)
        covered = begin + self._block * two_n
        size = covered + AHEAD - first + 1
        u = {k: np.full(size, v) for k, v in self._levers.items()}
        grid: dict = {"linkage_every": 1}  # a stretch is short: its linkage solved on every stage
        if self._u is not None:
            j = first - self._first  # the new stretch's first stage in the last one
            keep = begin - first + 1  # stages up to the period's start: the last levers'
            for k in INPUTS:
                u[k][:keep] = self._u[k][j : j + keep]
            if first > 0:
                grid["start"] = self._start(j)
                if not grid["start"]["held"]:
                    u["unload"][:] = 1.0  # a released payload stays released
        self._values = self.loader._stage_inputs(u, self._h, grid)
        self._grid, self._u, self._first, self._covered = grid, u, first, covered

    def _start(self, j: int) -> dict:
        """Where the next stretch starts: the last stretch's values at its sample ``j`` (and ``j - 1``)."""
        g = self._grid
        cmd, track = g["cmd"], g["track"]
        start = {
            "kinematics": Start(
                request=float(cmd.request[j - 1]),
                artic=float(cmd.artic[j]),
                lift_extension=float(cmd.extension[0][j]),
                lift=float(cmd.followed[0][j]),
                tilt_extension=float(cmd.extension[1][j]),
                tilt=float(cmd.followed[1][j]),
            ),
            "path": _path_at(track, j),
            "road": {w: float(g["height"][w][j - 1]) for w in WHEELS},
            "speed": float(g["speed"][j]),
            "held": bool(cmd.held[j - 1]),
        }
        if not cmd.held[j - 1] and "release_jump" in g:
            start["release_jump"] = g["release_jump"]
        if "passes" in g:  # a variant's fixed-point passes on bumps (the extended one's path speed)
            start["first_speed"] = float(g["first_speed"][j])
            start["passes"] = [
                {"path": _path_at(p["track"], j), "road": {w: float(p["height"][w][j - 1]) for w in WHEELS},
                 "speed": float(p["speed"][j]), "flank": float(p["flank"][j])}
                for p in g["passes"]
            ]  # fmt: skip
        return start

    def _read(self, poses: bool) -> tuple[dict, dict | None]:
        """Signals (and the poses if ``poses``) at the present time, each computed once per period."""
        if self._now is None or (poses and self._now[1] is None):
            if self._grid is None:  # at rest at t = 0: the batch run's first sample
                self._now = self._rest()
                return self._now
            system, (at, values) = self.loader.system, self._present
            x = self.core.state
            u = np.array([values[name][at] for name in system.inputs])
            y = system.output_values(x, u)
            sig, pose = self.loader._signals(np.array([self.time]), x[None], y[None], self._grid,
                                             lambda a: a[at : at + 1], poses)  # fmt: skip
            self._now = (
                {k: float(v[0]) for k, v in sig.items()},
                {k: v[0] for k, v in pose.items()} if poses else None,
            )
        return self._now

    def _rest(self) -> tuple[dict, dict]:
        """The first sample (t = 0) as the batch run gives it, every lever 0."""
        if self._rest_sample is None:
            result = self.loader.simulate(lambda t: {k: np.zeros_like(t) for k in INPUTS}, self.period,
                                          1.0 / self.period)  # fmt: skip
            self._rest_sample = ({k: float(v[0]) for k, v in result.signals.items()},
                                 {k: v[0] for k, v in result.poses.items()})  # fmt: skip
        return self._rest_sample

    def signals(self) -> dict[str, float]:
        """Every signal of ``SIGNALS`` (units there) at the present time."""
        return dict(self._read(False)[0])

    def poses(self) -> dict[str, np.ndarray]:
        """World pose [x, y, z, qw, qx, qy, qz] of each body of the batch run's poses at the present time."""
        return {k: v.copy() for k, v in self._read(True)[1].items()}


def _path_at(track, j: int) -> tuple[float, float, float, float]:
    """A path's start at its sample ``j``: x, y (m), yaw (rad), yaw rate (rad/s) (see :func:`.steering.path`)."""
    return float(track.x[j]), float(track.y[j]), float(track.yaw[j]), float(track.yaw_rate[j])
