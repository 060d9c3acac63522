"""Roads as data (reduced/vehicle.py Track, TrackRates): the compiled pass against the numpy road evaluation of the
scenario options and compare/roads.py (kept as the independent reference), bit for bit: every road kind, the edges
of a bump, knots of a random road, negative and zero speed, the window of stage rows a bump needs, and whole runs."""

from __future__ import annotations

import numpy as np
import pytest

from bondbench.compare.quarter_car import runs as qc_runs
from bondbench.compare.quarter_car.options import QuarterCarOptions
from bondbench.compare.registry import builtin
from bondbench.compare.roads import RoadProfile, wheel_road
from bondbench.compare.truck import runs as truck_runs
from bondbench.compare.truck.options import TruckOptions
from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import WHEELS
from bondbench.reduced.bondgraph.batch import simulate_batch
from bondbench.reduced.truck.model import DT
from bondbench.reduced.vehicle import RoadInputs, Track, TrackRates, rk4_road_rates

WHEEL_X = {"fl": 2.2, "fr": 2.2, "rl": -2.1, "rr": -2.1}  # m: the rear wheels 4.3 m behind
WHEEL_Y = {"fl": 0.9, "fr": -0.9, "rl": 0.9, "rr": -0.9}
STAGES = np.arange(2 * 1600 + 1) * (0.5 * DT)  # 0.8 s of RK4 stage times


def _rates(road: RoadInputs) -> TrackRates:
    return road.rates(tuple(road.tracks))


def _reference_stage_rates(road: RoadInputs, t: np.ndarray) -> np.ndarray:
    """The stage rates from the numpy road (heights and rates at the step ends, rk4_road_rates' midpoints)."""
    names = tuple(road.tracks)

    def both(times):
        values = road.evaluate(times)
        return (np.array([values[n.replace("road_rate", "road")] for n in names]),
                np.array([values[n] for n in names]))  # fmt: skip

    return rk4_road_rates(t, both)


def _bump_edges(options, starts: list[float]) -> np.ndarray:
    """Times on, just before and just after each bump's start and end (s), shuffled, not a stage grid."""
    ends = [s + options.bump_length / options.speed for s in starts]
    t = np.array([e + d for e in starts + ends for d in (-1e-9, 0.0, 1e-9, -DT, DT)] + [-0.3, 0.0, 0.77])
    return np.random.default_rng(3).permutation(t)


ROADS = {
    "truck bump": lambda: TruckOptions(60.0, bump_height=0.04, bump_length=0.8).road(WHEEL_X),
    "truck bump 20 km/h": lambda: TruckOptions(20.0).road(WHEEL_X),
    "quarter-car bump": lambda: QuarterCarOptions(30.0).road(),
    "quarter-car, zero speed": lambda: QuarterCarOptions(0.0).road(),
    "quarter-car, negative speed": lambda: QuarterCarOptions(-30.0).road(),
    "truck bump, negative speed": lambda: TruckOptions(-40.0).road(WHEEL_X),
    "ISO 8608 class C": lambda: TruckOptions(50.0, road_class="C", road_seed=4).road(WHEEL_X, WHEEL_Y, 1.0),
}


@pytest.mark.parametrize("kind", list(ROADS))
def test_rates_at_any_times_equal_the_numpy_road_bitwise(kind):
    road = ROADS[kind]()
    rng = np.random.default_rng(1)
    t = np.concatenate([rng.uniform(-0.5, 0.95, 4000), np.linspace(0.0, 0.9, 1000)])  # even count: no stage grid
    got, want = _rates(road)(t), road.evaluate(t)
    for name in road.tracks:
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
        assert got[name].shape == t.shape


@pytest.mark.parametrize("kind", list(ROADS))
def test_stage_rates_equal_the_step_end_quadrature_of_the_numpy_road_bitwise(kind):
    road = ROADS[kind]()
    rates = _rates(road)
    expected = _reference_stage_rates(road, STAGES)
    np.testing.assert_array_equal(rates.rows(STAGES, tuple(road.tracks)), expected.T)
    if "speed" not in kind:
        assert np.abs(expected).max() > 0.01  # the road moves the tyres


@pytest.mark.parametrize("kind", ["truck bump", "quarter-car bump"])
def test_a_bump_is_evaluated_on_its_window_only_and_zero_elsewhere(kind):
    road = ROADS[kind]()
    names = tuple(road.tracks)
    first, rows, rest = _rates(road).window(STAGES, names)
    full = _reference_stage_rates(road, STAGES).T
    np.testing.assert_array_equal(rows, full[first : first + len(rows)])
    outside = np.ones(len(STAGES), bool)
    outside[first : first + len(rows)] = False
    assert np.all(full[outside] == 0.0) and np.all(rest == 0.0)
    assert first % 2 == 0 and len(rows) % 2 == 1 and len(rows) < len(STAGES) // 2  # step ends, a short part


def test_bump_edges_on_and_off_the_bump_equal_the_numpy_road_bitwise():
    options = TruckOptions(60.0, bump_length=0.8)
    road = options.road(WHEEL_X)
    delay = (WHEEL_X["fl"] - WHEEL_X["rl"]) / options.speed
    t = _bump_edges(options, [0.0, delay])
    got, want = _rates(road)(t), road.evaluate(t)
    for name in road.tracks:
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    assert np.count_nonzero(got["road_rate_rl"]) >= 4  # some of the edge times lie on the rear wheels' bump


def test_random_road_at_its_knots_and_beyond_its_end():
    profile = RoadProfile.generate("D", 2, 60.0, 1.8)
    speed = 12.0
    road = wheel_road(profile, {"front": (1.0, "left"), "rear": (-3.0, "right")}, speed)
    rates = _rates(road)
    for shift in (0.0, 4.0):  # the knots under the front wheel, then under the rear one
        t = (profile.x[:2000] + shift) / speed
        got, want = rates(t), road.evaluate(t)
        for name in road.tracks:
            np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    with pytest.raises(BondbenchError, match=r"road_rate_front: the road profile is 81\.9 m long; 96\.0 m asked"):
        rates(np.array([0.0, 8.0]))


def test_unknown_input_and_a_road_without_a_track_are_clear_errors():
    road = ROADS["quarter-car bump"]()
    with pytest.raises(BondbenchError, match="road inputs lack road_rate_fl"):
        road.rates(("road_rate",), ()).rows(STAGES[:5], ("road_rate", "road_rate_fl"))
    with pytest.raises(BondbenchError, match="road tracks lack road_rate_fl"):
        road.rates(("road_rate_fl",))


def test_cubic_track_needs_matching_coefficients():
    with pytest.raises(BondbenchError, match=r"needs \(4, 2\) coefficients"):
        Track.cubic(np.array([0.0, 1.0, 2.0]), np.zeros((4, 3)), 10.0)


def _same(a, b) -> None:
    for key in ("x", "y", "u", "dx"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)


@pytest.mark.parametrize("name", ["truck_rig_60kmh_paper", "truck_rig_20kmh_passive", "truck_road_c_40kmh_paper"])
def test_truck_runs_on_roads_as_data_equal_those_on_the_numpy_road_bitwise(name):
    scenario = builtin()[name]
    truck, road = truck_runs.reduced_truck(), truck_runs.inputs(scenario)
    duration = min(scenario.duration, 1.5)
    data = truck.trajectory(road, duration, scenario.options.control, scenario.sample_rate)
    _same(data, truck.trajectory(road.evaluate, duration, scenario.options.control, scenario.sample_rate))
    (batch,) = simulate_batch([truck.system], [truck.x_eq], [truck.system_inputs(road)], duration, DT,
                              scenario.sample_rate, [truck.controller(scenario.options.control)])  # fmt: skip
    _same(batch, data)


def test_truck_stepper_on_roads_as_data_equals_the_one_on_the_numpy_road():
    scenario = builtin()["truck_rig_60kmh_passive"]
    truck, road = truck_runs.reduced_truck(), truck_runs.inputs(scenario)
    steppers = [truck.stepper(inputs, 0.01) for inputs in (road, road.evaluate)]
    for _ in range(40):
        for s in steppers:
            s.step({"susp_act_rl": 500.0})
        signals = [s.signals() for s in steppers]
        assert signals[0] == signals[1]
    assert signals[0]["tyre_load_rl"] != signals[0]["tyre_load_fl"]


@pytest.mark.parametrize("name", ["quarter_car_bump_30kmh", "quarter_car_bump_80kmh"])
def test_quarter_car_runs_on_roads_as_data_equal_those_on_the_numpy_road_bitwise(name):
    scenario = builtin()[name]
    car, road = qc_runs.reduced_model(), qc_runs.inputs(scenario)
    data = car.trajectory(road, scenario.duration, scenario.sample_rate)
    _same(data, car.trajectory(road.evaluate, scenario.duration, scenario.sample_rate))
    assert np.abs(data.u).max() > 0.1  # the bump's rate reaches the tyre


def test_a_scenarios_road_is_made_once():
    scenario = builtin()["truck_rig_60kmh_paper"]
    road = truck_runs.inputs(scenario)
    assert truck_runs.inputs(scenario) is road
    truck = truck_runs.reduced_truck()
    assert truck.system_inputs(road) is truck.system_inputs(road)
    assert set(road.tracks) == {f"road_rate_{w}" for w in WHEELS}
