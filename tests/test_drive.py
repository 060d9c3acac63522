"""``bondbench drive``: scripted sessions paced in real time, their logs and latency statistics, the live view
(a WebSocket client), the keyboard in a pseudo-terminal, and bad input. Drives the loader (compare/loader/keys.py)
and, in the replay test, the truck and the quarter-car too (compare/<machine>/keys.py)."""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from websockets.sync.client import connect

from bondbench.compare import drive, foxglove
from bondbench.compare.cli import main
from bondbench.compare.drive_input import DriveInputError, Script
from bondbench.compare.inspect import read_log
from bondbench.compare.mcaplog import RunLog, scene_entities, schema_fields
from bondbench.compare.registry import get
from bondbench.mjcf.files import compile_file
from bondbench.mjcf.results import RunStats, SimResult

MACHINE = "loader"
SUBPROTOCOL = "foxglove.sdk.v1"  # the Foxglove SDK's WebSocket protocol


def _script(path: Path, lines: list[dict]) -> Path:
    path.write_text("".join(json.dumps(line) + "\n" for line in lines), encoding="utf-8")
    return path


def _spec(machine: str = MACHINE):
    return get(machine).drive()


def _control(name: str, machine: str = MACHINE):
    return next(c for c in _spec(machine).controls if c.name == name)


def test_latency_statistics_of_known_latencies():
    period = 1e-3
    late = np.array([0.1, 0.2, 0.3, 0.4, 1.5, 0.2, 0.2, 2.5, 0.3, 0.3]) * period
    stats = drive.Latency.of(late, period)
    assert stats.n == 10 and stats.overruns == 2  # the two ticks past their deadline
    assert stats.median == pytest.approx(0.3 * period) and stats.max == pytest.approx(2.5 * period)
    assert stats.p99 == pytest.approx(np.percentile(late, 99)) and not stats.on_target
    assert drive.Latency.of(np.full(5, 0.1 * period), period).on_target
    # overruns are counted on each tick's whole work (its step and the sample read out after it)
    work = late + np.array([0, 0, 0, 0.7, 0, 0, 0, 0, 0, 0]) * period
    split = drive.Latency.of(late, period, work)
    assert split.overruns == 3 and split.median == stats.median and split.max == stats.max


def _loader_moved(signals: dict[str, np.ndarray]) -> None:
    """Forward speed and a left steer: the loader moves forward (+x) and articulates to the left (+)."""
    assert signals["x"][-1] - signals["x"][0] > 0.1 and signals["artic"][-1] - signals["artic"][0] > 0.01


def _truck_moved(signals: dict[str, np.ndarray]) -> None:
    """Rear left pushed up, rear right down: the two deflections part, in opposite signs."""
    left = signals["susp_defl_rl"][-1] - signals["susp_defl_rl"][0]
    right = signals["susp_defl_rr"][-1] - signals["susp_defl_rr"][0]
    assert left * right < 0


def _quarter_car_moved(signals: dict[str, np.ndarray]) -> None:
    """A force pushing body and wheel apart: the suspension extends (deflection, compression +, falls below zero)
    and the body rises."""
    assert signals["susp_defl"][-1] < -0.01 and signals["body_heave"][-1] > 0.01


REPLAYS = {
    "loader": (lambda: {"speed": 0.5 * _control("speed").high, "steer": 0.5 * _control("steer").high},
               ("x", "yaw", "artic", "pitch"), _loader_moved),
    "truck": (lambda: {"susp_act_rl": 0.5 * _control("susp_act_rl", "truck").high,
                       "susp_act_rr": -0.5 * _control("susp_act_rr", "truck").high},
              ("base_roll", "susp_defl_rl", "susp_defl_rr", "susp_force_rl"), _truck_moved),
    "quarter_car": (lambda: {"susp_act": 0.5 * _control("susp_act", "quarter_car").high},
                    ("body_heave", "wheel_heave", "susp_defl", "tyre_load"), _quarter_car_moved),
}  # fmt: skip


@pytest.mark.parametrize(
    ("machine", "model", "period"),
    [
        ("loader", "reduced", 1e-3),
        ("loader", "fullbody", 2.5e-3),
        ("truck", "reduced", 1e-3),
        ("quarter_car", "fullbody", 1e-3),
    ],
)
def test_scripted_session_log_matches_an_unpaced_replay(machine, model, period, tmp_path, capsys):
    """A 1.2 s session at the model's drive rate (the reduced loader's 1 kHz, the full loader's 2.5 ms MJCF
    timestep): the log holds every sample with the held commands, /metrics the latency of every tick, and the
    signals are those of the same stepper run off the clock with the same commands."""
    make, compared, moved = REPLAYS[machine]
    commands = make()
    lines = [{"t": 0.0}, {"t": 0.4, **commands}, {"t": 1.2}]
    out = tmp_path / "s.mcap"
    assert main(["drive", machine, "--model", model, "--input", str(_script(tmp_path / "s.jsonl", lines)), "--out",
                 str(out), "--no-live"]) == 0  # fmt: skip
    printed = capsys.readouterr().out
    ticks = round(1.2 / period)
    assert f"step latency over {ticks} ticks of {1e3 * period:g} ms" in printed and "complete" in printed
    log = read_log(out)
    assert log.status == "complete" and not log.truncated
    metrics = log.rows["/metrics"][0]
    assert metrics["drive"]["status"] == "complete" and metrics["drive"]["duration_s"] == pytest.approx(1.2)
    latency = metrics["latency"]
    assert latency["n"] == ticks and latency["period"] == pytest.approx(period)
    assert 0 < latency["median"] <= latency["p99"] <= latency["max"] and 0 <= latency["overruns"] <= ticks
    work = metrics["work"]  # each tick's step and then its sample read out: never shorter than the step
    assert work["n"] == ticks and work["median"] >= latency["median"] and work["max"] >= latency["max"]
    assert work["overruns"] == latency["overruns"] and metrics["drive"]["scheduling"]
    signals, inputs = log.signals(model), log.table("/inputs")
    rate = get(machine).default_sample_rate
    np.testing.assert_allclose(signals["t"], np.arange(round(1.2 * rate) + 1) / rate, atol=1e-12)
    name, value = next(iter(commands.items()))
    held, t_in = inputs[name], inputs["t"]
    assert (held[t_in < 0.4 - 1e-9] == 0).all() and (held[t_in > 0.4] == value).all()
    assert log.channels["/tf"].count >= 1.2 * 50 and log.channels["/scene"].count >= 1

    stepper, period = _spec(machine).stepper(model)
    stepper.reset()
    every = round(1 / (rate * period))
    neutral = _spec(machine).neutral()
    replay = {name: [value] for name, value in stepper.signals().items()}
    for k in range(1, ticks + 1):
        stepper.step({**neutral, **commands} if (k - 1) * period >= 0.4 - 1e-12 else neutral, 1)
        if k % every == 0:
            for name, value in stepper.signals().items():
                replay[name].append(value)
    for name in compared:
        np.testing.assert_array_equal(signals[name], np.array(replay[name]), err_msg=name)
    moved(signals)


def test_live_view_serves_signals_and_tf(tmp_path):
    """A WebSocket client connected during a scripted session gets the advertised channels, signal samples
    (every signal, simulated time) and /tf frames of the model's bodies."""
    script = _script(tmp_path / "live.jsonl", [{"t": 0.0}, {"t": 3.0}])
    proc = _drive("--input", str(script), "--out", str(tmp_path / "live.mcap"), "--port", "0", live=True)
    try:
        url = None
        for line in proc.stdout:
            found = re.search(r"live view: (ws://\S+)", line)
            if found:
                url = found.group(1)
                break
        assert url, proc.stderr.read()
        got: dict[str, list[dict]] = {}
        with connect(url, subprotocols=[SUBPROTOCOL], open_timeout=10) as ws:
            channels, fields = {}, {}
            while not channels:
                message = json.loads(ws.recv(timeout=10))
                if message["op"] == "advertise":
                    channels = {c["id"]: c["topic"] for c in message["channels"]}
                    fields = {c["topic"]: schema_fields(c["schema"]) for c in message["channels"]
                              if c["encoding"] == "cdr"}  # fmt: skip
            subscribe = [{"id": i, "channelId": i} for i in channels]
            ws.send(json.dumps({"op": "subscribe", "subscriptions": subscribe}))
            deadline = time.monotonic() + 1.0
            while time.monotonic() < deadline:
                data = ws.recv(timeout=5)
                if isinstance(data, bytes) and data[0] == 1:  # message data: opcode, subscription, log time
                    sub = int.from_bytes(data[1:5], "little")
                    topic, payload = channels[sub], data[13:]
                    if topic in fields:  # CDR samples, as in the log
                        assert payload[:4] == b"\x00\x01\x00\x00" and len(payload) == 4 + 8 * len(fields[topic])
                        values = struct.unpack_from(f"<{len(fields[topic])}d", payload, 4)
                        got.setdefault(topic, []).append(dict(zip(fields[topic], values, strict=True)))
                    else:
                        got.setdefault(topic, []).append(json.loads(payload))
        assert set(channels.values()) >= {"/reduced/signals", "/inputs", "/tf", "/scene"}
        samples = got["/reduced/signals"]
        assert len(samples) > 10 and set(get(MACHINE).signal_names) <= set(samples[-1])
        times = [s["t"] for s in samples]
        assert times == sorted(times) and 0 < times[-1] <= 3.0
        frames = {t["child_frame_id"] for m in got["/tf"] for t in m["transforms"]}
        assert all(t["parent_frame_id"] == "world" for t in got["/tf"][0]["transforms"])
        assert frames == {f"reduced/{body}" for body in _spec().stepper("reduced")[0].poses()}  # all it draws
        entities = {e["id"] for m in got["/scene"] for e in m["entities"]}
        assert entities >= frames | {"reduced/label", "reduced/terrain"}  # the scene reached a late subscriber
        assert proc.wait(timeout=30) == 0
    finally:
        proc.kill()
        proc.wait()


def test_bad_script_line_is_named(tmp_path, capsys):
    script = tmp_path / "bad.jsonl"
    script.write_text('{"t": 0, "speed": 0}\n{"t": 0.5, "susp_act_rl": 0.1}\n', encoding="utf-8")
    assert main(["drive", MACHINE, "--input", str(script), "--out", str(tmp_path / "o.mcap"), "--no-live"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"{script}:2: unknown command 'susp_act_rl'" in err
    assert not (tmp_path / "o.mcap").exists()


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ('{"t": 0}\nnot json\n', ":2: not JSON"),
        ('{"t": 1}\n{"t": 0.5}\n', ":2: t = 0.5 s is before"),
        ('{"speed": 1}\n', ':1: needs "t"'),
        ('{"t": 0, "speed": 1e12}\n', ":1: speed = 1e+12 m/s is outside its range"),
        ('{"t": 0, "speed": "x"}\n', ":1: speed must be a finite number"),
        ('{"t": 0, "speed": true}\n', ":1: speed must be a finite number"),
        ("[1, 2]\n", ":1: expected an object"),
    ],
)
def test_script_errors(tmp_path, text, words):
    path = tmp_path / "s.jsonl"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DriveInputError, match=re.escape(words)):
        Script(path, _spec())


def test_script_holds_commands_until_changed(tmp_path):
    speed, steer = 0.5 * _control("speed").high, 0.5 * _control("steer").high
    path = _script(tmp_path / "s.jsonl", [{"t": 0.5, "speed": speed}, {"t": 1.0, "steer": steer}])
    script = Script(path, _spec())
    neutral = _spec().neutral()
    assert script.poll(0.0) is None and not script.finished(0.9)
    assert script.poll(0.5) == {**neutral, "speed": speed}
    assert script.poll(0.7) is None
    assert script.poll(1.0) == {**neutral, "speed": speed, "steer": steer} and script.finished(1.0)


def test_port_in_use_is_one_line(tmp_path, capsys):
    script = _script(tmp_path / "s.jsonl", [{"t": 0.0}, {"t": 0.1}])
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["drive", MACHINE, "--input", str(script), "--out", str(tmp_path / "o.mcap"),
                     "--port", str(port)]) == 2  # fmt: skip
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"port {port}" in err and "--port N" in err and "--no-live" in err


def test_keyboard_needs_a_terminal(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdin", open(os.devnull))  # noqa: SIM115 - closed with the test's process
    assert main(["drive", MACHINE, "--out", str(tmp_path / "o.mcap"), "--no-live"]) == 2
    assert "needs a terminal" in capsys.readouterr().err and not (tmp_path / "o.mcap").exists()


def test_foreign_out_file_is_not_overwritten(tmp_path, capsys):
    out = tmp_path / "notes.mcap"
    out.write_text("mine", encoding="utf-8")
    script = _script(tmp_path / "s.jsonl", [{"t": 0.0}, {"t": 0.1}])
    assert main(["drive", MACHINE, "--input", str(script), "--out", str(out), "--no-live"]) == 2
    assert out.read_text(encoding="utf-8") == "mine" and "refusing" in capsys.readouterr().err


def test_ctrl_c_aborts_with_the_log_closed(tmp_path):
    script = _script(tmp_path / "long.jsonl", [{"t": 0.0}, {"t": 60.0}])
    out = tmp_path / "abort.mcap"
    proc = _drive("--input", str(script), "--out", str(out))
    try:
        _started(proc)
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        rest, err = proc.stdout.read(), proc.stderr.read()
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "aborted" in rest and "interrupted (Ctrl-C)" in rest
    log = read_log(out)
    assert not log.truncated and log.status.startswith("aborted") and "Ctrl-C" in log.status
    metrics = log.rows["/metrics"][0]
    assert metrics["drive"]["status"] == "aborted" and 0 < metrics["drive"]["duration_s"] < 60
    assert metrics["latency"]["n"] > 0 and len(log.signals("reduced")["t"]) > 1


@pytest.mark.filterwarnings("ignore:.*DISPLAY")  # glfw, imported by the viewer, finds no display here
def test_viewer_physics_is_the_steppers_data():
    """dm_control's viewer runtime (no window) steps the full-model environment and sees the stepper's own data."""
    from dm_control.viewer import runtime

    from bondbench.compare import suite
    from bondbench.compare.drive_viewer import ViewerEnvironment

    env = ViewerEnvironment(suite.load("truck", "active_rear_suspension", "fullbody"))
    viewer = runtime.Runtime(env)
    assert viewer._start()
    for _ in range(3):
        viewer.tick(0.01, False)
    stepper = env.env.physics
    assert viewer.get_time() == stepper.data.time > 0 and env.physics.data.ptr is stepper.data
    np.testing.assert_array_equal(env.physics.data.qpos, stepper.data.qpos)
    env.reset()  # the stepper makes a new MjData: the viewer's physics follows it
    assert env.physics.data.ptr is stepper.data and env.physics.data.time == 0


def _drive(*args: str, live: bool = False, **popen) -> subprocess.Popen:
    """``bondbench drive MACHINE ARGS`` (``--no-live`` unless ``live``) in a process of its own, its output read as
    text."""
    command = [sys.executable, "-m", "bondbench.compare.cli", "drive", MACHINE, *args, *([] if live else ["--no-live"])]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)


def _started(proc: subprocess.Popen) -> None:
    """Read the session's output up to the line saying it drives (the clock starts then)."""
    for line in proc.stdout:
        if line.startswith("driving"):
            return
    raise AssertionError(proc.stderr.read())


def test_killed_session_leaves_a_readable_part(tmp_path):
    script = _script(tmp_path / "long.jsonl", [{"t": 0.0}, {"t": 60.0}])
    out = tmp_path / "killed.mcap"
    proc = _drive("--input", str(script), "--out", str(out))
    try:
        _started(proc)
        time.sleep(2.5)
        proc.kill()
        proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert not out.exists()
    log = read_log(out.with_name(out.name + ".part"))
    assert log.truncated and log.status.startswith("truncated")
    t = log.signals("reduced")["t"]
    assert t[-1] >= 1.0 and (np.diff(t) > 0).all()  # at least the first one-second slice, in order


def test_keyboard_session_in_a_terminal(tmp_path):
    """Keys typed into a pseudo-terminal move the commands by their steps; q ends the session (complete)."""
    import pty

    out = tmp_path / "keys.mcap"
    leader, follower = pty.openpty()
    proc = _drive("--out", str(out), stdin=follower)
    try:
        _started(proc)
        time.sleep(0.5)
        os.write(leader, b"wwa")  # speed up two steps, steer left one
        time.sleep(0.5)
        os.write(leader, b"q")
        proc.wait(timeout=30)
        rest, err = proc.stdout.read(), proc.stderr.read()  # the same buffered reader as _started's
    finally:
        proc.kill()
        os.close(leader)
        os.close(follower)
    assert proc.returncode == 0, err
    assert "keys:" in rest and "end the session" in rest
    log = read_log(out)
    assert log.status == "complete"
    last = {name: values[-1] for name, values in log.table("/inputs").items()}
    assert last["speed"] == pytest.approx(2 * _control("speed").step)
    assert last["steer"] == pytest.approx(_control("steer").step) and last["lift_lever"] == 0


def _recorder_samples(model, n: int) -> list[drive.Sample]:
    """``n`` samples 10 ms apart of made-up signals and commands, every other one with poses of three bodies."""
    machine, spec = get(MACHINE), _spec()
    bodies = [model.body(i).name for i in range(1, 4)]
    samples = []
    for i in range(n):
        t = 0.01 * i
        signals = {name: np.sin(t + j) for j, name in enumerate(machine.signal_names) if name != "t"}
        commands = {c.name: 0.001 * i * (j + 1) for j, c in enumerate(spec.controls)}
        poses = {b: np.array([t, j, 0.5, 1.0, 0.0, 0.0, 0.0]) for j, b in enumerate(bodies)} if i % 2 == 0 else None
        samples.append(drive.Sample(t, signals, commands, poses))
    return samples


def _messages(path: Path) -> dict[str, list[tuple[int, bytes]]]:
    """Each topic's messages (log time, data) in the file's order."""
    out: dict[str, list[tuple[int, bytes]]] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=False):
            out.setdefault(channel.topic, []).append((message.log_time, bytes(message.data)))
    return out


def test_recorder_writes_in_its_window_the_messages_of_whole_slices(tmp_path):
    """The recorder thread takes up nothing while its window is shut, everything once it is open; writing in
    pieces gives, topic by topic, the messages a whole-run write of the same samples gives (the log format)."""
    machine = get(MACHINE)
    model = compile_file(machine.model_file(None))
    samples = _recorder_samples(model, 250)  # 2.5 s: three slices, the last one cut short
    controls = {c.name: c.description for c in _spec().controls}
    meta = {"drive": {"model": "reduced"}}

    log = RunLog(tmp_path / "pieces.mcap", MACHINE, machine.signals, controls, meta)
    recorder = drive.Recorder(log, None, "reduced", model, None)
    recorder.put(samples[0])
    recorder.settle()  # before the clock: the first sample and the scene
    assert recorder.pending == 0
    for sample in samples[1:]:
        recorder.put(sample)
    recorder.allow(time.perf_counter() - 1.0)  # a window that has already closed
    time.sleep(0.05)
    assert recorder.pending == len(samples) - 1  # nothing taken up outside a window
    recorder.allow(time.perf_counter() + 60.0)
    recorder.close()
    log.close()

    reference = RunLog(tmp_path / "whole.mcap", MACHINE, machine.signals, controls, meta)
    stats = RunStats(0.0, 0, 0, "", 0.0)
    t = np.array([s.t for s in samples])
    signals = {name: np.array([s.signals[name] for s in samples]) for name in samples[0].signals}
    reference.write_signals(SimResult("reduced", t, signals, stats))
    reference.write_inputs(t, {name: np.array([s.commands[name] for s in samples]) for name in samples[0].commands})
    posed = [s for s in samples if s.poses is not None]
    poses = {b: np.array([s.poses[b] for s in posed]) for b in posed[0].poses}
    reference.write_scene(model, SimResult("reduced", np.array([s.t for s in posed]), {}, stats, poses))
    reference.close()

    got, want = _messages(tmp_path / "pieces.mcap"), _messages(tmp_path / "whole.mcap")
    assert set(got) == set(want) == {"/reduced/signals", "/inputs", "/scene", "/tf"}
    for topic in want:
        assert got[topic] == want[topic], topic
    assert len(got["/reduced/signals"]) == 250 and len(got["/tf"]) == 125 and len(got["/scene"]) == 1


def test_live_scene_text_is_the_scene_built_at_that_time():
    """The live view's /scene message, built once and stamped per send, is byte for byte the scene's JSON built
    afresh at the time it is sent."""
    session = drive.prepare(get(MACHINE), "reduced")
    view = drive.live_view(session, 0)
    try:
        frames = [(f"reduced/{b}", session.model.body(b).id) for b in session.bodies]
        for t_ns in (0, 1, 999_999_999, 1_000_000_000, 61_234_567_890):
            fresh = scene_entities(session.model, MACHINE, "reduced", frames, t_ns, 0.0, session.world)
            assert view.scene_text(t_ns) == json.dumps(foxglove.scene_update(fresh)).encode()
    finally:
        view.close()
