"""Truck sweeps on the fast paths: the batched reduced kernel with per-variant controllers and the closed-loop
full rollout equal their per-variant runs bit for bit; the paths give one table; bad input fails alone."""

from __future__ import annotations

import dataclasses
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from bondbench.compare import sweep_run
from bondbench.compare.cli import main
from bondbench.compare.registry import builtin
from bondbench.compare.sweep_mjcf import Address, SweepError, base_values, edited_scene
from bondbench.compare.truck import fast, runs
from bondbench.reduced.bondgraph.batch import simulate_batch
from bondbench.reduced.truck import ReducedTruck
from bondbench.reduced.truck.params import TruckParams

BASE = "truck_rig_60kmh_paper"
CASES = (("paper", 0.8, 1.0, 40.0), ("paper", 1.2, 1.3, 60.0), ("pid", 1.0, 0.7, 80.0), ("passive", 1.1, 1.0, 50.0))


@pytest.fixture(scope="module")
def items(tmp_path_factory) -> list:
    """Variants differing in cargo mass, PID gain, control mode and speed, each on its own edited scene."""
    base = builtin()[BASE]
    scene = runs.sweep_scene(base)
    mass, gain = Address.parse("body/cargo/mass", "test"), Address.parse("numeric/pid_kp", "test")
    own = base_values(scene, [mass, gain])
    folder = tmp_path_factory.mktemp("mjcf")
    out = []
    for control, m, k, speed in CASES:
        options = dataclasses.replace(base.options, control=control, speed_kmh=speed)
        scenario = dataclasses.replace(base, duration=0.4, options=options)
        out.append((scenario, edited_scene(scene, [(mass, m * own[mass]), (gain, k * own[gain])], folder)))
    return out


def test_batched_reduced_truck_equals_single_compiled_runs_bitwise(items):
    """The controllers (P and PID, per-variant gains and references) run inside the batched compiled loop."""
    batched = fast.batch_reduced(items, threads=2)
    refs = set()
    for (scenario, mjcf), (result, counts) in zip(items, batched, strict=True):
        single = ReducedTruck(TruckParams.from_mjcf(mjcf))  # the literal single-run module of this variant
        assert counts == single.counts()  # counted once for the family, equal to this variant's own count
        expect = single.simulate(runs.inputs(scenario, mjcf), scenario.duration, control=scenario.options.control,
                                 sample_rate=scenario.sample_rate)  # fmt: skip
        for name, values in expect.signals.items():
            np.testing.assert_array_equal(result.signals[name], values, err_msg=name)
        controller = single.controller(scenario.options.control)
        if controller is not None:
            refs.add(float(controller.ref[0]))
        assert scenario.options.control == "passive" or np.abs(result.signals["susp_force_rl"]).max() > 0
    assert len(refs) == 3  # every controlled variant has its own reference (its static deflection)


def test_batch_refuses_controllers_of_another_structure(items):
    trucks = [runs.reduced_truck(m) for _, m in items[1:3]]
    with pytest.raises(Exception, match="controllers differ"):
        roads = [t.system_inputs(runs.inputs(s, m)) for t, (s, m) in zip(trucks, items[1:3], strict=True)]
        simulate_batch([t.system for t in trucks], [t.x_eq for t in trucks], roads, 0.1, 5e-4, 500.0,
                       [trucks[0].controller("paper"), trucks[1].controller("p")])  # fmt: skip


@pytest.mark.parametrize("threads", [1, 2])
def test_closed_loop_rollout_equals_the_driver_bitwise(items, threads):
    rolled = fast.rollout_full(items, threads=threads)
    for (scenario, mjcf), (result, counts) in zip(items, rolled, strict=True):
        expect, expect_counts = runs.simulate(scenario, "fullbody", mjcf, None)
        assert counts == expect_counts and result.poses == {}
        for name, values in expect.signals.items():
            np.testing.assert_array_equal(result.signals[name], values, err_msg=name)


def _sweep(folder: Path, body: str, name: str) -> Path:
    path = folder / name
    path.write_text(f'[sweep]\nbase = "{BASE}"\n{body}\n[[sweep.vary]]\nmjcf = "body/cargo/mass"\n'
                    'values = [-1.0, 0.9, 1.1]\nrelative = true\n[[sweep.vary]]\nscenario = "speed_kmh"\n'
                    'values = [40.0, 70.0]\n[[sweep.vary]]\nscenario = "duration"\nvalues = [0.3]\n')  # fmt: skip
    return path


def test_fast_local_and_process_sweeps_equal_the_per_variant_sweep(tmp_path):
    """One table whichever path ran it; the invalid variants (a negative mass) fail alone with their reason."""
    slow = sweep_run.run(_sweep(tmp_path, "", "a.toml"), tmp_path / "a", runner="local", plots=False)
    path = _sweep(tmp_path, "fast = true", "b.toml")
    quick = sweep_run.run(path, tmp_path / "b", runner="local", plots=False)
    procs = sweep_run.run(path, tmp_path / "c", runner="processes", workers=2, plots=False)
    status = slow.groupby("variant")["status"].first()
    assert list(status) == ["failed", "failed", "ok", "ok", "ok", "ok"]
    assert "body/cargo/mass = -" in slow[slow.variant == 0].reason.iloc[0]
    checked = slow[(slow.status == "ok") & slow.tolerance.notna()]
    assert len(checked) == 4 * 13 and checked.passed.all() and (checked.nrmse < 0.01).all()  # the 13 checked signals
    drop = (*sweep_run.WALL_COLUMNS, "key")
    assert sweep_run.comparable(quick, drop).equals(sweep_run.comparable(slow, drop))
    assert sweep_run.comparable(procs).equals(sweep_run.comparable(quick))


def test_a_misspelt_truck_body_names_the_closest(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(f'[sweep]\nbase = "{BASE}"\n[[sweep.vary]]\nmjcf = "body/carg/mass"\nvalues = [1.0]\n')
    assert main(["sweep", str(path), "--out", str(tmp_path / "o"), "--runner", "local"]) == 2
    err = capsys.readouterr().err.strip()
    assert "no body named 'carg'; closest: cargo" in err and "\n" not in err


def test_a_scheduler_that_accepts_but_never_answers_times_out(monkeypatch):
    """A port that takes the connection and stays silent (not a refused one): the error comes at the timeout."""
    monkeypatch.setattr(sweep_run, "SCHEDULER_TIMEOUT_S", 1.0)
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    held: list[socket.socket] = []
    threading.Thread(target=lambda: held.append(server.accept()[0]), daemon=True).start()
    start = time.perf_counter()
    try:
        with pytest.raises(SweepError, match="no Dask scheduler answered within 1 s"):
            sweep_run.connect(f"tcp://127.0.0.1:{server.getsockname()[1]}", 1)
    finally:
        for s in (*held, server):
            s.close()
    assert time.perf_counter() - start < 8.0
