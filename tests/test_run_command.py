"""`bondbench run` end to end: the MCAP file it writes holds what the issue promises, and reads back."""

import struct

import numpy as np
from mcap.reader import make_reader

from bondbench.compare.cli import main
from bondbench.compare.inspect import read_log
from bondbench.mjcf.names import WHEELS, names_of
from bondbench.mjcf.truck.names import SIGNALS


def read_signals(path, model: str) -> dict:
    """The model's signals from a complete (not truncated) log."""
    log = read_log(path)
    assert not log.truncated
    return log.signals(model)


REQUIRED = (
    ["t"]
    + [f"{b}_{d}" for b in ("base", "cab", "cargo") for d in ("heave", "roll", "pitch")]
    + [f"{kind}_{w}" for kind in ("susp_defl", "susp_force", "tyre_defl") for w in WHEELS]
)


def test_run_truck_reduced_writes_signals_as_cdr_with_a_ros2msg_schema(tmp_path, capsys):
    out = tmp_path / "run.mcap"
    assert main(["run", "truck", "--model", "reduced", "--speed", "60", "--control", "pid", "--duration", "1.5",
                 "--out", str(out)]) == 0  # fmt: skip
    with open(out, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        channels = {c.topic: c for c in summary.channels.values()}
        first = next(reader.iter_messages(topics=["/reduced/signals"]))[2]
    assert "/reduced/signals" in topics and "/fullbody/signals" not in topics
    schema = topics["/reduced/signals"]
    assert schema.encoding == "ros2msg" and channels["/reduced/signals"].message_encoding == "cdr"
    lines = {line.split()[1]: line for line in schema.data.decode().splitlines() if line.startswith("float64 ")}
    assert set(REQUIRED) <= set(lines) and lines["susp_defl_rl"].endswith("(m)")
    assert list(lines) == names_of(SIGNALS) and len(first.data) == 4 + 8 * len(lines)
    values = dict(zip(lines, struct.unpack_from(f"<{len(lines)}d", first.data, 4), strict=True))
    assert values["t"] == 0.0
    signals = read_signals(out, "reduced")
    assert signals["t"][-1] == 1.5 and len(signals["t"]) == 751
    # PID on both rear suspensions: the run starts at equilibrium and the bump moves the rear later
    assert abs(signals["susp_defl_rl"][0]) < 1e-12 and np.max(np.abs(signals["susp_defl_rl"])) > 1e-3


def test_run_truck_both_models_agree_in_the_log(tmp_path, capsys):
    out = tmp_path / "both.mcap"
    assert main(["run", "truck", "--speed", "40", "--control", "paper", "--duration", "1.5", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "speed ratio" in printed and "FAIL" not in printed
    reduced, full = read_signals(out, "reduced"), read_signals(out, "fullbody")
    np.testing.assert_array_equal(reduced["t"], full["t"])
    span = np.ptp(full["susp_defl_rl"])
    assert np.sqrt(np.mean((reduced["susp_defl_rl"] - full["susp_defl_rl"]) ** 2)) < 0.01 * span
