"""Physically impossible or non-finite runs never pass: flagged with signal, value and time, in both models."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from bondbench.compare import harness
from bondbench.compare.cli import main
from bondbench.compare.plausibility import Plausibility, findings, require_finite
from bondbench.compare.registry import builtin, get
from bondbench.mjcf.errors import SimulationError
from bondbench.mjcf.results import RunStats, SimResult

T = np.linspace(0.0, 1.0, 101)
BANDS = Plausibility()


def result(**signals: np.ndarray) -> SimResult:
    return SimResult("reduced", T, {"t": T, **signals}, RunStats(0.0, 1, 1, "rk4", 1e-3))


def test_a_plausible_run_has_no_findings():
    static = 5e4
    ok = result(tyre_load_fl=static * (1 + 0.5 * np.sin(6 * T)), heave=0.1 * np.sin(T), pitch=0.2 * T)
    assert findings(ok, BANDS) == []


@pytest.mark.parametrize(
    ("signal", "values", "words"),
    [
        ("tyre_load_fr", 5e4 - 6e4 * np.sin(np.pi * T), "pulling the road"),  # lift-off: -1e4 N at t = 0.5 s
        ("tyre_load", 5e4 + 3e5 * np.sin(np.pi * T), "more than 5 x the static"),
        ("base_heave", 2.0 * np.sin(np.pi * T), "thrown more than 0.5 m"),
        ("roll", 1.2 * np.sin(np.pi * T), "rolled over"),
        ("cargo_pitch", -0.9 * np.sin(np.pi * T), "rolled over or tipped"),
    ],
)
def test_each_band_flags_signal_value_and_time(signal, values, words):
    (line,) = findings(result(**{signal: values}), BANDS)
    assert line.startswith(f"reduced: {signal} = ") and words in line and "at t = 0.5 s" in line


def test_a_non_finite_signal_is_a_simulation_error_naming_it_and_its_time():
    values = np.zeros_like(T)
    values[37:] = np.nan
    with pytest.raises(SimulationError, match=r"reduced signal 'pitch' is nan at t = 0.37 s"):
        require_finite(result(pitch=values), "scenario x")


@pytest.fixture
def nan_truck(monkeypatch):
    """The truck's adapter with a reduced model whose pitch turns NaN half-way (a diverged run)."""
    truck = get("truck")

    def simulate(scenario, model, mjcf=None, setting=None, sink=None, poses=True):
        res, counts = truck.simulate(scenario, model, mjcf, setting, poses=poses)
        if model == "reduced":
            res.signals["base_pitch"] = np.where(res.t > scenario.duration / 2, np.nan, res.signals["base_pitch"])
        if sink is not None:
            sink(res)  # the whole result at once, as a reduced model streams
        return res, counts

    monkeypatch.setattr(harness, "get", lambda name: replace(truck, simulate=simulate))


def test_validate_without_logs_refuses_a_nan_run(nan_truck, tmp_path, capsys):
    code = main(["validate", "--scenario", "truck_rig_60kmh_paper", "--no-logs", "--report", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "signal 'base_pitch' is nan at t = 1.502 s" in err


def test_a_nan_run_with_a_log_is_the_same_error_and_leaves_no_log(nan_truck, tmp_path, capsys):
    out = tmp_path / "nan.mcap"
    code = main(["run", "truck", "--scenario", "truck_rig_60kmh_paper", "--model", "reduced", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "signal 'base_pitch' is nan at t = 1.502 s" in err
    assert not out.exists() and not (tmp_path / "nan.mcap.part").exists()  # no sample was written before it


def test_an_implausible_outcome_fails_even_with_its_checks_passed():
    scenario = replace(builtin()["truck_rig_60kmh_paper"], duration=0.2)
    outcome = harness.run(scenario, repeat=1)
    assert outcome.passed and not outcome.flags
    outcome.flags.append("reduced: tyre_load_fl = -1 at t = 0.1 s (a tyre pulling the road)")
    assert not outcome.passed
