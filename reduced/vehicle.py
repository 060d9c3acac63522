"""Vehicle sub-models (bond graphs with named ports) for vertical dynamics, built on the bond-graph core.

A library beside the core, not part of it: the core knows no machine, these fragments know bodies, springs and
tyres; and roads as data (:class:`Track`), whose rates under the tyres one compiled pass makes for the core's loop
(:class:`TrackRates`).

Ports of bodies are 1-junctions carrying the upward velocity of a point: a bond *into* a port delivers power
to the body, so its effort is an upward force on it. Springs and dampers are positive in compression: connect
a spring-damper as ``bond(lower_port, "<sd>.a")`` and ``bond("<sd>.b", upper_port)``, so its compression rate
is v_lower - v_upper and its effort (the compression force) pushes the two apart.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from bondbench.mjcf.errors import BondbenchError

from .bondgraph import BondGraph


def point_mass(mass: float, gravity: float = 0.0) -> BondGraph:
    """A mass moving vertically (kg), weight mass*gravity (m/s^2, >= 0) as an Se; port ``v``, sensor ``z``."""
    g = BondGraph("point_mass")
    g.one("v")
    g.bond("v", g.i("m", mass))
    if gravity:
        g.bond("v", g.se("weight", mass * gravity))  # power into the source while moving up
    g.port("v", "v")
    g.sensor("z", "v")
    return g


def rigid_body_3dof(
    mass: float, jx: float, jy: float, anchors: dict[str, tuple[float, float]], gravity: float = 0.0
) -> BondGraph:
    """A rigid body with heave, roll and pitch (kg, kg m^2); one port per anchor point.

    ``anchors`` maps port names to (x, y) offsets (m) from the centre of mass; each port's flow is the point's
    vertical velocity v = v_heave + omega_roll*y - omega_pitch*x (TFs from the angular velocities, a
    0-junction adding the flows). Sensors ``heave`` (m), ``roll``, ``pitch`` (rad).
    """
    g = BondGraph("rigid_body_3dof")
    for axis, inertia in (("v", mass), ("wx", jx), ("wy", jy)):
        g.one(axis)
        g.bond(axis, g.i(f"J_{axis}" if axis != "v" else "m", inertia))
    if gravity:
        g.bond("v", g.se("weight", mass * gravity))
    for name, (x, y) in anchors.items():
        add = g.zero(f"sum_{name}")
        g.bond("v", add)
        for axis, lever in (("wx", y), ("wy", -x)):
            if lever != 0.0:
                tf = g.tf(f"arm_{axis}_{name}", lever)
                g.bond(axis, tf)
                g.bond(tf, add)
        g.bond(add, g.one(f"p_{name}"))
        g.port(name, f"p_{name}")
    g.sensor("heave", "v")
    g.sensor("roll", "wx")
    g.sensor("pitch", "wy")
    return g


def spring_damper(stiffness: float, damping: float) -> BondGraph:
    """A linear spring (N/m) and damper (N s/m) in parallel; ports ``a`` (lower end) and ``b`` (upper end).

    Outputs: ``force`` (N, compression +), ``defl`` (m, compression from the unstressed length).
    """
    g = BondGraph("spring_damper")
    g.zero("ends")
    g.one("s")
    g.bond("ends", "s")
    g.bond("s", g.c("k", stiffness))
    if damping:
        g.bond("s", g.r("c", damping))
    g.port("a", "ends")
    g.port("b", "ends")
    g.output("force", "ends", "effort")
    g.output("defl", "k", "state")
    return g


def suspension(stiffness: float, damping: float, force: str | None = None) -> BondGraph:
    """A suspension spring-damper with an optional active force, the input signal ``force`` (N, compression
    +: it adds to the spring force, pushing the two ends apart), as a modulated Se."""
    g = spring_damper(stiffness, damping)
    g.name = "suspension"
    if force is not None:
        g.bond("s", g.se("active", force))
    return g


def tyre(stiffness: float, damping: float, road_rate: str) -> BondGraph:
    """A tyre as spring (N/m) and damper (N s/m) excited by the road's vertical velocity, input ``road_rate``
    (m/s) as an Sf. Port ``hub``: bond it into the wheel mass's port. Outputs ``force``, ``defl``."""
    g = BondGraph("tyre")
    road = g.sf("road", road_rate)
    g.zero("ends")
    g.one("s")
    g.bond(road, "ends")
    g.bond("ends", "s")
    g.bond("s", g.c("k", stiffness))
    if damping:
        g.bond("s", g.r("c", damping))
    g.port("hub", "ends")
    g.output("force", "ends", "effort")
    g.output("defl", "k", "state")
    return g


def rk4_road_rates(t: np.ndarray, roads: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """Road rates (m/s) at RK4 stage times ``t`` (step ends at even indices, midpoints at odd ones) from
    ``roads(times)`` -> (heights m, rates m/s), several roads one a row (the times along the last axis).

    The midpoint values are chosen so that RK4's Simpson quadrature of the rate gives exactly the road height
    change over every step: for a smooth road this differs from the plain midpoint rate by O(dt^4); at the
    half-sine bump's rate jumps it keeps the tyre's integrated road displacement exact instead of O(dt) off. So
    on such a grid ``roads`` is evaluated at the step ends only (half the stage times); elsewhere (a single
    time, times not on a stage grid) it gives the rates at ``t`` as they are.
    """
    t = np.asarray(t, float)
    if not _stage_grid(t):
        return np.array(roads(t)[1], float)
    road, rate = roads(t[::2])
    shape = np.shape(rate)[:-1]
    out = np.empty((*shape, len(t)))
    _stage_rates(_rows(road), _rows(rate), t[2] - t[0], out.reshape(-1, len(t)))
    return out


@njit(cache=True)
def _stage_grid(t):  # pragma: no cover - compiled
    """1 if ``t`` are RK4 stage times (an odd count of at least 3, each odd one the midpoint of its neighbours by
    np.allclose's test), 2 if their step ends also never decrease, else 0."""
    n = t.shape[0]
    if n < 3 or n % 2 == 0:
        return 0
    rising = True
    for k in range(1, n, 2):
        mid = 0.5 * (t[k - 1] + t[k + 1])
        if not abs(t[k] - mid) <= 1e-8 + 1e-5 * abs(mid):
            return 0
        rising = rising and t[k + 1] >= t[k - 1]
    return 2 if rising else 1


def _rows(values: np.ndarray) -> np.ndarray:
    """``values`` as writable C-ordered float rows (the one array type :func:`_stage_rates` is compiled for)."""
    a = np.asarray(values, float)
    a = a.reshape(-1, a.shape[-1])
    return a if a.flags.c_contiguous and a.flags.writeable else np.array(a)


@njit(cache=True)
def _stage_rates(road, rate, h, out):  # pragma: no cover - compiled
    """Rates at the step ends as given, at the midpoints :func:`_midpoint_rate`: one row a road."""
    for i in range(road.shape[0]):
        n = road.shape[1]
        for k in range(n):
            out[i, 2 * k] = rate[i, k]
        for k in range(n - 1):
            out[i, 2 * k + 1] = _midpoint_rate(road[i, k], road[i, k + 1], rate[i, k], rate[i, k + 1], h)


@njit(cache=True)
def _midpoint_rate(z0, z1, r0, r1, h):  # pragma: no cover - compiled
    """The midpoint rate (m/s) of a step of ``h`` s from road heights z0, z1 (m) and rates r0, r1 (m/s) at its ends
    whose Simpson quadrature (RK4's) gives exactly z1 - z0."""
    return (6.0 * (z1 - z0) / h - r0 - r1) / 4.0


# --- roads as data ---------------------------------------------------------------------------------------------
HALF_SINE, CUBIC = 0, 1  # Track kinds


@dataclass(frozen=True, eq=False)
class Track:
    """The road under one wheel as data: its height z (m) and rate dz/dt (m/s) at time t (s).

    ``HALF_SINE``: z = height sin(phase) with phase = pi speed (t - shift) / length while 0 <= phase <= pi, else
    0 (``shift``: s, when the wheel reaches the bump; ``length``: m); rate height pi speed / length cos(phase).
    ``CUBIC``: z = P(s) at the distance s = speed t - shift travelled past the road's start (``shift``: m, the
    wheel's distance behind the foremost one) while s >= 0, else 0; rate speed P'(s). P is the piecewise cubic
    of breakpoints ``knots`` (m, from 0) and power coefficients ``coefs`` (4, len(knots) - 1, highest power
    first: scipy.interpolate.PPoly's layout), evaluated as PPoly evaluates it (the same numbers bit for bit).
    A time beyond the cubic's last knot is an error. ``speed``: m/s.
    """

    kind: int
    speed: float
    shift: float
    height: float = 0.0
    length: float = 1.0
    knots: np.ndarray = field(default_factory=lambda: np.zeros(0))
    coefs: np.ndarray = field(default_factory=lambda: np.zeros((4, 0)))

    @classmethod
    def half_sine(cls, height: float, length: float, speed: float, start: float = 0.0) -> Track:
        """A half-sine bump of ``height`` and ``length`` (m) reached at ``start`` (s) at ``speed`` (m/s)."""
        return cls(HALF_SINE, float(speed), float(start), float(height), float(length))

    @classmethod
    def cubic(cls, knots: np.ndarray, coefs: np.ndarray, speed: float, behind: float = 0.0) -> Track:
        """A piecewise-cubic profile (see the class docstring) driven at ``speed`` (m/s), the wheel ``behind`` m
        behind the profile's start at t = 0."""
        knots, coefs = np.asarray(knots, float), np.asarray(coefs, float)
        if coefs.shape != (4, len(knots) - 1) or len(knots) < 2:
            raise BondbenchError(f"a cubic road needs (4, {len(knots) - 1}) coefficients, got {coefs.shape}")
        return cls(CUBIC, float(speed), float(behind), knots=knots, coefs=coefs)


@dataclass(frozen=True, eq=False)
class RoadInputs:
    """Road inputs with their roads as data. Called, ``evaluate(t)`` gives name -> values (vectorised numpy: the
    full models' input and the independent reference); ``tracks`` maps each road-rate input name to its
    :class:`Track`, which a reduced model evaluates in one compiled pass (:class:`TrackRates`)."""

    evaluate: Callable[[np.ndarray], dict[str, np.ndarray]]
    tracks: Mapping[str, Track]
    _rates: dict = field(default_factory=dict, repr=False)

    def __call__(self, t: np.ndarray) -> dict[str, np.ndarray]:
        return self.evaluate(t)

    def rates(self, names: tuple[str, ...], zeros: tuple[str, ...] = ()) -> TrackRates:
        """The :class:`TrackRates` of the tracks ``names`` with the inputs ``zeros`` zero, made once (a road's
        static part: packed for the compiled pass); a name without a track is an error."""
        key = (names, zeros)
        if key not in self._rates:
            missing = [n for n in names if n not in self.tracks]
            if missing:
                raise BondbenchError(f"road tracks lack {', '.join(missing)} (given: {sorted(self.tracks)})")
            self._rates[key] = TrackRates({n: self.tracks[n] for n in names}, zeros)
        return self._rates[key]


class TrackRates:
    """Bond-graph inputs from roads as data: the road rates (m/s) of ``tracks`` (input name -> :class:`Track`),
    the inputs named in ``zeros`` zero, made in one compiled pass.

    On RK4 stage times the tracks are evaluated at the step ends only and the midpoint rates are Simpson-consistent
    (:func:`rk4_road_rates`'s rule, the same numbers bit for bit), and only where a road is not flat: a bump's
    track is evaluated on the bump and one step end either side (found by bisection), every other rate is zero.
    :meth:`window` gives those rows alone (the core's ``System.simulate`` loop reads zeros elsewhere), :meth:`rows`
    every row, and called it gives name -> values.
    """

    def __init__(self, tracks: Mapping[str, Track], zeros: tuple[str, ...] = ()) -> None:
        self.names = tuple(tracks)
        self.zeros = tuple(zeros)
        self._tracks = tuple(tracks.values())
        self._packed = _pack(self._tracks)
        self._cols: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray]] = {}  # columns and zero row by names
        self._last_grid: tuple[weakref.ref, int] | None = None

    def window(self, t: np.ndarray, names: tuple[str, ...]) -> tuple[int, np.ndarray, np.ndarray]:
        """Inputs ``names`` (columns) at times ``t`` (s) as (first, rows, rest): the values at ``t[first : first +
        len(rows)]`` one a row, at every other time the row ``rest`` (zeros). A name neither a track nor zero, or a
        time beyond a cubic road's end, is an error."""
        columns = self._cols.get(names)
        if columns is None:
            missing = [n for n in names if n not in self.names and n not in self.zeros]
            if missing:
                given = sorted(self.names + self.zeros)
                raise BondbenchError(f"road inputs lack {', '.join(missing)} (given: {given})")
            cols = np.array([names.index(n) if n in names else -1 for n in self.names])
            columns = self._cols[names] = (cols, np.zeros(len(names)))  # the loop only reads the zero row
        cols, rest = columns
        t = np.asarray(t, float)
        first, rows, beyond = _track_window(t, self._grid(t), *self._packed, cols, len(names))
        if beyond >= 0:
            track = self._tracks[beyond]
            asked = float(np.max(track.speed * t - track.shift))
            raise BondbenchError(f"{self.names[beyond]}: the road profile is {track.knots[-1]:.1f} m long; "
                                 f"{asked:.1f} m asked")  # fmt: skip
        return first, rows, rest

    def _grid(self, t: np.ndarray) -> int:
        """:func:`_stage_grid` of ``t``, remembered for the last read-only ``t`` (a run plan's stage times, which
        every run of the plan passes: they cannot change)."""
        last = self._last_grid
        if last is not None and last[0]() is t:
            return last[1]
        grid = _stage_grid(t)
        if not t.flags.writeable:
            self._last_grid = (weakref.ref(t), grid)
        return grid

    def rows(self, t: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
        """Inputs ``names`` (columns) at times ``t`` (s), one row a time (see :meth:`window`)."""
        first, rows, rest = self.window(t, names)
        if first == 0 and len(rows) == len(t):
            return rows
        u = np.empty((len(t), len(names)))
        u[:] = rest
        u[first : first + len(rows)] = rows
        return u

    def __call__(self, t: np.ndarray) -> dict[str, np.ndarray]:
        names = self.names + self.zeros
        return dict(zip(names, self.rows(np.asarray(t, float), names).T, strict=True))


def _pack(tracks: tuple[Track, ...]) -> tuple:
    """The tracks as the arrays :func:`_track_window` takes: kinds, (speed, shift, height, length) rows, the cubics'
    knots and coefficients concatenated (a profile shared by several tracks once) and each track's knot range."""
    kinds = np.array([tr.kind for tr in tracks], dtype=np.int64)
    params = np.array([[tr.speed, tr.shift, tr.height, tr.length] for tr in tracks], dtype=float).reshape(-1, 4)
    first, last = np.zeros(len(tracks), np.int64), np.zeros(len(tracks), np.int64)
    knots, coefs, seen, at = [], [], {}, 0
    for j, tr in enumerate(tracks):
        if tr.kind != CUBIC:
            continue
        if id(tr.knots) not in seen:
            seen[id(tr.knots)] = at
            knots.append(tr.knots)
            coefs.append(np.hstack([tr.coefs, np.zeros((4, 1))]))  # one column a knot, the last one unused
            at += len(tr.knots)
        first[j] = seen[id(tr.knots)]
        last[j] = first[j] + len(tr.knots)
    knots_all = np.concatenate(knots) if knots else np.zeros(1)
    coefs_all = np.ascontiguousarray(np.hstack(coefs)) if coefs else np.zeros((4, 1))
    return kinds, params, knots_all, coefs_all, first, last


@njit(cache=True)
def _track_window(t, grid, kinds, params, knots, coefs, first, last, cols, nu):  # pragma: no cover - compiled
    """Each track's rates at ``t`` in column ``cols[j]`` (none if -1) of ``nu`` columns, as (first, rows, beyond):
    the rows of ``t[first:]`` where a rate may be nonzero (zeros elsewhere) and the first track whose cubic ran
    out at some time (-1: none). On RK4 stage times (``grid``: :func:`_stage_grid` of ``t``) the step ends' rates
    and the Simpson-consistent midpoints."""
    n = t.shape[0]
    nt = kinds.shape[0]
    lo, hi = np.zeros(nt, np.int64), np.full(nt, -1, np.int64)  # each track's step ends to evaluate
    if grid:
        m = (n - 1) // 2
        k0, k1 = m + 1, -1
        for j in range(nt):
            if cols[j] < 0:
                continue
            lo[j], hi[j] = 0, m
            if kinds[j] == HALF_SINE and grid == 2 and params[j, 0] > 0.0 and params[j, 3] > 0.0:
                lo[j], hi[j] = _bump_steps(t, params[j, 0], params[j, 1], params[j, 3])
            if lo[j] <= hi[j]:
                k0, k1 = min(k0, lo[j]), max(k1, hi[j])
        if k0 > k1:
            return 0, np.zeros((0, nu)), -1
        start = 2 * k0
        u = np.zeros((2 * (k1 - k0) + 1, nu))
    else:
        start = 0
        u = np.zeros((n, nu))
    h = t[2] - t[0] if grid else 0.0
    for j in range(nt):
        col = cols[j]
        if col < 0:
            continue
        kind, speed, shift, height, length = kinds[j], params[j, 0], params[j, 1], params[j, 2], params[j, 3]
        a, b = first[j], last[j]
        hint = a
        out = False
        if not grid:
            for i in range(n):
                _, r, hint, out1 = _track_at(kind, speed, shift, height, length, knots, coefs, a, b, hint, t[i])
                out = out or out1
                u[i, col] = r
        elif lo[j] <= hi[j]:
            k = lo[j]
            z0, r0, hint, out = _track_at(kind, speed, shift, height, length, knots, coefs, a, b, hint, t[2 * k])
            u[2 * k - start, col] = r0
            for k in range(lo[j] + 1, hi[j] + 1):
                z1, r1, hint, out1 = _track_at(kind, speed, shift, height, length, knots, coefs, a, b, hint, t[2 * k])
                out = out or out1
                u[2 * k - start, col] = r1
                u[2 * k - 1 - start, col] = _midpoint_rate(z0, z1, r0, r1, h)
                z0, r0 = z1, r1
        if out:
            return start, u, j
    return start, u, -1


@njit(cache=True)
def _bump_steps(t, speed, shift, length):  # pragma: no cover - compiled
    """The first and last step ends of the stage times ``t`` (rising) to evaluate for a half-sine bump (speed and
    length positive): those on it and one either side (its phase rises with t, so they are one run); (1, 0) if
    the bump lies between two step ends or outside ``t``."""
    m = (t.shape[0] - 1) // 2
    lo, hi = 0, m + 1  # the first step end with phase >= 0, by bisection
    while lo < hi:
        k = (lo + hi) // 2
        if _bump_phase(speed, shift, length, t[2 * k]) >= 0.0:
            hi = k
        else:
            lo = k + 1
    first = lo
    lo, hi = -1, m  # the last one with phase <= pi
    while lo < hi:
        k = (lo + hi + 1) // 2
        if _bump_phase(speed, shift, length, t[2 * k]) <= math.pi:
            lo = k
        else:
            hi = k - 1
    if first > lo:
        return 1, 0
    return max(first - 1, 0), min(lo + 1, m)


@njit(cache=True)
def _bump_phase(speed, shift, length, tt):  # pragma: no cover - compiled
    """A half-sine bump's phase (rad) at time ``tt`` (see :class:`Track`), in numpy's order of operations."""
    return math.pi * speed * (tt - shift) / length


@njit(cache=True)
def _track_at(kind, speed, shift, height, length, knots, coefs, a, b, hint, tt):  # pragma: no cover - compiled
    """Height, rate of one track at time ``tt`` (see :class:`Track`), the knot interval found (the next search's
    start) and whether ``tt`` lies beyond a cubic's last knot."""
    if kind == HALF_SINE:  # in numpy's order of operations
        phase = _bump_phase(speed, shift, length, tt)
        if phase >= 0.0 and phase <= math.pi:
            return height * math.sin(phase), height * math.pi * speed / length * math.cos(phase), hint, False
        return 0.0, 0.0, hint, False
    s = speed * tt - shift
    if s > knots[b - 1]:
        return 0.0, 0.0, hint, True
    if not s >= 0.0:
        return 0.0, 0.0, hint, False
    # the interval i with knots[i] <= s < knots[i + 1] (the last one at the end), searched from the hint
    i = min(max(hint, a), b - 2)
    while i > a and s < knots[i]:
        i -= 1
    while i < b - 2 and s >= knots[i + 1]:
        i += 1
    x = s - knots[i]
    # PPoly's power series, lowest power first, and its first derivative's (prefactors 2 and 3; its factors of 1
    # are exact and left out)
    z = coefs[3, i]
    z = z + coefs[2, i] * x
    z = z + coefs[1, i] * (x * x)
    z = z + coefs[0, i] * (x * x * x)
    d = coefs[2, i]
    d = d + coefs[1, i] * x * 2.0
    d = d + coefs[0, i] * (x * x) * 3.0
    return z, speed * d, i, False
