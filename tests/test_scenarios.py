"""Scenario files: parsing, sweeps, errors that name file, key and line; the half-sine road input."""

import numpy as np
import pytest

from bondbench.compare.registry import analytic_tolerance, builtin, machines, resolve
from bondbench.compare.registry import read as load_file
from bondbench.compare.scenarios import ScenarioError, floor_for

WHEEL_X = {"fl": 4.0, "fr": 4.0, "rl": -4.0, "rr": -4.0}

T = '[[scenario]]\nname = "a"\nmachine = "truck"\n'  # a truck scenario table, up to its own keys

GOOD = """
[tolerances.truck]
base_heave = 0.02

[[scenario]]
name = "my_bump"
machine = "truck"
duration = 2.0
speed_kmh = 36.0
control = "paper"
[scenario.tolerances]
cab_pitch = 0.05
"""


def write(tmp_path, text):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def test_good_file_reads_values_and_merges_tolerances(tmp_path):
    (s,) = load_file(write(tmp_path, GOOD))
    assert s.name == "my_bump" and s.options.control == "paper" and s.options.speed == pytest.approx(10.0)
    assert {t.signal: t.nrmse for t in s.tolerances} == {"base_heave": 0.02, "cab_pitch": 0.05}
    assert s.sample_rate == 500.0 and s.options.bump_height == 0.03 and s.checked


@pytest.mark.parametrize(
    ("old", "new", "key", "line"),
    [
        ('control = "paper"', 'control = "fuzzy"', "control", 10),
        ("duration = 2.0", "duration = -2.0", "duration", 8),
        ("duration = 2.0", 'duration = "long"', "duration", 8),
        ("speed_kmh = 36.0", "sped_kmh = 36.0", "sped_kmh", 9),
        ("cab_pitch = 0.05", "cab_pich = 0.05", "cab_pich", 12),
        ("cab_pitch = 0.05", "cab_pitch = -1", "cab_pitch", 12),
        ('name = "my_bump"', 'name = "My Bump"', "name", 6),
    ],
)
def test_bad_key_or_value_names_file_key_and_line(tmp_path, old, new, key, line):
    path = write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(ScenarioError) as err:
        load_file(path)
    message = str(err.value)
    assert f"{path}:{line}" in message and f"'{key}'" in message
    assert "\n" not in message


def test_malformed_toml_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_file(write(tmp_path, "[[scenario]\nname = 1"))
    with pytest.raises(ScenarioError, match="cannot read"):
        load_file(tmp_path / "absent.toml")


def test_unknown_scenario_name_suggests():
    with pytest.raises(ScenarioError, match="did you mean"):
        resolve("truck_rig_60kmh")


def test_builtin_sweep_expands_every_speed_and_controller():
    names = set(builtin())
    for speed in (20, 40, 60, 80, 100):
        for control in ("passive", "p", "pid", "paper"):
            assert f"truck_rig_{speed}kmh_{control}" in names
    drive = builtin()["truck_drive_60kmh_passive"]
    assert drive.options.rig == "drive" and not drive.checked


def test_floors_by_signal_family():
    assert floor_for("susp_defl_rl") == 1e-3
    assert floor_for("susp_force_rl") == 1e3
    assert floor_for("cab_pitch") == 1e-3


def test_half_sine_road_front_then_rear_after_wheelbase_over_speed():
    s = builtin()["truck_rig_60kmh_pid"]
    f = s.options.road(WHEEL_X)
    v, height, length = s.options.speed, s.options.bump_height, s.options.bump_length
    delay = 8.0 / v
    t = np.linspace(0.0, 2.0, 200001)
    road = f(t)
    front_on = t[road["road_fl"] > 0]
    rear_on = t[road["road_rl"] > 0]
    assert front_on[0] == pytest.approx(0.0, abs=1e-4) and front_on[-1] == pytest.approx(length / v, abs=1e-4)
    assert rear_on[0] == pytest.approx(delay, abs=1e-4) and rear_on[-1] == pytest.approx(delay + length / v, abs=1e-4)
    assert road["road_rl"].max() == pytest.approx(height, rel=1e-6)
    np.testing.assert_array_equal(road["road_fl"], road["road_fr"])
    # inside the bump the rate is the derivative of the height
    inside = (t > delay + 1e-3) & (t < delay + length / v - 1e-3)
    np.testing.assert_allclose(
        np.gradient(road["road_rl"], t)[inside],
        road["road_rate_rl"][inside],
        atol=1e-4 * height * np.pi * v / length,
    )


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("tolerances = 1\n", "tolerances"),
        ("[tolerances]\ntruck = 0.01\n", "truck"),
        ("scenario = 5\n", "scenario"),
        (T + "duration = 1.0\nspeed_kmh = 10.0\ntolerances = 0.01\n", "tolerances"),
        ('[[sweep]]\nname = "s"\nmachine = "truck"\nduration = 1.0\nspeeds_kmh = ["fast"]\n', "speeds_kmh"),
        (T + "duration = 1.0\nspeed_kmh = 10.0\n", "name"),  # checked, no tolerance
        (T + "duration = 0.0001\nspeed_kmh = 10.0\nchecked = false\n", "duration"),
        (T + "duration = 1e9\nspeed_kmh = 10.0\nchecked = false\n", "duration"),
    ],
)
def test_malformed_structure_is_one_line_naming_the_key(tmp_path, text, key):
    with pytest.raises(ScenarioError) as err:
        load_file(write(tmp_path, text))
    assert f"'{key}'" in str(err.value) and "\n" not in str(err.value)


def test_line_numbers_follow_each_table_when_a_sweep_comes_first(tmp_path):
    text = (
        '[[sweep]]\nname = "s"\nmachine = "truck"\nduration = 1.0\nspeeds_kmh = [20]\nchecked = false\n\n'
        '[[scenario]]\nname = "a"\nmachine = "truck"\nduration = -1.0\nspeed_kmh = 10.0\nchecked = false\n'
    )
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError, match=rf"{path}:11: key 'duration'"):
        load_file(path)


def test_every_signal_has_a_floor_of_its_own_family():
    for signals in (m.signals for m in machines().values()):
        for s in signals[1:]:
            floor = floor_for(s.name)
            assert floor > 0, s.name
    assert floor_for("load_z") == floor_for("load_x") == 0.1  # a position, not a force
    with pytest.raises(ScenarioError, match="no family"):
        floor_for("mystery")


def test_loader_scenarios_default_to_a_rate_the_loader_timestep_divides(tmp_path):
    (s,) = load_file(write(tmp_path, '[[scenario]]\nname = "l"\nmachine = "loader"\nduration = 1.0\nchecked = false\n'))
    assert s.sample_rate == 100.0


def test_analytic_tolerances_are_data(tmp_path):
    assert analytic_tolerance("truck", "eigenvalues") == 0.01
    with pytest.raises(ScenarioError, match="'eigenvalues': an analytic tolerance is a fraction"):
        load_file(write(tmp_path, "[analytic.truck]\neigenvalues = 2.0\n"))
