"""A reduced model's whole call: what the compiled loop records beside the states (each sample's state derivative),
the road inputs evaluated at the RK4 step ends only, a run's static parts made once, and what `run` imports."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from bondbench.compare.registry import builtin
from bondbench.compare.truck import runs
from bondbench.reduced.bondgraph.batch import simulate_batch
from bondbench.reduced.truck.model import DT
from bondbench.reduced.vehicle import rk4_road_rates

SCENARIO = "truck_rig_60kmh_paper"  # the rear controllers drive two inputs: held values enter the recorded u


@pytest.fixture(scope="module")
def run():
    scenario = builtin()[SCENARIO]
    truck = runs.reduced_truck()
    return truck, truck.trajectory(runs.inputs(scenario), 0.6, "paper", scenario.sample_rate)


def test_recorded_derivatives_are_the_rhs_at_each_sample_bitwise(run):
    truck, tr = run
    assert tr.dx.shape == tr.x.shape
    np.testing.assert_array_equal(tr.dx, truck.system.rhs_samples(tr.x, tr.u))
    assert np.abs(tr.dx[1:, : truck.system.n_energy]).max() > 0.0  # the bump moves the truck


def test_batched_runs_record_the_same_derivatives_bitwise(run):
    truck, tr = run
    scenario = builtin()[SCENARIO]
    (batch,) = simulate_batch([truck.system], [truck.x_eq], [truck.system_inputs(runs.inputs(scenario))], 0.6, DT,
                              scenario.sample_rate, [truck.controller("paper")])  # fmt: skip
    np.testing.assert_array_equal(batch.dx, tr.dx)


def test_accelerations_from_recorded_derivatives_equal_the_stepper_ones(run):
    """A one-sample trajectory (the stepper's) has its derivative from the RHS at that sample: the same numbers."""
    truck, tr = run
    one = truck.accelerations(tr)
    tr.dx, saved = None, tr.dx  # the fallback: the RHS at the samples
    try:
        again = truck.accelerations(tr)
    finally:
        tr.dx = saved
    for name, values in one.items():
        np.testing.assert_array_equal(values, again[name], err_msg=name)


def _road(times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two half-sine bumps (heights m, rates m/s), one a row, the second later and shorter."""
    heights, rates = [], []
    for start, length in ((0.01, 0.05), (0.03, 0.02)):
        phase = np.pi * (times - start) / length
        on = (phase >= 0.0) & (phase <= np.pi)
        heights.append(np.where(on, 0.03 * np.sin(phase), 0.0))
        rates.append(np.where(on, 0.03 * np.pi / length * np.cos(phase), 0.0))
    return np.array(heights), np.array(rates)


def test_road_rates_from_step_ends_equal_the_whole_grid_quadrature_bitwise():
    """On an RK4 stage grid the midpoint rates are Simpson-consistent: 6 (z1 - z0) / h = r0 + 4 r_mid + r1 exactly
    as computed from every stage time, although the road is evaluated at the step ends only."""
    h = 1e-3
    t = np.arange(201) * (0.5 * h)
    calls = []
    rates = rk4_road_rates(t, lambda times: (calls.append(len(times)), _road(times))[1])
    assert calls == [101]  # the step ends only
    road, rate = _road(t)
    expected = rate.copy()
    expected[:, 1::2] = (6.0 * (road[:, 2::2] - road[:, :-1:2]) / (t[2] - t[0]) - rate[:, :-1:2] - rate[:, 2::2]) / 4
    np.testing.assert_array_equal(rates, expected)
    simpson = (rates[:, :-1:2] + 4 * rates[:, 1::2] + rates[:, 2::2]) * h / 6
    np.testing.assert_allclose(simpson, np.diff(road[:, ::2]), rtol=0, atol=1e-15)


@pytest.mark.parametrize("t", [np.array([0.25]), np.array([0.0, 0.1, 0.3]), np.arange(4) * 1e-3])
def test_road_rates_off_a_stage_grid_are_the_rates_as_given(t):
    np.testing.assert_array_equal(rk4_road_rates(t, _road), _road(t)[1])


def test_a_runs_static_parts_are_made_once_and_stage_times_are_read_only(run):
    truck, _ = run
    system, ctrl = truck.system, truck.controller("paper")
    plan = system.plan(0.6, DT, 500.0, ctrl)
    assert system.plan(0.6, DT, 500.0, ctrl) is plan
    assert system.plan(0.6, DT, 500.0, None) is not plan  # another controller, another plan
    assert not plan.stage_t.flags.writeable
    np.testing.assert_array_equal(plan.stage_t, np.arange(2 * 1200 + 1) * (0.5 * DT))
    with pytest.raises(ValueError, match="read-only"):
        plan.stage_t[0] = 1.0


def test_run_reduced_imports_no_plotting_table_or_bench_module(tmp_path):
    """`bondbench run truck --model reduced` loads neither matplotlib, pandas, dask, pyarrow nor the bench and
    inspect commands (scipy.linalg does load: numba's CPU target imports it for its BLAS check)."""
    argv = ["run", "truck", "--model", "reduced", "--duration", "0.2", "--out", str(tmp_path / "r.mcap")]
    code = (
        f"import sys\nfrom bondbench.compare.cli import main\nassert main({argv!r}) == 0\n"
        "print('loaded:', *(m for m in ('matplotlib', 'pandas', 'dask', 'pyarrow', 'bondbench.compare.bench', "
        "'bondbench.compare.inspect') if m in sys.modules))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    assert proc.stdout.splitlines()[-1] == "loaded:", proc.stdout


class _Windowed:
    """A road rate given as a window of stage rows (from stage row ``first``) and a constant row elsewhere."""

    def __init__(self, values, first: int, stop: int) -> None:
        self.values, self.first, self.stop = values, first, stop

    def window(self, t, names):
        u = np.column_stack([self.values(t)[n] for n in names])
        return self.first, np.ascontiguousarray(u[self.first : self.stop]), u[0].copy()


def test_a_window_of_stage_rows_and_a_constant_row_elsewhere_run_as_every_row_bitwise():
    """The core loop reads stage rows first .. stop - 1 from the window and the constant row at the other times:
    the same run as the input function sampled at every stage time (odd and even bounds; an empty window)."""
    from bondbench.compare.quarter_car import runs as qc_runs

    car = qc_runs.reduced_model()
    system = car.system
    level = 0.02  # m/s: the rate outside the window (the constant row)

    def bump(t):
        inside = (t >= 0.1) & (t <= 0.25)
        return {n: np.where(inside, np.sin(40 * t), level) if n == "road_rate" else np.zeros_like(t)
                for n in system.inputs}  # fmt: skip

    def flat(t):
        return {n: np.full_like(t, level if n == "road_rate" else 0.0) for n in system.inputs}

    for values, first, stop in ((bump, 400, 1001), (bump, 399, 1002), (flat, 0, 0)):
        every = system.simulate(car.x_eq, values, duration=0.4, dt=DT, sample_rate=1000.0)
        run = system.simulate(car.x_eq, _Windowed(values, first, stop), duration=0.4, dt=DT, sample_rate=1000.0)
        np.testing.assert_array_equal(run.x, every.x)
        np.testing.assert_array_equal(run.u, every.u)
        assert np.abs(every.x[-1] - car.x_eq).max() > 1e-4  # the rates move the tyre


def test_truck_poses_equal_each_bodys_own_formula_bitwise(run):
    """The poses made in one block for every body equal, body by body, the qpos0 place lifted by the heave and
    the roll-then-pitch quaternion (cos/sin of the half angles), computed here one body at a time."""
    truck, tr = run
    poses = truck.result(tr, DT).poses
    assert list(poses) == list(truck.params.bodies)
    state = {n: j for j, n in enumerate(truck.system.state_names)}
    for name, body in truck.params.bodies.items():
        expect = np.zeros((len(tr.t), 7))
        expect[:, :3] = body.pos0
        if name.startswith("tyre_"):
            expect[:, 2] += tr.x[:, state[f"{name}.z"]]
            expect[:, 3] = 1.0
        else:
            expect[:, 2] += tr.x[:, state[f"{name}.heave"]]
            r, p = 0.5 * tr.x[:, state[f"{name}.roll"]], 0.5 * tr.x[:, state[f"{name}.pitch"]]
            expect[:, 3:] = np.column_stack([np.cos(r) * np.cos(p), np.sin(r) * np.cos(p), np.cos(r) * np.sin(p),
                                             np.sin(r) * np.sin(p)])  # fmt: skip
        np.testing.assert_array_equal(poses[name], expect, err_msg=name)
    assert np.abs(poses["cab"][:, 4]).max() > 1e-6  # the paper controller's run rolls the cab
