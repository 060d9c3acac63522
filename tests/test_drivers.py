"""The MuJoCo drivers' short cuts give the numbers of the long way, bit for bit: a sample step split around its
own forward is one mj_step, the truck's in-loop site accelerations are the replayed ones, the loader's tyre loads
are the per-contact sums, and the bare run behind bench's overhead figure takes the driver's very steps."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from bondbench.compare.loader import runs as loader_runs
from bondbench.compare.machine import Setting
from bondbench.compare.quarter_car import runs as qc_runs
from bondbench.compare.registry import builtin
from bondbench.compare.truck import runs as truck_runs
from bondbench.fullbody import rollout
from bondbench.fullbody.capi import address
from bondbench.fullbody.loader.build import tyre_geom
from bondbench.fullbody.quarter_car.loop import step_begin, step_finish
from bondbench.fullbody.truck.control import RearControl
from bondbench.fullbody.truck.model import _Record
from bondbench.mjcf.names import WHEELS


@pytest.mark.parametrize("integrator", ["euler", "implicit", "implicitfast", "rk4"])
def test_a_step_begun_and_finished_is_one_mj_step(integrator):
    car = qc_runs.full_model(None, None)
    model = car.model if integrator == "rk4" else qc_runs.full_model(Setting(integrator), None).model
    one, two = mujoco.MjData(model), mujoco.MjData(model)
    for d in (one, two):
        d.qpos[:] = car.qpos_eq
        d.qvel[car.layout.qpos["wheel"]] = 0.3  # a moving wheel, so the step does something
    rk4 = integrator == "rk4"
    for _ in range(20):
        mujoco.mj_step(model, one)
        step_begin(address(model), address(two), rk4)
        step_finish(address(model), address(two), rk4)
    assert one.time == two.time > 0
    assert np.array_equal(one.qpos, two.qpos) and np.array_equal(one.qvel, two.qvel)
    assert np.array_equal(one.qacc, two.qacc) and not np.allclose(one.qpos, car.qpos_eq)


@pytest.mark.parametrize("setting", [None, Setting("rk4", 2.5e-4)], ids=["euler", "rk4"])
def test_truck_site_accelerations_taken_in_the_loop_are_the_replayed_ones(setting):
    scenario = replace(builtin()["truck_rig_60kmh_pid"], duration=0.4)
    truck = truck_runs.full_truck("vertical", setting, None)
    o = scenario.options
    scene, plan, drive, _ = truck._prepare(truck_runs.inputs(scenario), scenario.duration, o.control,
                                           scenario.sample_rate, None)  # fmt: skip
    record = _Record(scene.model, plan.n_out + 1)
    truck._run(scene, plan, drive, RearControl(truck.gains, o.control), record)
    assert record.point_taken.all()
    in_loop = record.point.copy()
    record.point_taken[:] = False  # as a record filled elsewhere: every sample replayed from qpos, qvel, qacc
    signals = truck._signals(scene, record, {w: np.zeros(plan.n_out + 1) for w in WHEELS})
    assert np.array_equal(record.point, in_loop)
    point = next(iter(scene.layout.point))
    assert np.array_equal(signals[f"{point}_z_acc"], in_loop[:, 0, 2]) and np.abs(in_loop).max() > 0.1  # bump


def test_loader_tyre_loads_are_the_per_contact_sums():
    scenario = replace(builtin()["loader_bump_loaded"], duration=4.0)
    loader = loader_runs.full_loader(None, loader_runs.bumps(scenario), None)
    model = loader.model
    tyres = {model.geom(tyre_geom(w)).id: i for i, w in enumerate(WHEELS)}
    seen = []

    def observer(m, d):
        expected, f = np.zeros(len(WHEELS)), np.zeros(6)
        for i in range(d.ncon):  # MuJoCo's contact force, turned into the world frame, contact by contact
            c = d.contact[i]
            wheel = tyres.get(c.geom[0], tyres.get(c.geom[1]))
            if wheel is not None:
                mujoco.mj_contactForce(m, d, i, f)
                fz = c.frame.reshape(3, 3).T[2] @ f[:3]
                expected[wheel] += fz if c.geom[1] in tyres else -fz
        seen.append((expected, loader._tyre_loads(d)))

    loader.simulate(loader_runs.inputs(scenario), scenario.duration, scenario.sample_rate, observer=observer)
    assert all(np.array_equal(a, b) for a, b in seen)
    weight = float(model.body_mass.sum() * -model.opt.gravity[2])
    assert all(abs(a.sum() - weight) < 0.5 * weight for a, _ in seen)  # the tyres carry the machine


def test_the_loaders_bare_run_takes_the_drivers_very_steps():
    scenario = builtin()["loader_raise_unload"]  # the payload is released on the way
    loader = loader_runs.full_loader(None, (), None)
    inputs = loader_runs.inputs(scenario)
    states = []
    loader.simulate(inputs, scenario.duration, scenario.sample_rate,
                    observer=lambda m, d: states.append(np.concatenate([[d.time], d.qpos, d.qvel])))  # fmt: skip
    bare = loader.bare_run(inputs, scenario.duration)
    _, release = loader.open_loop(inputs, scenario.duration)
    assert 0 < release < bare.nstep
    out = rollout.run([bare.model], bare.state0[None], bare.control[None], bare.control_spec, threads=1)
    nq, nv = bare.model.nq, bare.model.nv
    final = out.state[0, -1]
    assert np.array_equal(final[: 1 + nq + nv], states[-1])
    assert bare() > 0
