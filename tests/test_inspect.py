"""``bondbench inspect``: summaries, statistics, diff, CSV, plots, and truncated or bad files without tracebacks."""

import argparse
import csv
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from bondbench.compare.inspect import add_parser, diff, read_log, run, stats
from bondbench.compare.mcaplog import CHUNK_SIZE, RunLog
from bondbench.mjcf.results import RunStats, SimResult
from bondbench.mjcf.truck.names import INPUTS, SIGNALS


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="bondbench")
    add_parser(parser.add_subparsers(dest="command"))
    return parser.parse_args(["inspect", *map(str, argv)])


def result(model: str, t: np.ndarray, **signals: np.ndarray) -> SimResult:
    return SimResult(model, t, signals, RunStats(0.1, len(t), len(t), "RK4", 1e-3))


@pytest.fixture(scope="module")
def log_path(tmp_path_factory):
    """fullbody at 1 kHz, reduced at 500 Hz; reduced = fullbody + 1 mm on heave, + a 50 N step on a force."""
    path = tmp_path_factory.mktemp("inspect") / "run.mcap"
    t_full, t_red = np.arange(2001) / 1000.0, np.arange(1001) / 500.0
    full = result("fullbody", t_full, base_heave=0.02 * t_full, susp_force_rl=1e4 + 0 * t_full)
    red = result(
        "reduced", t_red, base_heave=0.02 * t_red + 1e-3, susp_force_rl=1e4 + 50.0 * (t_red >= 1.5), cab_roll=0 * t_red
    )
    with RunLog(path, "truck", SIGNALS, INPUTS, {"scenario": {"name": "synthetic"}}) as log:
        log.write_signals(red)
        log.write_signals(full)
        log.write_inputs(t_full, {"road_fl": 0.03 * np.sin(t_full)})
        log.write_metrics({"passed": True})
    return path


def test_summary_lists_channels_rates_ranges_and_metadata(log_path, capsys):
    assert run(parse(log_path)) == 0
    out = capsys.readouterr().out
    lines = {line.split()[0]: line.split() for line in out.splitlines() if line.startswith("/")}
    assert lines["/fullbody/signals"][1:6] == ["bondbench/msg/TruckSignals", "2001", "1000", "0", ".."]
    assert lines["/fullbody/signals"][6] == "2"
    assert lines["/reduced/signals"][2:4] == ["1001", "500"]
    assert lines["/metrics"][2:4] == ["1", "-"]
    assert "run complete; file intact; 5004 messages recovered" in out
    assert "metadata scenario:\n  name: synthetic" in out
    assert "metadata run:\n  status: complete" in out


def test_stats_match_hand_values(log_path, capsys):
    s = stats(np.array([3.0, -4.0, np.nan]))
    assert (s["min"], s["max"], s["mean"]) == (-4.0, 3.0, -0.5)
    assert s["rms"] == pytest.approx(np.sqrt(12.5))
    assert run(parse(log_path, "--stats")) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines() if line.startswith("base_heave")]
    assert [r[1] for r in rows] == ["reduced", "fullbody"]
    full = dict(zip(["min", "max", "mean", "rms"], map(float, rows[1][2:]), strict=True))
    assert full["min"] == 0 and full["max"] == pytest.approx(0.04) and full["mean"] == pytest.approx(0.02)
    assert full["rms"] == pytest.approx(0.04 / np.sqrt(3), rel=1e-3)  # RMS of a ramp 0..a is a/sqrt(3)


def test_diff_resamples_reduced_onto_fullbody_time(log_path, capsys):
    log = read_log(log_path)
    by_name = {d.signal: d for d in diff(log.signals("reduced"), log.signals("fullbody"))}
    assert set(by_name) == {"base_heave", "susp_force_rl"}  # cab_roll exists in the reduced model only
    heave = by_name["base_heave"]
    assert heave.rmse == pytest.approx(1e-3) and heave.nrmse == pytest.approx(1e-3 / 0.04)
    force = by_name["susp_force_rl"]
    # fullbody times past 1.5 s see the step (interpolated across 1.498..1.5 s); the range is 0, so the floor
    assert force.peak_error == pytest.approx(50.0) and 1.498 < force.worst_t <= 1.5 + 1e-9
    assert force.rmse == pytest.approx(50.0 * np.sqrt(501.5 / 2001), rel=2e-3)
    assert force.nrmse == pytest.approx(force.rmse / 1e3)  # 'force' floor, 1 kN
    assert run(parse(log_path, "--diff")) == 0
    row = next(line.split() for line in capsys.readouterr().out.splitlines() if line.startswith("base_heave"))
    assert row[1] == "m" and float(row[2]) == pytest.approx(1e-3, rel=1e-3) and row[3] == "2.500%"


def test_csv_one_file_per_channel_round_trips(log_path, tmp_path, capsys):
    assert run(parse(log_path, "--csv", tmp_path / "run.csv")) == 0
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == ["run_fullbody.csv", "run_inputs.csv", "run_reduced.csv"]
    with open(tmp_path / "run_reduced.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t", "base_heave", "cab_roll", "susp_force_rl"]  # the machine's signal order
    table = np.array(rows[1:], dtype=float)
    assert table.shape == (1001, 4)
    assert np.array_equal(table[:, 1], read_log(log_path).signals("reduced")["base_heave"])


def test_plot_writes_a_png_and_refuses_unknown_signals(log_path, tmp_path, capsys):
    png = tmp_path / "overlay.png"
    assert run(parse(log_path, "--plot", "base_heave,susp_force_rl", "--out", png)) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    capsys.readouterr()
    assert run(parse(log_path, "--plot", "no_such_signal", "--out", png)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no signal 'no_such_signal'" in err and "base_heave" in err
    assert run(parse(log_path, "--plot", "base_heave")) == 2
    assert "--plot needs --out" in capsys.readouterr().err


def test_truncated_files_recover_every_message_before_the_cut(log_path, tmp_path, capsys):
    data = log_path.read_bytes()
    full = read_log(log_path)
    assert not full.truncated and full.messages == 5004
    cut_path = tmp_path / "cut.mcap"
    counts = []
    for cut in [9, 200, 5_000, 20_000, 60_000, len(data) // 2, len(data) - 200, len(data) - 1, len(data)]:
        cut_path.write_bytes(data[:cut])
        log = read_log(cut_path)
        assert log.truncated == (cut < len(data))
        counts.append(log.messages)
        red = log.signals("reduced")
        if "base_heave" in red:  # what was recovered is exactly the start of what was written
            n = len(red["t"])
            assert np.array_equal(red["base_heave"], full.signals("reduced")["base_heave"][:n])
        code = run(parse(cut_path))
        out, err = capsys.readouterr()
        assert code == (0 if log.messages else 1) and "Traceback" not in out + err
        if cut < len(data):
            assert "TRUNCATED" in out and f"; {log.messages} messages recovered" in out
    assert counts == sorted(counts) and counts[0] == 0 and counts[-1] == 5004
    assert counts[-2] == 5004  # cut inside the summary section: every message is still there
    assert 0 < counts[3] < counts[4] < 5004


@pytest.mark.parametrize("content", [None, b"", b"not an mcap file at all\n", b"\x89MCAP0\r"])
def test_missing_or_non_mcap_file_is_one_line_exit_2(tmp_path, capsys, content):
    path = tmp_path / "bad.mcap"
    if content is not None:
        path.write_bytes(content)
    assert run(parse(path)) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "Traceback" not in err
    assert str(path) in err and ("not an MCAP file" in err or "No such file" in err)


WRITER = textwrap.dedent(
    """
    import sys, time
    import numpy as np
    from bondbench.compare.mcaplog import RunLog
    from bondbench.mjcf.results import RunStats, SimResult
    from bondbench.mjcf.truck.names import INPUTS, SIGNALS

    with RunLog(sys.argv[1], "truck", SIGNALS, INPUTS, {"scenario": {"name": "killed"}}) as log:
        for k in range(100000):
            t = (k * 50 + np.arange(50)) / 1000.0
            log.write_signals(SimResult("fullbody", t, {"base_heave": np.sin(t)}, RunStats(0, 0, 0, "RK4", 1e-3)))
            print(k, flush=True)
            time.sleep(0.005)
    """
)


def test_killed_writer_leaves_a_file_inspect_can_read(tmp_path, capsys):
    path = tmp_path / "killed.mcap.part"  # a writer killed outright never moves its file onto killed.mcap
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(tmp_path / "killed.mcap")], stdout=subprocess.PIPE,
                            text=True)  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and (not path.exists() or path.stat().st_size < 4 * CHUNK_SIZE):
            time.sleep(0.05)
        assert path.stat().st_size >= 4 * CHUNK_SIZE, "writer produced too little before the deadline"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == -signal.SIGKILL and not (tmp_path / "killed.mcap").exists()
    log = read_log(path)
    assert log.truncated and log.messages > 0
    assert log.metadata["scenario"] == {"name": "killed"} and "run" not in log.metadata
    heave = log.signals("fullbody")
    assert np.array_equal(heave["t"], np.arange(log.messages) / 1000.0)
    assert np.array_equal(heave["base_heave"], np.sin(heave["t"]))
    assert run(parse(path)) == 0
    out = capsys.readouterr().out
    assert "TRUNCATED" in out and f"; {log.messages} messages recovered" in out


def _chunk_offsets(data: bytes) -> list[int]:
    """Byte offsets of the top-level chunk records of an MCAP file (walked record by record)."""
    pos, out = 8, []
    while pos + 9 <= len(data):
        opcode, length = data[pos], int.from_bytes(data[pos + 1 : pos + 9], "little")
        if opcode == 0x06:
            out.append(pos)
        if opcode == 0x02:  # footer
            break
        pos += 9 + length
    return out


@pytest.mark.parametrize("damage", ["length", "payload"])
def test_a_corrupt_record_is_skipped_and_what_follows_recovered(log_path, tmp_path, capsys, damage):
    data = bytearray(log_path.read_bytes())
    chunks = _chunk_offsets(bytes(data))
    bad = chunks[len(chunks) // 2]
    if damage == "length":
        data[bad + 8] ^= 0x40  # the length's top byte: a record "of 4.6e18 bytes" (MemoryError before)
    else:
        data[bad + 60] ^= 0xFF  # inside the compressed records: the CRC or the decompression fails
    path = tmp_path / "corrupt.mcap"
    path.write_bytes(bytes(data))
    log = read_log(path)
    whole = read_log(log_path)
    assert log.corrupt_at and log.corrupt_at[0][0] == bad and log.corrupt_at[0][1] == chunks[len(chunks) // 2 + 1]
    assert 0 < log.messages < whole.messages
    assert log.metadata["run"] == {"status": "complete"}  # the run record, written last, is recovered
    assert run(parse(path)) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert f"CORRUPT at byte {bad}" in first and "run complete" in first


def test_an_aborted_run_says_so_in_the_first_line(tmp_path, capsys):
    path = tmp_path / "aborted.mcap"
    with pytest.raises(RuntimeError), RunLog(path, "truck", SIGNALS, INPUTS, {}) as log:
        log.write_metrics({"passed": False})
        raise RuntimeError("model blew up at t = 1.2 s")
    assert run(parse(path)) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert "run aborted (model blew up at t = 1.2 s); file intact" in first


def test_a_foreign_log_reusing_bondbench_schema_names_is_read_without_a_crash(tmp_path, capsys):
    from mcap.writer import Writer

    path = tmp_path / "foreign.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        schema = w.register_schema("bondbench.TruckSignals", "jsonschema", b"{}")
        channel = w.register_channel("/reduced/signals", "json", schema)
        for i, payload in enumerate((b"[1, 2, 3]", b"not json", b'{"t": 0.5, "base_heave": 0.1}')):
            w.add_message(channel, log_time=i, data=payload, publish_time=i)
        w.finish()
    log = read_log(path)
    assert log.messages == 3 and log.undecoded == 2 and log.signals("reduced")["base_heave"].tolist() == [0.1]
    assert run(parse(path, "--stats")) == 0
    assert "Traceback" not in capsys.readouterr().err


def test_tables_alone_unless_the_summary_is_asked_for(log_path, capsys):
    assert run(parse(log_path, "--diff")) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].startswith("signal") and "metadata" not in out
    assert run(parse(log_path, "--diff", "--summary")) == 0
    assert "metadata scenario:" in capsys.readouterr().out
