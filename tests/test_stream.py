"""The streaming sink (interface B): every model hands its result to ``sink`` in consecutive parts; a full model
as it goes, each part under STREAM_SECONDS of samples; the parts joined are the returned result, bit for bit the
result of the same call without a sink."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from bondbench.compare.machine import Setting
from bondbench.compare.registry import builtin, get
from bondbench.mjcf.results import SimResult
from bondbench.mjcf.timing import STREAM_SECONDS, stream_parts

CASES = [
    ("truck_rig_60kmh_pid", "fullbody", None),  # controllers: split stepping, three steps a sample
    ("truck_rig_60kmh_pid", "fullbody", Setting("rk4")),  # RK4: a forward per sample
    ("truck_drive_60kmh_passive", "fullbody", None),  # a lead-in before t = 0, contacts
    ("truck_rig_60kmh_pid", "reduced", None),
    ("loader_raise_unload", "fullbody", None),  # the payload released mid-run
    ("loader_turn", "fullbody", None),  # 50 Hz samples, a heading that turns far
    ("loader_bump_rear_left", "reduced", None),
    ("quarter_car_bump_30kmh", "fullbody", None),
    ("quarter_car_bump_30kmh", "reduced", None),
]


def same(a: SimResult, b: SimResult) -> None:
    assert a.model == b.model
    assert np.array_equal(a.t, b.t)
    assert list(a.signals) == list(b.signals) and list(a.poses) == list(b.poses)
    for key in a.signals:
        assert np.array_equal(a.signals[key], b.signals[key]), key
    for key in a.poses:
        assert np.array_equal(a.poses[key], b.poses[key]), key


@pytest.mark.parametrize(("name", "model", "setting"), CASES, ids=lambda v: getattr(v, "integrator", v))
def test_parts_join_to_the_result_of_a_call_without_sink(name, model, setting):
    scenario = builtin()[name]
    if scenario.machine == "loader":
        scenario = replace(scenario, duration=min(scenario.duration, 7.0))
    machine = get(scenario.machine)
    plain, _ = machine.simulate(scenario, model, None, setting)
    parts: list[SimResult] = []
    streamed, _ = machine.simulate(scenario, model, None, setting, sink=parts.append)
    same(streamed, plain)
    same(SimResult.joined(parts, streamed.stats), streamed)
    if model == "reduced":
        assert len(parts) == 1
        return
    n = len(plain.t)
    assert [len(p.t) for p in parts] == [stop - start for start, stop in stream_parts(n, scenario.sample_rate)]
    assert len(parts) == int(np.ceil(n / (scenario.sample_rate * STREAM_SECONDS))) > 1
    assert all(p.t[-1] - p.t[0] < STREAM_SECONDS for p in parts)
    walls = [p.stats.wall_time_s for p in parts]
    assert walls == sorted(walls) and all(p.stats.steps == streamed.stats.steps for p in parts)


def test_stream_parts_cover_every_sample_once():
    assert stream_parts(1501, 500.0) == [(0, 500), (500, 1000), (1000, 1500), (1500, 1501)]
    assert stream_parts(3, 0.5) == [(0, 1), (1, 2), (2, 3)]  # a sample period longer than a part: one each
    assert stream_parts(1, 100.0) == [(0, 1)]


@pytest.mark.parametrize(
    ("name", "model"),
    [
        (n, m)
        for n in ("truck_rig_60kmh_pid", "loader_raise_unload", "quarter_car_bump_30kmh")
        for m in ("fullbody", "reduced")
    ],  # fmt: skip
)
def test_a_run_without_poses_has_the_same_signals(name, model):
    scenario = builtin()[name]
    if scenario.machine == "loader":
        scenario = replace(scenario, duration=3.0)
    machine = get(scenario.machine)
    with_poses, _ = machine.simulate(scenario, model, None, None)
    parts: list[SimResult] = []
    bare, _ = machine.simulate(scenario, model, None, None, sink=parts.append, poses=False)
    assert with_poses.poses and not bare.poses and not any(p.poses for p in parts)
    assert all(np.array_equal(with_poses.signals[k], bare.signals[k]) for k in with_poses.signals)
