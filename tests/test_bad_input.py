"""Bad input gets one clear line and a non-zero exit, never a traceback (SPEC §7)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bondbench.compare.cli import main
from bondbench.fullbody.loader import FullLoader
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import SimulationError
from bondbench.mjcf.loader.names import INPUTS as LOADER_INPUTS
from bondbench.mjcf.terrain import Bump
from bondbench.reduced.loader import ReducedLoader

SCENARIO = '[[scenario]]\nname = "x"\nmachine = "loader"\nduration = 0.2\nchecked = false\n'
MJCF_EDITS = {
    "malformed": ("<tendon>", "<tendon"),
    "no_site": ('<site name="boom_pivot" pos="0.5 0 1.4"/>', ""),
    "negative_mass": ('mass="1600"', 'mass="-1600"'),
    "nan_mass": ('mass="1600"', 'mass="nan"'),
    "negative_stiffness": ('stiffness="1e4"', 'stiffness="-1e9"'),
    "reversed_range": ('range="-0.6981 0.6981" damping="2000"', 'range="0.6981 -0.6981" damping="2000"'),
}


@pytest.fixture(scope="module")
def files(tmp_path_factory, bad_scene) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp("bad")
    out = {name: bad_scene(tmp, edit, name=name) for name, edit in MJCF_EDITS.items()}
    scenarios = {
        "unknown_key": SCENARIO + "foo = 1\n",
        "wrong_type": SCENARIO.replace("0.2", '"long"'),
        "lever": SCENARIO + "lift_lever = 2.0\n",
        "wheel": SCENARIO + 'bumps = [{ wheel = "xx", length = 1.0, width = 1.0, height = 0.1 }]\n',
        "signal": SCENARIO + "[scenario.tolerances]\ncab_heave = 0.1\n",
        "syntax": SCENARIO + "speed = [[0.0, \n",
        "unload": SCENARIO + "unload_time = -1.0\n",
    }
    for name, text in scenarios.items():
        (tmp / f"{name}.toml").write_text(text)
        out[name] = tmp / f"{name}.toml"
    out["not_mcap"] = tmp / "text.mcap"
    out["not_mcap"].write_text("hello, not a log\n")
    out["truncated"] = tmp / "truncated.mcap"
    out["truncated"].write_bytes(b"\x89MCAP0\r")  # the magic cut short
    out["a_file"] = tmp / "plain.txt"
    out["a_file"].write_text("x")
    out["dir"] = tmp
    return out


def one_line_error(capsys, rc: int, *needles: str, code: int = 2) -> str:
    err = capsys.readouterr().err
    assert rc == code, err
    assert err.startswith("bondbench: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, (needle, err)
    return err


LOADER_RUN = ["run", "loader", "--scenario", "loader_static", "--out", "{dir}/run.mcap"]
CASES = {  # name -> (argv with {file} placeholders, words the message must hold)
    "malformed_mjcf": (LOADER_RUN + ["--mjcf", "{malformed}"], ["malformed", "XML"]),
    "missing_site": (LOADER_RUN + ["--mjcf", "{no_site}"], ["no_site", "boom_pivot"]),
    "negative_mass": (LOADER_RUN + ["--mjcf", "{negative_mass}"], ["negative_mass", "rear_rails"]),
    "negative_stiffness": (LOADER_RUN + ["--mjcf", "{negative_stiffness}"], ["negative_stiffness", "axle_roll"]),
    "mjcf_missing": (LOADER_RUN + ["--mjcf", "{dir}/none.xml"], ["none.xml"]),
    "validate_mjcf_missing": (["validate", "--mjcf", "{dir}/missing.xml"], ["missing.xml"]),
    "scenario_unknown_key": (["run", "loader", "--scenario", "{unknown_key}"], ["unknown_key.toml:6", "'foo'"]),
    "scenario_wrong_type": (["run", "loader", "--scenario", "{wrong_type}"], ["'duration'", "must be a number"]),
    "scenario_lever_range": (["run", "loader", "--scenario", "{lever}"], ["'lift_lever'", "[-1, 1]"]),
    "scenario_unknown_wheel": (["run", "loader", "--scenario", "{wheel}"], ["bumps[0]", "'wheel'"]),
    "scenario_unknown_signal": (["run", "loader", "--scenario", "{signal}"], ["'cab_heave'", "unknown loader signal"]),
    "scenario_toml_syntax": (["run", "loader", "--scenario", "{syntax}"], ["syntax.toml", "not valid TOML"]),
    "scenario_negative_unload": (["run", "loader", "--scenario", "{unload}"], ["'unload_time'"]),
    "scenario_unknown_name": (["run", "loader", "--scenario", "loader_statc"], ["unknown scenario", "loader_statc"]),
    "scenario_wrong_machine": (["run", "loader", "--scenario", "truck_rig_60kmh_passive"], ["truck scenario"]),
    "loader_without_scenario": (["run", "loader"], ["--scenario"]),
    "negative_duration": (["run", "truck", "--duration", "-1"], ["duration", "positive"]),
    "speed_not_a_number": (["run", "truck", "--speed", "fast"], ["speed", "'fast'"]),
    "out_is_a_directory": (["run", "truck", "--out", "{dir}"], ["is a directory"]),
    "out_parent_missing": (["run", "truck", "--out", "{dir}/no/such/run.mcap"], ["does not exist"]),
    "out_under_a_file": (["run", "truck", "--duration", "0.01", "--out", "{a_file}/run.mcap"], ["plain.txt"]),
    "truck_with_mjcf": (["run", "truck", "--duration", "0.01", "--mjcf", "{no_site}"], ["--mjcf"]),
    "bench_repeat_zero": (["bench", "--repeat", "0"], ["--repeat"]),
    "unknown_command": (["simulate"], ["invalid choice"]),
    "inspect_missing": (["inspect", "{dir}/none.mcap"], ["none.mcap"]),
    "inspect_not_mcap": (["inspect", "{not_mcap}"], ["text.mcap", "not an MCAP file"]),
    "inspect_truncated": (["inspect", "{truncated}"], ["truncated.mcap"]),
}


# A user's MJCF is checked against the contract before any model runs on it.
CASES.update(
    run_nan_mass=(LOADER_RUN + ["--mjcf", "{nan_mass}"], ["nan_mass", "rear_rails"]),
    run_reversed_range=(LOADER_RUN + ["--mjcf", "{reversed_range}"], ["reversed_range", "artic"]),
)


@pytest.mark.parametrize(
    "case",
    list(CASES),
)
def test_cli_bad_input_is_one_line(case, files, capsys):
    argv, needles = CASES[case]
    argv = [a.format(**{k: str(v) for k, v in files.items()}) for a in argv]
    one_line_error(capsys, main(argv), *needles)


def test_output_under_a_file_cannot_be_written(files, capsys):
    """An output path whose parent is a plain file cannot be created, even by root: one line, no traceback."""
    out = files["a_file"] / "run.mcap"
    one_line_error(capsys, main(["run", "truck", "--duration", "0.01", "--out", str(out)]), "plain.txt")


@pytest.mark.parametrize(
    "name, words",
    [
        ("malformed", ["malformed_loader.xml:", "not well-formed"]),
        ("no_site", ["site 'boom_pivot': is missing"]),
        ("negative_mass", ["negative", "rear_rails", "negative_mass_loader.xml:"]),
        ("nan_mass", ['mass="nan" is not a finite number']),
        ("negative_stiffness", ["joint 'axle_roll': stiffness -1e+09 must be finite and >= 0"]),
        ("reversed_range", ["joint 'artic': range [0.6981, -0.6981] is reversed"]),
    ],
)
def test_check_names_each_bad_mjcf(name, words, files, capsys):
    assert main(["check", str(files[name])]) == 1
    out, err = capsys.readouterr()
    for word in words:
        assert word in out, (word, out)
    assert err.startswith("bondbench: error: ") and err.count("\n") == 1


def test_reduced_model_that_diverges_stops_with_the_state_and_time(tmp_path, bad_scene):
    # a +-0.01 rad axle with a 1 us limit time constant: the checker accepts it (valid MuJoCo; MuJoCo itself
    # clamps solref to 2 timesteps), the reduced model takes the limit stiffness as written and blows up once
    # a bump drives the axle into its limit
    old = 'range="-0.2618 0.2618" stiffness="1e4" damping="2e3"\n               solreflimit="0.005 1"'
    new = 'range="-0.01 0.01" stiffness="1e4" damping="2e3"\n               solreflimit="1e-6 1"'
    path = bad_scene(tmp_path, (old, new))
    assert main(["check", str(path)]) == 0
    reduced = ReducedLoader.from_mjcf(path, bumps=[Bump(x=1.0, y=1.1, length=1.0, width=0.8, height=0.1)])

    def drive(t):
        return {n: np.minimum(t, 1.0) if n == "speed" else np.zeros_like(t) for n in LOADER_INPUTS}

    error = r"reduced loader: state '[\w.]+' became (nan|inf|-inf) at t = \d[^(]* s \(RK4 step \d+, dt = "
    with pytest.raises(SimulationError, match=error):
        reduced.simulate(drive, 3.0)


@pytest.mark.parametrize("factory", [FullLoader.from_mjcf, ReducedLoader.from_mjcf], ids=["fullbody", "reduced"])
@pytest.mark.parametrize("machine", ["loader", "compact_loader"])
def test_loader_models_are_bit_identical_across_reruns(factory, machine):
    def levers(t):
        return {"steer": 0.3 + 0 * t, "speed": np.minimum(t, 1.0), "lift_lever": 0.5 + 0 * t,
                "tilt_lever": -0.3 + 0 * t, "unload": (t > 0.4).astype(float)}  # fmt: skip

    path = model_path(machine, "scene.xml")
    a, b = (factory(path).simulate(levers, 0.6) for _ in range(2))
    assert set(a.signals) == set(b.signals)
    for name in a.signals:
        np.testing.assert_array_equal(a.signals[name], b.signals[name], err_msg=name)
    assert np.ptp(a.signals["artic"]) > 0.01  # the run did move
