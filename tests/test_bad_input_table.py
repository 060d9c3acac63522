"""Bad input, table-driven (issue 14): each case's exit code, a single stderr line that names the culprit, and
no file changed outside the run's own outputs. Complements tests/test_bad_input.py."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pytest

from bondbench.compare.cli import main
from bondbench.mjcf import MJCF_DIR

TRUCK = '[[scenario]]\nname = "s"\nmachine = "truck"\nduration = 0.2\nspeed_kmh = 30.0\nchecked = false\n'
LOADER = '[[scenario]]\nname = "l"\nmachine = "loader"\nduration = 0.2\nchecked = false\n'
SCENARIOS = {  # file name -> TOML text; each is one kind of bad scenario file
    "no_machine": TRUCK.replace('machine = "truck"\n', ""),
    "tractor": TRUCK.replace('"truck"', '"tractor"'),
    "bad_name": TRUCK.replace('"s"', '"My Bump!"'),
    "duration_zero": TRUCK.replace("0.2", "0.0"),
    "duration_huge": TRUCK.replace("duration = 0.2", "duration = 1e9\nsample_rate = 0.001"),
    "duration_memory": TRUCK.replace("duration = 0.2", "duration = 3000.0\nsample_rate = 10.0"),
    "rate_negative": TRUCK + "sample_rate = -500.0\n",
    "speed_text": TRUCK.replace("30.0", '"fast"'),
    "speed_inf": TRUCK.replace("30.0", "inf"),
    "speed_nan": TRUCK.replace("30.0", "nan"),
    "int_too_big": TRUCK.replace("30.0", "1" + "0" * 400),
    "control_pd": TRUCK + 'control = "pd"\n',
    "rig_flying": TRUCK + 'rig = "flying"\n',
    "checked_text": TRUCK.replace("checked = false", 'checked = "no"'),
    "tolerance_unknown": TRUCK.replace("checked = false", "[scenario.tolerances]\nbucket_angle = 0.1"),
    "tolerance_big": TRUCK.replace("checked = false", "[scenario.tolerances]\nbase_heave = 20.0"),
    "checked_no_tol": TRUCK.replace("checked = false\n", ""),
    "payload_key": LOADER + "payload = 5500.0\n",
    "bumps_number": LOADER + "bumps = 5\n",
    "bumps_numbers": LOADER + "bumps = [1, 2]\n",
    "bump_no_length": LOADER + 'bumps = [{ wheel = "rl", width = 0.7, height = 0.1 }]\n',
    "bump_negative": LOADER + 'bumps = [{ wheel = "rl", length = 1.0, width = 0.7, height = -0.1 }]\n',
    "bump_ahead_inf": LOADER + 'bumps = [{ wheel = "rl", ahead = inf, length = 1.0, width = 0.7, height = 0.1 }]\n',
    "bump_shape": LOADER + 'bumps = [{ wheel = "rl", length = 1.0, width = 0.7, height = 0.1, shape = "cone" }]\n',
    "bump_key": LOADER + 'bumps = [{ wheel = "rl", length = 1.0, width = 0.7, height = 0.1, depth = 1 }]\n',
    "schedule_3col": LOADER + "speed = [[0.0, 0.0, 1.0], [1.0, 1.0, 1.0]]\n",
    "schedule_flat": LOADER + "speed = [0.0, 0.0, 1.0, 1.0]\n",
    "schedule_back": LOADER + "steer = [[1.0, 0.0], [0.5, 0.2]]\n",
    "schedule_range": LOADER + "speed = [[0.0, 0.0], [1.0, 50.0]]\n",
    "schedule_text": LOADER + 'steer = "left"\n',
    "unload_nan": LOADER + "unload_time = nan\n",
    "unload_text": LOADER + 'unload_time = "soon"\n',
    "top_key": "[scenarios]\nname = 1\n",
    "scenario_not_table": "scenario = 5\n",
    "twice": TRUCK + TRUCK,
    "sweep_speeds": '[[sweep]]\nname = "w"\nmachine = "truck"\nduration = 0.2\nspeeds_kmh = ["fast"]\n',
    "sweep_loader": '[[sweep]]\nname = "w"\nmachine = "loader"\nduration = 0.2\n',
    "toml_syntax": TRUCK + "speed_kmh = [\n",
}
WORDS = {  # scenario file -> what its one line must name besides the file
    "no_machine": "'machine'", "tractor": "'machine'", "bad_name": "'name'", "duration_zero": "'duration'",
    "duration_huge": "'duration'", "duration_memory": "'duration'", "rate_negative": "'sample_rate'",
    "speed_text": "'speed_kmh'", "speed_inf": "'speed_kmh'", "speed_nan": "'speed_kmh'", "int_too_big": "'speed_kmh'",
    "control_pd": "'control'", "rig_flying": "'rig'", "checked_text": "'checked'",
    "tolerance_unknown": "'bucket_angle'", "tolerance_big": "'base_heave'", "checked_no_tol": "no tolerances",
    "payload_key": "'payload'", "bumps_number": "'bumps'", "bumps_numbers": "'bumps'", "bump_no_length": "'length'",
    "bump_negative": "'height'", "bump_ahead_inf": "'ahead'", "bump_shape": "'shape'", "bump_key": "depth",
    "schedule_3col": "'speed'", "schedule_flat": "'speed'", "schedule_back": "'steer'", "schedule_range": "'speed'",
    "schedule_text": "'steer'", "unload_nan": "'unload_time'", "unload_text": "'unload_time'",
    "top_key": "'scenarios'", "scenario_not_table": "'scenario'", "twice": "used twice", "sweep_speeds": "'speeds_kmh'",
    "sweep_loader": "[[sweep]]", "toml_syntax": "not valid TOML",
}  # fmt: skip
assert set(WORDS) == set(SCENARIOS)

OTHER = {  # name -> (argv with {placeholders}, words the line must hold, exit code)
    "run_no_machine": (["run"], ["MACHINE"], 2),
    "run_unknown_machine": (["run", "tractor"], ["tractor"], 2),
    "speed_zero": (["run", "truck", "--speed", "0"], ["speed", "'0'"], 2),
    "speed_inf_arg": (["run", "truck", "--speed", "inf"], ["speed", "'inf'"], 2),
    "speed_nan_arg": (["run", "truck", "--speed", "nan"], ["speed", "'nan'"], 2),
    "rate_zero": (["run", "truck", "--sample-rate", "0"], ["sample rate"], 2),
    "rate_not_dividing": (
        ["run", "truck", "--duration", "0.1", "--sample-rate", "7000", "--out", "{tmp}/r.mcap"],
        ["sample period", "timesteps"],
        2,
    ),  # fmt: skip
    "duration_arg_huge": (["run", "truck", "--duration", "5000", "--sample-rate", "100"], ["duration"], 2),
    "control_arg": (["run", "truck", "--control", "pd"], ["--control", "pd"], 2),
    "rig_arg": (["run", "truck", "--rig", "flying"], ["--rig", "flying"], 2),
    "model_arg": (["run", "truck", "--model", "half"], ["--model", "half"], 2),
    "two_scenarios": (["run", "truck", "--scenario", "{twice_ok}"], ["holds 2 scenarios"], 2),
    "validate_machine": (["validate", "--machine", "tractor"], ["--machine", "tractor"], 2),
    "validate_scenario": (["validate", "--scenario", "no_such_scenario"], ["no_such_scenario"], 2),
    "validate_report_is_file": (
        ["validate", "--scenario", "truck_rig_60kmh_paper", "--report", "{plain}"],
        ["plain.txt", "not a folder"],
        2,
    ),  # fmt: skip
    "validate_mjcf_truck": (["validate", "--machine", "truck", "--mjcf", "loader"], ["--mjcf", "truck"], 2),
    "bench_repeat_text": (["bench", "--repeat", "many"], ["--repeat", "many"], 2),
    "bench_mjcf_truck": (["bench", "--machine", "truck", "--mjcf", "loader"], ["--mjcf"], 2),
    "check_missing": (["check", "{tmp}/none.xml"], ["none.xml"], 2),
    "check_directory": (["check", "{tmp}"], ["is a directory"], 2),
    "mjcf_missing": (["run", "loader", "--scenario", "loader_static", "--mjcf", "{tmp}/no.xml"], ["no.xml"], 2),
    "inspect_directory": (["inspect", "{tmp}"], ["not a regular file"], 2),
    "inspect_empty": (["inspect", "{empty}"], ["empty.mcap", "not an MCAP file"], 2),
    "inspect_plot_no_out": (["inspect", "{empty}", "--plot", "base_heave"], ["--plot needs --out"], 2),
    "scenario_directory": (["run", "truck", "--scenario", "{tmp}"], ["not a regular file"], 2),
    "scenario_fifo": (["run", "truck", "--scenario", "{fifo}"], ["fifo.toml", "not a regular file"], 2),
    "scenario_binary": (["run", "truck", "--scenario", "{binary}"], ["binary.toml", "not UTF-8"], 2),
}


def snapshot(*folders: Path) -> dict[Path, str]:
    """Every file below ``folders`` with a hash of its bytes (what a bad run must leave as it was)."""
    return {p: hashlib.sha256(p.read_bytes()).hexdigest() for f in folders for p in sorted(Path(f).rglob("*"))
            if p.is_file()}  # fmt: skip


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp("inputs")
    out = {"tmp": tmp}
    for name, text in SCENARIOS.items():
        out[name] = tmp / f"{name}.toml"
        out[name].write_text(text)
    out["twice_ok"] = tmp / "twice_ok.toml"
    out["twice_ok"].write_text(TRUCK + TRUCK.replace('"s"', '"s2"'))
    out["plain"] = tmp / "plain.txt"
    out["plain"].write_text("x")
    out["empty"] = tmp / "empty.mcap"
    out["empty"].write_bytes(b"")
    out["binary"] = tmp / "binary.toml"
    out["binary"].write_bytes(b'name = "\xff\xfe"\n')
    out["fifo"] = tmp / "fifo.toml"
    os.mkfifo(out["fifo"])
    return out


def check(argv: list[str], words: list[str], code: int, inputs: dict[str, Path], capsys) -> None:
    argv = [a.format(**{k: str(v) for k, v in inputs.items()}) for a in argv]
    before = snapshot(inputs["tmp"], MJCF_DIR)
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == code, (argv, err)
    assert err.startswith("bondbench: error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    for word in words:
        assert word in err, (word, err)
    assert snapshot(inputs["tmp"], MJCF_DIR) == before, "a bad run changed a file"


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_bad_scenario_file(name, inputs, capsys):
    machine = "loader" if SCENARIOS[name].count('"loader"') else "truck"
    out = inputs["tmp"] / "out" / f"{name}.mcap"
    out.parent.mkdir(exist_ok=True)
    check(["run", machine, "--scenario", f"{{{name}}}", "--out", str(out)], [f"{name}.toml", WORDS[name]], 2,
          inputs, capsys)  # fmt: skip
    assert not out.exists()


@pytest.mark.parametrize("name", list(OTHER))
def test_bad_argument_or_file(name, inputs, capsys):
    argv, words, code = OTHER[name]
    check(argv, words, code, inputs, capsys)


def test_the_table_is_large():
    assert len(SCENARIOS) + len(OTHER) >= 60
