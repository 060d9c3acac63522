"""The reduced loader one control period at a time, horizon-free: the operator's levers in, the signals out.

Each :meth:`ReducedLoaderStepper.step` takes its stage inputs from the model's own stage-input pipeline
(:meth:`~.model.ReducedLoader._stage_inputs`: the operator law, the drives, the linkage, the path, the road,
the loads) on a stretch of the RK4 stage grid and advances the compiled bond graph over the stretch's periods at
once with the batch run's own loop (:meth:`~bondbench.reduced.bondgraph.System.advance`), keeping the state and
outputs at each period's end: a period taken reads them, and a lever change starts again from the present one
(what lies beyond is dropped). The signals of a period are the batch path's formulas (the model's
:meth:`~.model.ReducedLoader._signals_at`; the extended variant's compiled, :mod:`.pipeline`) on every period of
the stretch at once, when first asked for: a held-lever step costs the pipeline's, the run's and the signals' calls
once per stretch. Lever ``k`` acts on the stages of period ``k``, ``(kP, (k+1)P]``, the first stage of the run on
lever 0, as in the batch run of the same lever samples.

The pipeline is causal: every value at a stage comes from that stage and the ones before it (its rates are
backward differences, :func:`.loads.backward`, or the drives' own rates, and its linkage is solved on every
stage), so a stretch gives what the batch run (:meth:`~.model.ReducedLoader.simulate`) gives on the same stages.
A stretch starts BACK stages before its first period (the recursions of the operator, drives, path, speed lag and
road search continue from the last stretch's values there, :class:`.operator.Start`, and the rates' differences
have the stages they reach back to) and ends at its last period's end. A lever change starts a stretch of one
period; while the levers stay, each new stretch covers twice as many, up to MAX_BLOCK (the extended variant's
pipeline and signals are compiled, :mod:`.pipeline`, one call each on flat ground, so a stretch costs little more
than its arithmetic), and the values are the same as one stretch a period would give. A real-time loop's
:meth:`~ReducedLoaderStepper.prepare` makes the next stretch one tick ahead and runs it in the next, so no tick
carries both. tests/test_loader_step.py checks the batch
run's samples to 1e-9 with lever ramps and a payload release.
"""

from __future__ import annotations

import numpy as np

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.loader.names import INPUTS, SIGNALS, hold_levers
from bondbench.mjcf.names import WHEELS, names_of
from bondbench.mjcf.timing import steps_per

from .model import ReducedLoader
from .operator import Start

SIGNAL_NAMES = names_of(SIGNALS)
MAX_BLOCK = 16  # periods a stretch covers at most while the levers stay (its cost is in one tick's slack)
BACK = 4  # stages of the last stretch the next one starts from (a rate's difference reaches two back, its rate's four)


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
        loader.system.check_timestep(self.dt, loader.x_eq, loader.u_home)
        self._rest_sample: tuple[dict, dict] | None = None
        self.reset()

    def reset(self) -> None:
        """Back to static equilibrium at t = 0, every lever 0, the payload held."""
        self._x = self.loader.x_eq.copy()  # the state at the present time
        self._k = 0  # periods taken
        self._levers = dict.fromkeys(INPUTS, 0.0)
        self._grid: dict | None = None  # the last stretch's pipeline values
        self._u: dict[str, np.ndarray] | None = None  # ... and its levers
        self._first = 0  # global stage index of the last stretch's first sample
        self._values: np.ndarray | None = None  # the stretch's stage inputs, a row a stage (system.inputs order)
        self._covered = 0  # global stage index of the last period end the stretch covers
        self._block = 1  # periods of the stretch
        self._changed = True  # a lever changed since the stretch was made
        self._ahead: tuple | None = None  # the next stretch, made ahead by prepare (see :meth:`_stretch`)
        self._span: tuple | None = None  # the stretch's run: its first period, states, outputs, error (or None)
        self._read_span: np.ndarray | None = None  # the signals of every period of the span, once asked for
        self._read_poses: dict | None = None  # ... and its poses
        self._now: tuple[dict, dict | None] | None = None

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self._k * self.period

    def step(self, action: dict[str, float] | None = None, n: int = 1) -> None:
        """Advance ``n`` periods with ``action`` held (see the class docstring); a BondbenchError for an unknown
        or non-finite lever, a SimulationError (time and state) for a non-finite state."""
        self._set(action)
        for _ in range(int(n)):
            self._period()

    def prepare(self, action: dict[str, float] | None = None) -> None:
        """Make ready what the next ``step(action)`` needs (a new stretch and its run, after a lever change or at
        the end of the last one) without advancing: that step then only reads it (a real-time loop calls this in
        a tick's slack). The result is the same as without it."""
        self._set(action)
        begin = 2 * self.steps * self._k
        if self._stale(begin):
            self._run(begin)
        elif self._ahead is None and begin + 4 * self.steps > self._covered:
            # the next period is the span's last: the stretch after it now, its run in the next call (the work
            # of a new span spread over two ticks' slack)
            self._ahead = self._stretch(begin + 2 * self.steps)

    def _set(self, action: dict[str, float] | None) -> None:
        """Hold the levers of ``action`` (:func:`~bondbench.mjcf.loader.names.hold_levers`)."""
        self._changed |= hold_levers(self._levers, action, "reduced loader")

    def _stale(self, begin: int) -> bool:
        """Whether the period starting at stage ``begin`` (a global index) needs a new stretch and run."""
        return self._changed or self._values is None or begin + 2 * self.steps > self._covered

    def _period(self) -> None:
        """One period: from the stretch's run that covers it (a new stretch and run after a lever change or past
        its end)."""
        begin = 2 * self.steps * self._k  # global stage index of the period's start
        if self._stale(begin):
            self._run(begin)
        first_k, xs, _, error = self._span
        i = self._k - first_k + 1  # the period's end in the run
        if error is not None and i >= error.samples:
            raise error
        self._x = xs[i]
        self._k += 1
        self._now = None

    def _run(self, begin: int) -> None:
        """A new stretch from the period starting at stage ``begin`` (a global index) and the run of the bond graph
        over its periods from the present state."""
        made, self._ahead = self._ahead, None
        if made is None or made[0] != begin or self._changed:  # none made ahead, or the levers changed since
            made = self._stretch(begin)
        _, self._block, self._values, self._grid, self._u, self._first, self._covered = made
        self._changed = False
        row = begin - self._first
        rows = self._values[row : row + self._block * 2 * self.steps + 1]
        xs, ys, error = self.loader.system.advance(self._x.copy(), rows, self.dt, self._block * self.steps,
                                                   self.steps, self.time)  # fmt: skip
        self._span, self._read_span, self._read_poses = (self._k, xs, ys, error), None, None

    def _stretch(self, begin: int) -> tuple:
        """The stage inputs from BACK stages before ``begin`` (a global stage index) for as many periods as the
        levers have stayed (doubling up to MAX_BLOCK: they are what a stretch a period would give), the stretch's
        recursions started from the last stretch's values. Returns (begin, its periods, the input rows, its grid,
        its levers, its first and last stage), for :meth:`_run` to take."""
        block = 1 if self._changed else min(2 * self._block, MAX_BLOCK)
        two_n = 2 * self.steps
        first = max(begin - BACK, 0)
        covered = begin + block * two_n
        size = covered - first + 1
        u = {k: np.full(size, v) for k, v in self._levers.items()}
        grid: dict = {}
        if self._u is not None:
            j = first - self._first  # the new stretch's first stage in the last one
            keep = begin - first + 1  # stages up to the period's start: the last levers'
            for k in INPUTS:
                u[k][:keep] = self._u[k][j : j + keep]
            if first > 0:
                grid["start"] = self._start(j)
                if not grid["start"]["held"]:
                    u["unload"][:] = 1.0  # a released payload stays released
        return begin, block, self.loader._stage_rows(u, self._h, grid), grid, u, first, covered

    def _start(self, j: int) -> dict:
        """Where the next stretch starts: the last stretch's values at its sample ``j`` (and the two before)."""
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
            "artic_before": (float(cmd.artic[j - 2]), float(cmd.artic[j - 1])),
            "path": _path_at(track, j),
            "road": _roads_before(g["height"], j),
            "speed": float(g["speed"][j]),
            "held": bool(cmd.held[j - 1]),
        }
        if not cmd.held[j - 1] and "release_jump" in g:
            start["release_jump"] = g["release_jump"]
        if "passes" in g:  # a variant's fixed-point passes on bumps (the extended one's path speed)
            start["first_speed"] = float(g["first_speed"][j])
            start["passes"] = [
                {"path": _path_at(p["track"], j), "road": _roads_before(p["height"], j), "speed": float(p["speed"][j])}
                for p in g["passes"]
            ]
        return start

    def _read(self, poses: bool) -> tuple[dict, dict | None]:
        """Signals (and the poses if ``poses``) at the present time: the span's, computed for all its periods at
        once when first asked for (:meth:`_span_signals`, :meth:`_span_poses`)."""
        if self._now is None or (poses and self._now[1] is None):
            if self._grid is None:  # at rest at t = 0: the batch run's first sample
                self._now = self._rest()
                return self._now
            first_k, xs, ys, _ = self._span
            i = self._k - first_k  # the present period's end in the run
            if i == 0:  # the run ended in its first period: the present is its start
                at = 2 * self.steps * self._k - self._first  # ... in the stretch
                sig, pose = self.loader._signals_at(np.array([self.time]), xs[:1], ys[:1], self._grid,
                                                    np.array([at]), poses)  # fmt: skip
                self._now = ({k: float(v[0]) for k, v in sig.items()},
                             {k: v[0] for k, v in pose.items()} if poses else None)  # fmt: skip
            else:
                now = dict(zip(SIGNAL_NAMES, self._span_signals()[i - 1].tolist(), strict=True))
                now["t"] = self.time
                self._now = (now, {k: v[i - 1] for k, v in self._span_poses().items()} if poses else None)
        return self._now

    def _span_ends(self) -> tuple[int, np.ndarray]:
        """How many of the span's periods can be read, and their ends' stages in the stretch."""
        first_k, xs, _, error = self._span
        n = len(xs) - 1 if error is None else error.samples - 1
        start = 2 * self.steps * (first_k + 1) - self._first  # the first period's end in the stretch
        return n, np.arange(n) * (2 * self.steps) + start

    def _span_signals(self) -> np.ndarray:
        """Every signal of SIGNALS (in its order; ``t`` left to the caller) at the ends of the span's periods, a
        row a period, the first period's end first: the batch path's formulas on all of them at once."""
        if self._read_span is None:
            _, xs, ys, _ = self._span
            n, ends = self._span_ends()
            sig, _ = self.loader._signals_at(np.zeros(n), xs[1 : n + 1], ys[1 : n + 1], self._grid, ends, False)
            self._read_span = np.array([sig[name] for name in SIGNAL_NAMES]).T
        return self._read_span

    def _span_poses(self) -> dict[str, np.ndarray]:
        """The poses (body -> a row a period) at the ends of the span's periods, as :meth:`_span_signals`."""
        if self._read_poses is None:
            _, xs, ys, _ = self._span
            n, ends = self._span_ends()
            _, self._read_poses = self.loader._signals_at(np.zeros(n), xs[1 : n + 1], ys[1 : n + 1], self._grid,
                                                          ends)  # fmt: skip
        return self._read_poses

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


def _path_at(track, j: int) -> tuple[float, float, float]:
    """A path's start at its sample ``j``: x, y (m), yaw (rad) (see :func:`.steering.path`)."""
    return float(track.x[j]), float(track.y[j]), float(track.yaw[j])


def _roads_before(height: dict[str, np.ndarray], j: int) -> dict[str, tuple[float, float]]:
    """Each wheel's effective road (m) two and one samples before sample ``j`` (see :func:`.steering.road`)."""
    return {w: (float(height[w][j - 2]), float(height[w][j - 1])) for w in WHEELS}
