"""The full loader's compiled stepping loop and recorder: the numbers of the former Python loop (kept here) bit for
bit (the attitude from the recorded matrices as the former result took it), over the payload's release and a
bump, streamed or not, with or without poses, at two sample rates; the observer sees every sample's state; a
divergence raises at its sample as before; the contact views follow MuJoCo's list; the kernel loads from the disk
cache in a new process."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from bondbench.compare.loader import runs
from bondbench.compare.registry import builtin
from bondbench.fullbody import capi
from bondbench.fullbody.engine import PhysicsError, check
from bondbench.fullbody.loader.model import FullLoader, _Recorder
from bondbench.mjcf.names import WHEELS
from bondbench.mjcf.results import RunStats
from bondbench.mjcf.timing import stream_parts


def _python_tyre_loads(loader: FullLoader, d: mujoco.MjData) -> np.ndarray:
    """The driver's tyre loads as they were in Python: mj_contactForce per contact, world z by np.vecdot."""
    n, loads, wheel_of = d.ncon, [0.0] * len(WHEELS), loader._geom_wheel
    con, force, f = d.contact, np.empty((n, 3)), np.zeros(6)
    for i in range(n):
        mujoco.mj_contactForce(loader.model, d, i, f)
        force[i] = f[:3]
    fz = np.vecdot(con.frame.reshape(n, 3, 3)[:, :, 2], force).tolist()
    for (first, second), z in zip(con.geom.tolist(), fz, strict=True):
        wheel = wheel_of[first] if wheel_of[first] >= 0 else wheel_of[second]
        if wheel >= 0:
            loads[wheel] += z if wheel_of[second] >= 0 else -z
    return np.array(loads)


def _python_sample(rec: _Recorder, d: mujoco.MjData) -> None:
    """The recorder's former Python sample."""
    i = rec.i
    rec.t[i] = d.time
    rec.q[i] = d.qpos[rec.qadr]
    rec.site_pos[i] = d.site_xpos[rec.sites]
    rec.com_z[i] = d.xipos[rec.rf, 2]
    rec.rot[i, 0] = d.xmat[rec.rf].reshape(3, 3)
    rec.rot[i, 1] = d.xmat[rec.ff].reshape(3, 3)
    rec.front_pos[i] = d.xpos[rec.ff]
    if rec.poses:
        rec.pose[i, :, :3] = d.xpos[rec.bodies]
        rec.pose[i, :, 3:] = d.xquat[rec.bodies]
    rec.loads[i] = _python_tyre_loads(rec.loader, d)
    rec.i += 1


def _former_euler(r: np.ndarray) -> np.ndarray:
    """The attitude as the former result took it, sample by sample: roll, pitch, yaw of one matrix."""
    return np.array([np.arctan2(r[2, 1], r[2, 2]), np.arcsin(np.clip(-r[2, 0], -1, 1)), np.arctan2(r[1, 0], r[0, 0])])


def _python_simulate(loader: FullLoader, inputs, duration: float, sample_rate: float, poses: bool):
    """The driver's former stepping loop in Python (streaming and the observer left out)."""
    m = loader.model
    per_sample = int(round(1.0 / sample_rate / m.opt.timestep))
    ctrl, release = loader.open_loop(inputs, duration)
    d = loader._settled_data()
    rec = _Recorder(loader, d, len(ctrl) // per_sample + 1, poses)
    _python_sample(rec, d)
    for k in range(len(ctrl)):
        if k == release:
            d.eq_active[loader._hold] = 0
        d.ctrl[:] = ctrl[k]
        mujoco.mj_step(m, d)
        if (k + 1) % per_sample == 0:
            check(m, d, loader.origin)
            _python_sample(rec, d)
    check(m, d, loader.origin)
    return rec, rec.result(RunStats(0.0, len(ctrl), len(ctrl), "", m.opt.timestep))


CASES = [("loader_raise_unload", 9.0, 100.0, False, True), ("loader_bump_loaded", 5.0, 100.0, True, False),
         ("loader_turn", 2.0, 40.0, True, True)]  # fmt: skip


@pytest.mark.parametrize(("name", "duration", "rate", "streamed", "poses"), CASES, ids=[c[0] for c in CASES])
def test_compiled_loop_equals_the_former_python_loop_bitwise(name, duration, rate, streamed, poses):
    scenario = replace(builtin()[name], duration=duration, sample_rate=rate)
    loader = runs.full_loader(None, runs.bumps(scenario), None)
    inputs = runs.inputs(scenario)
    rec, python = _python_simulate(loader, inputs, duration, rate, poses)
    parts = []
    compiled = loader.simulate(inputs, duration, rate, sink=parts.append if streamed else None, poses=poses)
    assert len(parts) == (len(stream_parts(len(python.t), rate)) if streamed else 0) and len(parts) != 1
    for name_, values in python.signals.items():
        np.testing.assert_array_equal(compiled.signals[name_], values, err_msg=name_)
        if streamed:
            np.testing.assert_array_equal(np.concatenate([p.signals[name_] for p in parts]), values, err_msg=name_)
    assert compiled.poses.keys() == python.poses.keys() and bool(python.poses) == poses
    for body, values in python.poses.items():
        np.testing.assert_array_equal(compiled.poses[body], values, err_msg=body)
    euler = np.stack([_former_euler(r) for r in rec.rot[:, 0]]) - loader._settle().euler
    for name_, values in zip(("roll", "pitch", "yaw"), (euler[:, 0], euler[:, 1], np.unwrap(euler[:, 2])), strict=True):
        np.testing.assert_array_equal(compiled.signals[name_], values, err_msg=name_)
    weight = float(loader.model.body_mass.sum() * -loader.model.opt.gravity[2])
    assert np.abs(rec.loads.sum(axis=1) - weight).max() < 0.5 * weight  # the tyres carry the machine
    _, release = loader.open_loop(inputs, duration)
    assert (release < len(loader.open_loop(inputs, duration)[0])) == (name == "loader_raise_unload")


def test_the_observer_sees_each_sample_after_the_first_at_its_time():
    loader = runs.full_loader(None, (), None)
    scenario = builtin()["loader_raise_unload"]
    seen = []

    def observer(m, d):
        seen.append((d.time, _python_tyre_loads(loader, d)))

    result = loader.simulate(runs.inputs(scenario), 0.5, 20.0, observer=observer)
    assert [t for t, _ in seen] == result.t[1:].tolist() and len(seen) == 10
    loads = np.stack([result.signals[f"tyre_load_{w}"][1:] for w in WHEELS], axis=1)
    assert np.array_equal(np.stack([v for _, v in seen]), loads) and loads.min() > 1e4  # N


def test_a_divergence_raises_at_the_sample_after_it_as_before():
    loader = FullLoader.from_mjcf()
    loader._settle()
    loader.model.jnt_stiffness[:] *= -1000.0  # springs that push away: the settled state blows up in a few steps
    inputs = runs.inputs(builtin()["loader_raise_unload"])
    with pytest.raises(PhysicsError, match=r"mjWARN_[A-Z]+ .* at t = 0.1 s") as python:
        _python_simulate(loader, inputs, 1.0, 10.0, False)
    parts = []
    with pytest.raises(PhysicsError) as compiled:
        loader.simulate(inputs, 1.0, 10.0, sink=parts.append)
    assert str(compiled.value) == str(python.value) and parts == []


def test_the_contact_views_follow_mujocos_list():
    loader = runs.full_loader(None, (), None)
    d = loader._settled_data()
    con = capi.contacts(d)
    for _ in range(40):
        mujoco.mj_step(loader.model, d)
        n = d.ncon
        assert con.ncon[0] == n > 0
        assert np.array_equal(con.frame[:n], d.contact.frame) and np.array_equal(con.geom[:n], d.contact.geom)
    with pytest.raises(capi.CApiError, match="has none"):
        capi.contacts(mujoco.MjData(loader.model))


def test_the_kernel_loads_from_the_disk_cache_in_a_new_process(kernel_cache):
    assert kernel_cache("loader", "loader_raise_unload", ("run", "sample")) == (2, 0)
