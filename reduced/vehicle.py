"""Vehicle sub-models (bond graphs with named ports) for vertical dynamics, built on the bond-graph core.

A library beside the core, not part of it: the core knows no machine, these fragments know bodies, springs and
tyres.

Ports of bodies are 1-junctions carrying the upward velocity of a point: a bond *into* a port delivers power
to the body, so its effort is an upward force on it. Springs and dampers are positive in compression: connect
a spring-damper as ``bond(lower_port, "<sd>.a")`` and ``bond("<sd>.b", upper_port)``, so its compression rate
is v_lower - v_upper and its effort (the compression force) pushes the two apart.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numba import njit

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
    mid = 0.5 * (t[:-1:2] + t[2::2])
    # np.allclose's test, without its overhead
    if len(t) < 3 or len(t) % 2 == 0 or not (np.abs(t[1::2] - mid) <= 1e-8 + 1e-5 * np.abs(mid)).all():
        return np.array(roads(t)[1], float)
    road, rate = roads(t[::2])
    shape = np.shape(rate)[:-1]
    out = np.empty((*shape, len(t)))
    _stage_rates(_rows(road), _rows(rate), t[2] - t[0], out.reshape(-1, len(t)))
    return out


def _rows(values: np.ndarray) -> np.ndarray:
    """``values`` as writable C-ordered float rows (the one array type :func:`_stage_rates` is compiled for)."""
    a = np.asarray(values, float)
    a = a.reshape(-1, a.shape[-1])
    return a if a.flags.c_contiguous and a.flags.writeable else np.array(a)


@njit(cache=True)
def _stage_rates(road, rate, h, out):  # pragma: no cover - compiled
    """Rates at the step ends as given, at the midpoints (6 (z1 - z0) / h - r0 - r1) / 4: one row a road."""
    for i in range(road.shape[0]):
        n = road.shape[1]
        for k in range(n):
            out[i, 2 * k] = rate[i, k]
        for k in range(n - 1):
            out[i, 2 * k + 1] = (6.0 * (road[i, k + 1] - road[i, k]) / h - rate[i, k] - rate[i, k + 1]) / 4.0
