"""The RK4 stability check a sweep runs once per variant: a linear graph's linearisation is the same at every
start (one eigenvalue solve for all its variants), a nonlinear one is checked at each distinct start."""

from __future__ import annotations

import numpy as np
import pytest

from bondbench.mjcf.errors import SimulationError
from bondbench.reduced.bondgraph import BondGraph, System


def oscillator(law: str | None) -> System:
    """A 1 kg mass on a spring (1e6 N/m, or the nonlinear ``law`` e(q)) driven by the input force ``force``."""
    g = BondGraph("oscillator")
    g.one("v")
    g.bond(g.se("F", "force"), "v")
    g.bond("v", g.i("m", 1.0))
    g.bond("v", g.c("k", law=law) if law else g.c("k", 1e6))
    return System(g)


def test_linear_graph_checks_one_linearisation_for_every_start():
    s = oscillator(None)
    assert s._linear()
    s.check_timestep(1e-3, np.array([0.0, 0.0]), np.array([0.0]))
    s.check_timestep(1e-3, np.array([3.0, 0.01]), np.array([250.0]))
    assert list(s._fastest) == [()]
    np.testing.assert_allclose(s._fastest[()], 1e3, rtol=1e-6)  # sqrt(k/m) = 1000 1/s at any (x, u)
    with pytest.raises(SimulationError, match=r"oscillator: timestep 0\.01 s .* \|lambda\| = 1000"):
        s.check_timestep(1e-2, np.array([-1.0, 0.5]), np.array([-7.0]))  # a new start still meets the check


def test_nonlinear_graph_checks_each_distinct_start():
    s = oscillator("1e6*q**3")  # de/dq = 3e6 q^2: no stiffness at rest, sqrt(3e6) 1/s at q = 1 m
    assert not s._linear()
    s.check_timestep(1e-2, np.array([0.0, 0.0]), np.array([0.0]))
    with pytest.raises(SimulationError, match=r"\|lambda\| = 1732"):
        s.check_timestep(1e-2, np.array([0.0, 1.0]), np.array([0.0]))
    assert len(s._fastest) == 2
