"""The extended reduced loader's bump flanks inside its ODE: the MTF of the road's slope between each tread's
fore-aft motion and its tyre, against an independent evaluation of the effective road at the tread's place."""

from __future__ import annotations

import numpy as np
import pytest

from bondbench.compare.loader import runs
from bondbench.compare.registry import builtin
from bondbench.mjcf.loader.names import INPUTS
from bondbench.mjcf.names import evaluate_inputs
from bondbench.mjcf.timing import steps_per
from bondbench.reduced.loader.envelope import effective_road

STEP = 1e-3  # m: the central difference of the effective road along the heading


@pytest.fixture(scope="module")
def crossing():
    """The rear-left wheel's flank over loader_bump_rear_left, sample by sample: the force the flank's MTF puts on
    its tread along the heading (N), the tyre's vertical force (N), the power through both of the MTF's ports (W),
    the road's slope along the heading at the tread's place (independent: the envelope's central difference there)
    and 10 mm either side, and the path's speed (m/s)."""
    scenario = builtin()["loader_bump_rear_left"]
    model = runs.reduced_loader(None, runs.bumps(scenario), "extended")
    dt = model.step_for(1.0 / scenario.sample_rate)
    grid: dict = {}

    def stage_inputs(t):
        rows = model._stage_rows(evaluate_inputs(runs.inputs(scenario), t, INPUTS, "test"), 0.5 * dt, grid)
        return dict(zip(model.system.inputs, rows.T, strict=True))

    run = model.system.simulate(model.x_eq, stage_inputs, scenario.duration, dt, scenario.sample_rate)
    every = 2 * steps_per(1.0 / scenario.sample_rate, dt, "test")
    pick = lambda a: a[::every][: len(run.t)]  # noqa: E731 - the samples' stages
    bonds = model.system.graph.bonds
    into = next(k for k, b in enumerate(bonds) if (b.src, b.dst) == ("fore_rl.centre", "flank_rl"))
    out = next(k for k, b in enumerate(bonds) if (b.src, b.dst) == ("flank_rl", "tyre_rl.ends"))
    values = [model.system.bond_values(x, u) for x, u in zip(run.x, run.u, strict=True)]
    effort, flow = np.array([v[0] for v in values]), np.array([v[1] for v in values])
    shift = run.x[:, model._state["fore_rl.shift"]] - model.x_eq[model._state["fore_rl.shift"]]
    yaw = pick(grid["track"].yaw)
    x, y = (pick(a) + shift * trig(yaw) for a, trig in zip(grid["track"].wheels["rl"], (np.cos, np.sin), strict=True))
    radius = model.params.tyre_radius["rl"]

    def slope(ahead: float) -> np.ndarray:
        up, down = ((x + d * np.cos(yaw), y + d * np.sin(yaw)) for d in (ahead + STEP, ahead - STEP))
        rise = effective_road(model.profiles, *up, radius, 0.0) - effective_road(model.profiles, *down, radius, 0.0)
        return rise / (2 * STEP)

    return {
        "t": run.t,
        "force": -effort[:, into],  # the MTF takes effort e1 from the tread's junction: it pushes the tread by -e1
        "load": run.y[:, model._out["tyre_rl.force"]],
        "power": (effort[:, into] * flow[:, into], effort[:, out] * flow[:, out]),
        "tyre_effort": effort[:, out],
        "slope": slope(0.0),
        "near": (slope(-0.01), slope(0.01)),
        "speed": pick(grid["speed"]),  # the rear axle's: the path's
        "flat": np.all(
            [
                effective_road(model.profiles, *(pick(a) for a in grid["track"].wheels[w]), radius, 0.0) == 0
                for w in ("fl", "fr", "rl", "rr")
            ],
            axis=0,
        ),  # fmt: skip
    }


def test_flank_mtf_conserves_power_and_carries_the_tyres_own_force(crossing):
    """A transformer: what the tread gives is what the tyre's road takes, at the tyre's dynamic vertical force."""
    into, out = crossing["power"]
    np.testing.assert_allclose(into, out, rtol=0, atol=1e-9 * np.abs(into).max())
    np.testing.assert_array_equal(crossing["tyre_effort"], crossing["load"])
    assert np.abs(into).max() > 100.0  # W: the crossing puts real power through it
    assert crossing["load"].max() > 1.15 * crossing["load"][0]  # the climbing tyre's load is not its static one


def test_flank_force_is_the_tyre_load_times_the_slope_at_the_treads_place(crossing):
    """Where the effective road is smooth (the same slope 10 mm either side), the flank pushes the tread by minus
    its tyre's vertical force times the road's slope along the heading at the tread's place (the path's place plus
    its perturbation); across the bump's concave edges (the tyre lands) the linear change of the slope holds in the
    integral: the climb's and the descent's impulses equal those of -s F."""
    c = crossing
    expected = -c["slope"] * c["load"]
    smooth = (np.abs(c["slope"]) > 0.02) & np.all([np.abs(n - c["slope"]) < 0.01 for n in c["near"]], axis=0)
    assert smooth.sum() > 100  # samples on the flanks: most of the 1.7 s crossing
    np.testing.assert_allclose(c["force"][smooth] / c["load"][smooth], -c["slope"][smooth], rtol=0, atol=0.02)
    for part in (lambda f: np.clip(f, 0.0, None), lambda f: np.clip(f, None, 0.0)):
        got, want = np.trapezoid(part(c["force"]), c["t"]), np.trapezoid(part(expected), c["t"])
        assert abs(want) > 2000.0  # N s
        assert got == pytest.approx(want, rel=0.05)  # 2.5 % measured


def test_flank_force_opposes_the_climb_helps_the_descent_and_is_zero_on_flat_ground(crossing):
    """Reversing up the bump's flank the force points against the travel, down it along the travel; before any
    wheel reaches the bump it is exactly zero."""
    c = crossing
    smooth = np.all([np.abs(n - c["slope"]) < 0.01 for n in c["near"]], axis=0)
    rising = c["slope"] * c["speed"]  # the road's rise rate under the tread (m/s)
    climb, descent = smooth & (rising > 0.02), smooth & (rising < -0.02)
    assert climb.sum() > 30 and descent.sum() > 30
    assert np.all(c["force"][climb] * c["speed"][climb] < 0.0)
    assert np.all(c["force"][descent] * c["speed"][descent] > 0.0)
    before = c["flat"] & (c["t"] < 1.5)
    assert before.sum() > 100
    np.testing.assert_array_equal(c["force"][before], 0.0)


def test_flat_ground_builds_no_flank_elements():
    """A graph for flat ground has no slope inputs (every slope would be zero) and the same energy states."""
    flat = runs.reduced_loader(None, (), "extended")
    bumpy = runs.reduced_loader(None, runs.bumps(builtin()["loader_bump_rear_left"]), "extended")
    assert not [n for n in flat.system.inputs if n.startswith(("slope_", "curve_"))]
    assert {f"slope_{w}" for w in ("fl", "fr", "rl", "rr")} <= set(bumpy.system.inputs)
    assert flat.counts()["states"] == bumpy.counts()["states"]
