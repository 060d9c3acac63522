"""A `bondbench run` killed in the middle of the full model's simulation leaves a log that holds that model's
signals up to within one streamed slice (``STREAM_SECONDS`` of simulated time) of where it stood, each sample equal
to a complete run's; an interrupted one (Ctrl-C) leaves a finished log that says it was aborted."""

import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from bondbench.compare import harness
from bondbench.compare.cli import build_parser
from bondbench.compare.cli import main as cli
from bondbench.compare.inspect import read_log
from bondbench.compare.registry import get
from bondbench.mjcf.timing import STREAM_SECONDS

ARGS = ["run", "truck", "--model", "fullbody", "--road-class", "C", "--speed", "60", "--duration", "30"]
KILL_AFTER = 5.0  # s of simulated time the full model has computed when the test kills the run

# `bondbench run`, printing each slice's last time as the model hands it to the log's sink (before it is written):
# the test then knows where the model stood when it was killed.
CHILD = textwrap.dedent(
    """
    import sys
    from bondbench.compare import harness
    from bondbench.compare.cli import main

    write = harness.Stream.__call__

    def reporting(self, part):
        print(self.model, repr(float(part.t[-1])), flush=True)
        write(self, part)

    harness.Stream.__call__ = reporting
    sys.exit(main(sys.argv[1:]))
    """
)


@pytest.fixture(scope="module")
def complete():
    """The same run, whole: the full model's result as the harness compares and logs it."""
    args = build_parser().parse_args([*ARGS, "--out", "unused.mcap"])
    scenario = get("truck").scenario_from_args(args)
    return harness.run(scenario, ("fullbody",), repeat=1).results["fullbody"]


def kill_mid_run(out, how: signal.Signals) -> tuple[float, int]:
    """Start the run, send ``how`` once the full model has computed ``KILL_AFTER`` s; the last time it reported
    and the run's exit status."""
    proc = subprocess.Popen([sys.executable, "-c", CHILD, *ARGS, "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    stood = -1.0
    try:
        for line in proc.stdout:
            model, _, t = line.partition(" ")
            if model == "fullbody" and float(t) >= KILL_AFTER:
                stood = float(t)
                proc.send_signal(how)
                break
    finally:
        proc.stdout.close()
        if proc.wait(timeout=60) is None:
            proc.kill()
        proc.stderr.close()
    assert 0 < stood < 30, "the run ended before the test could kill it mid-simulation"
    return stood, proc.returncode


def test_a_run_killed_mid_simulation_keeps_the_full_model_up_to_its_last_slice(tmp_path, complete, capsys):
    out = tmp_path / "killed.mcap"
    stood, status = kill_mid_run(out, signal.SIGKILL)
    assert status == -signal.SIGKILL
    part = tmp_path / "killed.mcap.part"
    assert part.exists() and not out.exists()  # killed outright: never moved into place
    log = read_log(part)
    assert log.truncated and "run" not in log.metadata and log.status.startswith("truncated")
    got = log.signals("fullbody")
    last = log.last_time("fullbody")
    rate = 1.0 / (complete.t[1] - complete.t[0])
    assert stood - STREAM_SECONDS - 1.5 / rate <= last <= stood  # the slice in hand at the kill at most is lost
    n = len(got["t"])
    assert np.array_equal(got["t"], complete.t[:n])  # a prefix, every sample in order
    for name, values in complete.signals.items():
        if name != "t":  # the log's t is the result's time base (checked above)
            assert np.array_equal(got[name], values[:n]), name  # bit for bit the complete run's
    assert log.metadata["scenario"]["machine"] == "truck" and len(log.table("/inputs")["t"]) == len(complete.t)
    assert cli(["inspect", str(part)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert "run truncated" in first and "file TRUNCATED" in first and f"fullbody to t = {last:.6g} s" in first


def test_an_interrupted_run_finishes_its_log_and_says_aborted(tmp_path, complete, capsys):
    out = tmp_path / "interrupted.mcap"
    assert kill_mid_run(out, signal.SIGINT)[1] == 130  # interrupted: exit 130, no traceback
    assert out.exists() and not (tmp_path / "interrupted.mcap.part").exists()
    log = read_log(out)
    assert not log.truncated and log.metadata["run"] == {"status": "aborted", "error": "interrupted"}
    got = log.signals("fullbody")
    n = len(got["t"])
    assert 0 < n < len(complete.t) and np.array_equal(got["susp_defl_rl"], complete.signals["susp_defl_rl"][:n])
    assert cli(["inspect", str(out)]) == 0
    assert "run aborted (interrupted); file intact" in capsys.readouterr().out.splitlines()[0]
