"""The full truck's compiled stepping loop: the numbers of the Python chunk loops bit for bit (the sweeps' rollout
on one thread, which steps every chunk start in Python, and the driver's own former loop, kept here), for each
integrator, control mode and rig (the drive-over's tyre contacts included), streamed or not; its kernel loads from
the disk cache in a new process; a MuJoCo library it was not written for is refused in one line."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from bondbench.compare.registry import builtin
from bondbench.compare.truck import runs
from bondbench.fullbody import capi
from bondbench.fullbody.truck.control import RearControl
from bondbench.fullbody.truck.loop import law
from bondbench.fullbody.truck.model import FullTruck, _Record, _site_accelerations
from bondbench.fullbody.truck.rollout import simulate_many
from bondbench.mjcf.truck.control import Gains

CASES = [("paper", None, None), ("pid", "rk4", 5e-4), ("p", "implicitfast", 5e-4), ("passive", "euler", 2.5e-4)]


@pytest.mark.parametrize(("control", "integrator", "timestep"), CASES, ids=[c[0] for c in CASES])
def test_compiled_loop_equals_the_python_chunk_loop_bitwise(control, integrator, timestep):
    scenario = replace(builtin()["truck_rig_short_bump_60_paper"], duration=0.3)
    truck = FullTruck.from_mjcf(integrator=integrator, timestep=timestep)
    road = runs.inputs(scenario)
    parts = []
    compiled = truck.simulate(road, scenario.duration, control, scenario.sample_rate, sink=parts.append, poses=False)
    (python,) = simulate_many([truck], [road], scenario.duration, control, scenario.sample_rate, threads=1)
    assert not isinstance(python, Exception) and len(parts) == 1
    for name, values in python.signals.items():
        np.testing.assert_array_equal(compiled.signals[name], values, err_msg=name)
        np.testing.assert_array_equal(parts[0].signals[name], values, err_msg=name)
    assert np.abs(compiled.signals["base_heave"]).max() > 1e-3  # the bump moved the truck (m)


def _python_loop(scene, plan, drive, ctrl: RearControl, record: _Record) -> None:
    """The driver's stepping loop as it was in Python before it was compiled (streaming and checks left out)."""
    model, layout = scene.model, scene.layout
    data = mujoco.MjData(model)
    data.qpos[:] = scene.qpos_eq
    data.time = plan.t_chunk[0]
    rk4 = model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    sites = list(layout.point.values())
    for k in range(plan.n_chunks + 1):
        data.qpos[layout.road_qpos] = drive.q[k]
        data.qvel[layout.road_dof] = drive.v[k]
        if k < plan.n_chunks:
            data.qfrc_applied[layout.road_dof] = drive.f[k]
        j = k - plan.n_pre
        sample = j >= 0 and j % plan.out_every == 0
        act = j >= 0 and plan.ctrl_every and j % plan.ctrl_every == 0
        if not (sample or act):
            mujoco.mj_step(model, data, plan.chunk)
            continue
        split = k < plan.n_chunks and not rk4
        mujoco.mj_step1(model, data) if split else mujoco.mj_forward(model, data)
        if act:
            for w in ctrl.loops:
                eq = scene.length_eq[layout.susp[w]]
                data.ctrl[layout.actuator[w]] = ctrl.force(w, eq - data.ten_length[layout.susp[w]])
        i = j // plan.out_every
        if sample:
            record.take(data, i)
            if not split:
                _site_accelerations(model, data, sites, record.point[i])
        if split:
            mujoco.mj_step2(model, data)
            if sample:
                record.constraint[i] = data.qfrc_constraint
                record.qacc[i] = data.qacc
                moved = data.qvel.copy()
                data.qvel[:] = record.qvel[i]
                _site_accelerations(model, data, sites, record.point[i])
                data.qvel[:] = moved
            if plan.chunk > 1:
                mujoco.mj_step(model, data, plan.chunk - 1)
        elif k < plan.n_chunks:
            mujoco.mj_step(model, data, plan.chunk)


FORMER = [("drive", "truck_drive_60kmh_passive", None), ("drive", "truck_drive_20kmh_passive", "rk4"),
          ("vertical", "truck_rig_40kmh_pid", "rk4")]  # fmt: skip


@pytest.mark.parametrize(("rig", "name", "integrator"), FORMER)
def test_compiled_loop_equals_the_former_python_loop_bitwise(rig, name, integrator):
    scenario = replace(builtin()[name], duration=0.3)
    truck = FullTruck.from_mjcf(rig=rig, integrator=integrator, timestep=5e-4 if integrator else None)
    o = scenario.options
    bump = {"height": o.bump_height, "length": o.bump_length, "speed": o.speed} if rig == "drive" else None
    scene, plan, drive, _ = truck._prepare(runs.inputs(scenario), scenario.duration, o.control, scenario.sample_rate,
                                           bump)  # fmt: skip
    compiled, python = _Record(scene.model, plan.n_out + 1), _Record(scene.model, plan.n_out + 1)
    truck._run(scene, plan, drive, RearControl(truck.gains, o.control), compiled)
    _python_loop(scene, plan, drive, RearControl(truck.gains, o.control), python)
    for field, values in vars(python).items():
        if field != "point_taken":
            np.testing.assert_array_equal(getattr(compiled, field), values, err_msg=field)
    assert compiled.point_taken.all() and np.ptp(compiled.qpos[:, scene.layout.body_qpos["base_heave"]]) > 1e-3


def test_the_law_is_the_contracts_pid_with_its_first_derivative_zero():
    gains = Gains(ts=1e-3, p_kp=1e4, pid_kp=2e4, pid_ki=3e5, pid_kd=50.0)
    pid = RearControl(gains, "paper")  # rl: PID, rr: P
    assert pid.force("rr", 0.01) == pytest.approx(1e4 * 0.01)  # compression pushed back: f = -u = kp y
    first = pid.force("rl", 0.01)
    assert first == pytest.approx(2e4 * 0.01 + 3e5 * 0.01 * 1e-3)  # D_0 = 0 (e_{-1} = e_0)
    second = pid.force("rl", 0.02)
    assert second == pytest.approx(2e4 * 0.02 + 3e5 * 0.03 * 1e-3 + 50.0 * 0.01 / 1e-3)
    state = [0.0, 0.0, 0.0]
    assert law(False, 7.0, 1.0, 1.0, 1e-3, 0.5, state) == 3.5 and state == [0.0, 0.0, 0.0]  # P keeps no state


def test_the_kernel_loads_from_the_disk_cache_in_a_new_process(kernel_cache):
    assert kernel_cache("truck", "truck_rig_60kmh_paper", ("run",)) == (1, 0)


def test_a_mujoco_library_of_another_version_is_refused_in_one_line(monkeypatch):
    monkeypatch.setattr(capi.mujoco, "mj_version", lambda: 3003000)
    with pytest.raises(capi.CApiError) as err:
        capi._library()
    assert "\n" not in str(err.value) and "bindings 3003000" in str(err.value)
