"""The full truck's compiled stepping loop: the numbers of the Python chunk loop bit for bit (the sweeps' rollout on
one thread steps every chunk start in Python), for each integrator and control mode, streamed or not; its kernel
loads from the disk cache in a new process; a MuJoCo library it was not written for is refused in one line."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from bondbench.compare.registry import builtin
from bondbench.compare.truck import runs
from bondbench.fullbody import capi
from bondbench.fullbody.truck.control import RearControl
from bondbench.fullbody.truck.loop import law
from bondbench.fullbody.truck.model import FullTruck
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


def test_the_kernel_loads_from_the_disk_cache_in_a_new_process():
    scenario = replace(builtin()["truck_rig_60kmh_paper"], duration=0.05)
    runs.simulate(scenario, "fullbody", None, None, poses=False)  # compiles (and caches) it here if not yet
    code = ("from dataclasses import replace\nfrom bondbench.compare.registry import builtin\n"
            "from bondbench.compare.truck import runs\nfrom bondbench.fullbody.truck import loop\n"
            "s = replace(builtin()['truck_rig_60kmh_paper'], duration=0.05)\n"
            "runs.simulate(s, 'fullbody', None, None, poses=False)\n"
            "print(sum(loop.run.stats.cache_hits.values()), sum(loop.run.stats.cache_misses.values()))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["1", "0"]


def test_a_mujoco_library_of_another_version_is_refused_in_one_line(monkeypatch):
    monkeypatch.setattr(capi.mujoco, "mj_version", lambda: 3003000)
    with pytest.raises(capi.CApiError) as err:
        capi._library()
    assert "\n" not in str(err.value) and "bindings 3003000" in str(err.value)
