"""Core extension: C and R laws that read sensors and inputs through ``signals`` (e.g. a limit damper)."""

import numpy as np

from bondbench.reduced.bondgraph import BondGraph, System

M, K, C, LIM = 2.0, 50.0, 30.0, 0.1  # kg, N/m, N s/m, m


def limited_oscillator() -> System:
    """A mass on a spring whose damper acts only beyond |x| > LIM (x: a sensor), the spring scaled by an input."""
    g = BondGraph("limited")
    g.one("v")
    g.bond("v", g.i("m", M))
    g.bond("v", g.c("k", law="gain*k*q", params={"k": K}, signals={"gain": "stiffness_gain"}))
    g.bond("v", g.r("c", law="c*f if abs(x) > lim else 0.0", params={"c": C, "lim": LIM}, signals={"x": "pos"}))
    g.sensor("pos", "v")
    return System(g)


def test_laws_read_sensors_and_inputs():
    s = limited_oscillator()
    assert s.inputs == ("stiffness_gain",)
    p, q = 0.4, 0.05  # momentum (kg m/s), spring displacement (m); velocity 0.2 m/s
    u = s.input_vector({"stiffness_gain": 2.0})
    inside = s.rhs(np.array([p, q, 0.05]), u)  # sensor x = 0.05: no damping
    outside = s.rhs(np.array([p, q, 0.15]), u)  # x = 0.15: damper on
    np.testing.assert_allclose(inside[:2], [-2.0 * K * q, p / M], rtol=1e-12)
    np.testing.assert_allclose(outside[:2], [-2.0 * K * q - C * p / M, p / M], rtol=1e-12)
    # the sensor integrates the velocity
    assert inside[2] == outside[2] == p / M
