"""`bondbench bench` measures what it claims: each setting's error against the converged full model, whole-call
timings from interleaved repeats after an untimed first call, and the frontier table and picture.

Nothing here passes or fails on a speed: the timing tests run on a fake clock and a fake ``simulate``.
"""

import csv
import re
from dataclasses import replace

import numpy as np
import pytest

from bondbench.compare import bench, timing
from bondbench.compare.cli import main
from bondbench.compare.frontier import COLUMNS, Point, pareto, rows
from bondbench.compare.harness import run
from bondbench.compare.machine import Bench, Setting
from bondbench.compare.registry import builtin, get
from bondbench.compare.timing import CallTiming, Spread, measure, paired_ratio, repeat_calls
from bondbench.mjcf.errors import SimulationError
from bondbench.mjcf.results import RunStats, SimResult


def test_spread_is_median_min_max_and_quartiles():
    s = Spread.of([3.0, 1.0, 2.0, 10.0])
    assert (s.median, s.lo, s.hi, s.n) == (2.5, 1.0, 10.0, 4)
    assert (s.q1, s.q3) == pytest.approx((1.75, 4.75))
    assert s.scaled(2.0).median == 5.0 and s.text(".2g") == "2.5 [1-10]"
    with pytest.raises(ValueError):
        Spread.of([])


def test_ratios_are_paired_repeat_by_repeat():
    full = CallTiming(1.0, (10.0, 20.0, 30.0), (0, 0, 0), (0, 0, 0))
    reduced = CallTiming(1.0, (1.0, 4.0, 3.0), (0, 0, 0), (0, 0, 0))
    r = paired_ratio(full, reduced)
    assert (r.median, r.lo, r.hi) == (10.0, 5.0, 10.0)  # 10/1, 20/4, 30/3: not median(full) / median(reduced)


def test_calls_are_interleaved_and_the_first_call_is_its_own_figure(monkeypatch):
    clock = {"t": 0.0}
    monkeypatch.setattr(timing.time, "perf_counter", lambda: clock["t"])
    monkeypatch.setattr(timing.time, "process_time", lambda: clock["t"])
    order = []

    def call(label, first_cost, cost):
        def f():
            order.append(label)
            clock["t"] += first_cost if order.count(label) == 1 else cost
            return label

        return f

    m = measure({"a": call("a", 5.0, 1.0), "b": call("b", 7.0, 2.0)}, 3, inner=lambda r: 0.5)
    assert order == ["a", "b"] + ["a", "b"] * 3
    assert m.timings["a"].first_s == 5.0 and m.timings["a"].wall_s == (1.0, 1.0, 1.0)
    assert m.timings["b"].compile_s == 5.0 and m.timings["b"].cpu.median == 2.0 and m.timings["b"].inner_s[0] == 0.5
    with pytest.raises(ValueError):
        repeat_calls({"a": call("a", 0, 0)}, 0, inner=lambda r: 0.0)


def _fake_machine(calls, diverge=frozenset()):
    """The truck's adapter with a fake simulate: full-model error proportional to the step, the reduced model a
    fixed 1 % of the range off, each call logged in ``calls``."""
    truck = get("truck")
    signals = [t.signal for t in builtin()[truck.bench.scenario].tolerances]

    def simulate(scenario, model, mjcf=None, setting=None, sink=None, poses=True):
        setting = setting or Setting()
        calls.append((model, setting))
        dt = setting.timestep or 1e-3
        if setting.timestep in diverge:
            raise SimulationError(f"step {dt:g} s is unstable")
        t = np.linspace(0.0, scenario.duration, 11)
        off = 0.01 if model == "reduced" else dt  # the signal's range is 1, so NRMSE is the offset
        values = {s: t / scenario.duration + off for s in signals}
        stats = RunStats(1e-3, 10, 10, "rk4" if model == "reduced" else setting.integrator or "euler", dt)
        return SimResult(model, t, values, stats), {"states": 3}

    bench_ = Bench("truck_rig_60kmh_paper", (Setting(None, 2e-3), Setting(None, 4e-3)), reference=Setting(None, 1e-5))
    return replace(truck, simulate=simulate, bench=bench_)


def test_errors_are_against_the_converged_reference_and_the_reduced_model_has_its_own():
    calls = []
    machine = _fake_machine(calls)
    f = bench.measure(machine, replace(builtin()[machine.bench.scenario], duration=0.1), repeat=2)
    assert ("fullbody", Setting(None, 1e-5)) in calls and ("fullbody", Setting(None, 2e-5)) in calls
    assert f.reference == "MuJoCo euler 0.01 ms" and f.reference_error == pytest.approx(1e-5)
    errors = {p.label: p.error for p in f.points}
    assert errors["reduced bond graph rk4 1 ms"] == pytest.approx(0.01 - 1e-5)
    assert errors["MuJoCo euler 1 ms (default)"] == pytest.approx(1e-3 - 1e-5)
    assert errors["MuJoCo euler 4 ms"] == pytest.approx(4e-3 - 1e-5)
    assert f.converged
    # timed rounds after the first calls: reduced, default, each setting, and again
    timed = calls[4:-2]
    assert [m for m, _ in timed] == ["reduced", "fullbody", "fullbody", "fullbody"] * 2


def test_the_pareto_set_is_the_points_no_other_beats_on_cost_and_error():
    def point(label, cost, error):
        p = Point(label, "fullbody", "euler", 1e-3, False, 1.0, CallTiming(cost, (cost,), (cost,), (cost,)))
        p.error = error
        return p

    points = [point("cheap", 1.0, 0.1), point("good", 5.0, 0.001), point("worse", 6.0, 0.01), point("mid", 2.0, 0.01)]
    pareto(points)
    assert [p.label for p in points if p.pareto] == ["cheap", "good", "mid"]


def test_a_diverged_setting_is_a_row_with_its_reason_and_the_table_has_one_row_per_setting(tmp_path):
    machine = _fake_machine([], diverge={4e-3})
    f = bench.measure(machine, replace(builtin()[machine.bench.scenario], duration=0.1), repeat=1)
    table = rows([f])
    assert len(table) == 4 and set(table[0]) == set(COLUMNS)
    bad = [r for r in table if r["status"] == "diverged"]
    assert len(bad) == 1 and "unstable" in bad[0]["reason"] and bad[0]["ratio_vs_reduced"] == ""
    assert all(r["ratio_vs_reduced"] not in ("nan", "inf") for r in table)


def test_truck_bench_writes_the_frontier_table_and_picture(tmp_path, capsys):
    out_csv, out_png = tmp_path / "frontier.csv", tmp_path / "frontier.png"
    argv = ["bench", "--machine", "truck", "--repeat", "1", "--duration", "0.2", "--csv", str(out_csv)]
    assert main([*argv, "--plot", str(out_png)]) == 0
    out = capsys.readouterr().out
    assert "1 interleaved warm repeats" in out and "may be shared and noisy" in out
    assert re.search(r"errors against MuJoCo rk4 0\.1 ms .* \(converged\)", out)
    with open(out_csv, newline="") as fh:
        table = list(csv.DictReader(fh))
    machine = get("truck")
    # the reduced model at its own step and at every bench step, the default, every setting
    assert len(table) == 2 + len(machine.bench.reduced_steps) + len(machine.bench.settings)
    by_label = {r["label"]: r for r in table}
    reduced = by_label["reduced bond graph rk4 0.5 ms"]
    assert 0 < float(reduced["error"]) < 0.01 and reduced["default"] == "True"
    implicit = by_label["MuJoCo implicitfast 1 ms"]
    assert float(implicit["error"]) > 0.05  # implicitfast at 1 ms damps the stiff cab mounts
    assert float(by_label["MuJoCo rk4 0.25 ms"]["error"]) < 1e-6  # RK4 has converged: no false floor
    assert by_label["MuJoCo rk4 1 ms"]["status"] == "diverged"  # refused, not reported as a result
    assert out_png.stat().st_size > 10_000


@pytest.mark.parametrize("name", ["truck", "loader", "quarter_car"])
def test_driver_overhead_is_the_whole_call_and_its_loop_against_the_same_bare_steps(name):
    machine = get(name)
    scenario = replace(builtin()[machine.bench.scenario], duration=0.5)
    overhead = bench.driver_overhead(machine, scenario, repeat=2)
    steps = machine.simulate(scenario, "fullbody", None, None, poses=False)[0].stats.steps
    assert f" {steps} steps" in overhead.how  # the bare run takes the driver's own steps
    assert overhead.raw.repeats == overhead.driver.repeats == 2
    # the loop is part of the whole call: never a larger share of the same bare steps
    assert all(w >= lp for w, lp in zip(overhead.driver.wall_s, overhead.driver.inner_s, strict=True))
    assert overhead.whole.median >= overhead.loop.median > 0
    assert "driver overhead" in overhead.text()


def test_loader_bench_measures_the_reduced_model_against_the_converged_full_one(capsys):
    assert main(["bench", "--machine", "loader", "--repeat", "1", "--duration", "2", "--markdown"]) == 0
    out = capsys.readouterr().out
    assert "| reduced bond graph rk4" in out and "MuJoCo discrete 0.25 ms" in out
    row = r"^\| ((?:MuJoCo|reduced)[^|]*) \|.* \| ([\d.e+-]+)% \|"
    errors = {label: float(v) for label, v in re.findall(row, out, re.M)}
    assert len(errors) == 5  # extended and paper, the default and two more timesteps
    paper = next(v for k, v in errors.items() if "(paper)" in k)
    assert max(v for k, v in errors.items() if "(paper)" not in k) < 10.0 and paper > 10.0  # seed 000's price


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--setting", "leapfrog:0.5"], ["leapfrog", "rk4"]),
        (["--setting", "rk4:fast"], ["not a number"]),
        (["--setting", "rk4:-1"], ["> 0 ms"]),
        (["--repeat", "-2"], ["--repeat must be >= 1"]),
        (["--duration", "0"], ["--duration must be > 0"]),
    ],
)
def test_bad_bench_input_is_one_line(argv, words, capsys):
    assert main(["bench", "--machine", "truck", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and all(w in err for w in words), err


def test_run_times_whole_calls_with_repeats_and_reports_a_paired_ratio():
    scenario = replace(builtin()["truck_rig_60kmh_paper"], duration=0.1)
    outcome = run(scenario, repeat=2)
    sp = outcome.speed()
    assert sp["reduced"]["repeats"] == 2 and sp["fullbody"]["repeats"] == 2
    for name in ("reduced", "fullbody"):
        assert sp[name]["wall_min_s"] <= sp[name]["wall_time_s"] <= sp[name]["wall_max_s"]
        assert sp[name]["inner_loop_s"] <= sp[name]["wall_time_s"]  # the inner loop lies inside the whole call
    assert sp["ratio"]["speedup_min"] <= sp["ratio"]["speedup"] <= sp["ratio"]["speedup_max"]
    assert run(scenario, models=("reduced",), repeat=1).speed()["reduced"]["repeats"] == 1


def test_validate_puts_the_frontier_in_the_report(tmp_path, capsys):
    report = tmp_path / "r"
    assert main(["validate", "--machine", "quarter_car", "--frontier", "--no-logs", "--no-overlays",
                 "--report", str(report)]) == 0  # fmt: skip
    text = (report / "report.md").read_text()
    assert "## The speed/accuracy frontier" in text and (report / "plots" / "frontier.png").stat().st_size > 10_000
    section = text.split("## The speed/accuracy frontier", 1)[1].split("\n## ", 1)[0]
    assert section.count("| reduced bond graph rk4") == 3 and "MuJoCo rk4 0.5 ms (default)" in section
