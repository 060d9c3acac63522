"""The quarter-car's active suspension and step interfaces: ctrl 0 is the passive car bit for bit, step() gives
the batch path's samples (reduced to 1e-9 relative, full identical), a held force moves the static deflection by
F / k_s in both models, and both models agree under a random policy on the ``active_suspension`` task (the
conformance mixin and the reward range run for every task in test_suite.py)."""

import re

import numpy as np
import pytest

from bondbench.compare import suite
from bondbench.compare.quarter_car import runs
from bondbench.compare.registry import builtin
from bondbench.fullbody.quarter_car import FullQuarterCar
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import BondbenchError, ModelFileError
from bondbench.mjcf.files import compile_file
from bondbench.reduced.quarter_car import ReducedQuarterCar

SCENARIO = "quarter_car_bump_80kmh"  # excites wheel hop: the fastest dynamics
DURATION = 0.3  # s


def _flat(t: np.ndarray) -> dict[str, np.ndarray]:
    return {"road": np.zeros_like(t), "road_rate": np.zeros_like(t)}


def _stepped(stepper, n_samples: int) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    rows, poses = [], []
    for k in range(n_samples):
        rows.append(stepper.signals())
        poses.append(stepper.poses())
        if k < n_samples - 1:
            stepper.step(None, 1)
    return ({n: np.array([r[n] for r in rows]) for n in rows[0]},
            {b: np.array([p[b] for p in poses]) for b in poses[0]})  # fmt: skip


def _passive_scene(tmp_path):
    """The built-in scene with the actuator cut out of a copy of quarter_car.xml."""
    folder = model_path("quarter_car", "")
    text = (folder / "quarter_car.xml").read_text()
    text, cut = re.subn(r"\s*<actuator>.*?</actuator>", "", text, flags=re.S)
    assert cut == 1
    (tmp_path / "quarter_car.xml").write_text(text)
    (tmp_path / "scene.xml").write_text((folder / "scene.xml").read_text())
    return tmp_path / "scene.xml"


def test_ctrl_zero_is_the_passive_car_bit_for_bit(tmp_path):
    """Both models of the scene without the actuator give the built-in scene's samples exactly."""
    scenario = builtin()[SCENARIO]
    passive = _passive_scene(tmp_path)
    assert compile_file(passive).nu == 0 and runs.full_model().model.nu == 1
    for with_act, without in ((runs.reduced_model(), ReducedQuarterCar.from_mjcf(passive)),
                              (runs.full_model(), FullQuarterCar.from_mjcf(passive))):  # fmt: skip
        a = with_act.simulate(runs.inputs(scenario), DURATION, scenario.sample_rate)
        b = without.simulate(runs.inputs(scenario), DURATION, scenario.sample_rate)
        for name in a.signals:
            np.testing.assert_array_equal(a.signals[name], b.signals[name], err_msg=name)
        assert np.ptp(a.signals["body_heave"]) > 1e-3  # the bump moved it


@pytest.mark.parametrize("model", ["reduced", "fullbody"])
def test_step_matches_batch(model):
    scenario = builtin()[SCENARIO]
    sim = runs.reduced_model() if model == "reduced" else runs.full_model()
    batch = sim.simulate(runs.inputs(scenario), DURATION, scenario.sample_rate)
    stepper = runs.stepper(scenario, model, period=1.0 / scenario.sample_rate)
    signals, poses = _stepped(stepper, len(batch.t))
    assert set(signals) == set(batch.signals) and set(poses) == set(batch.poses)
    for name, values in batch.signals.items():
        if model == "fullbody":
            np.testing.assert_array_equal(signals[name], values, err_msg=name)
        else:
            np.testing.assert_allclose(signals[name], values, rtol=0, atol=1e-9 * np.abs(values).max(), err_msg=name)
    for body, values in batch.poses.items():
        np.testing.assert_allclose(poses[body], values, rtol=0, atol=0 if model == "fullbody" else 1e-12)


@pytest.mark.parametrize("model", ["reduced", "fullbody"])
def test_held_force_moves_the_static_deflection_by_f_over_k(model):
    """Independent check: at rest under a force F pushing body and wheel apart the body's weight still rests on
    the suspension, so the spring compresses F / k_s less, the body rises F / k_s and the tyre does not move."""
    scene = compile_file(model_path("quarter_car", "scene.xml"))
    k_s = float(scene.tendon_stiffness[scene.tendon("susp").id])
    weight = float(scene.body("body").mass[0] * -scene.opt.gravity[2])
    force = 1000.0  # N, half the actuator's range
    stepper = runs.road_stepper(_flat, model)
    assert stepper.time == 0.0
    stepper.step({"susp_act": force}, round(12.0 / stepper.period))  # body mode decays as exp(-1.56 t)
    s = stepper.signals()
    assert s["t"] == pytest.approx(12.0)
    assert s["susp_defl"] == pytest.approx(-force / k_s, rel=1e-5)
    assert s["body_heave"] == pytest.approx(force / k_s, rel=1e-5)
    assert abs(s["wheel_heave"]) < 1e-9 and abs(s["tyre_defl"]) < 1e-9
    assert s["susp_force"] == pytest.approx(weight, rel=1e-7)  # spring, damper and actuator together
    assert stepper.poses()["body"][2] - stepper.poses()["wheel"][2] == pytest.approx(0.4 + force / k_s, rel=1e-5)


@pytest.mark.parametrize("model", ["reduced", "fullbody"])
def test_range_reset_and_bad_input(model):
    """Out-of-range ctrl is clamped to the MJCF's ctrlrange (MuJoCo's rule, the reduced model follows it)."""
    low, high = runs.full_model().model.actuator_ctrlrange[0]
    stepper = runs.road_stepper(_flat, model)
    stepper.step({"susp_act": high}, 20)
    at_limit = stepper.signals()
    stepper.reset()
    assert stepper.time == 0.0 and stepper.signals()["body_heave"] == pytest.approx(0.0, abs=1e-12)
    stepper.step({"susp_act": 10 * high}, 20)
    assert stepper.signals() == at_limit
    stepper.reset()
    stepper.step({"susp_act": low}, 20)
    assert stepper.signals()["body_heave"] < 0.0 < at_limit["body_heave"]
    with pytest.raises(BondbenchError, match="no actuator"):
        stepper.step({"susp_act_rl": 1.0})
    with pytest.raises(BondbenchError, match="not finite"):
        stepper.step({"susp_act": float("nan")})


def test_models_agree_under_a_random_policy():
    """The same random actions on both models (the actuator's name, sign and gain read alike): every observation
    within 1e-4 of its range (measured 2.5e-6: the two RK4 integrations at 0.5 ms), rewards alike, no physics
    error."""
    envs = [suite.load("quarter_car", "active_suspension", m) for m in suite.MODELS]
    spec = envs[0].action_spec()
    actions = np.random.default_rng(0).uniform(spec.minimum, spec.maximum, (300, 1))
    runs_ = []
    for env in envs:
        env.reset()
        steps = [env.step(a) for a in actions]
        runs_.append(({k: np.array([s.observation[k] for s in steps]) for k in steps[0].observation},
                      np.array([s.reward for s in steps])))  # fmt: skip
    (red, red_reward), (full, full_reward) = runs_
    for name, values in full.items():
        assert np.abs(red[name] - values).max() < 1e-4 * np.ptp(values), name
    np.testing.assert_allclose(red_reward, full_reward, atol=1e-3)
    passive = suite.load("quarter_car", "active_suspension", "reduced")
    passive.reset()
    still = np.array([passive.step(np.zeros(1)).observation["susp_force"] for _ in actions])
    assert np.abs(full["susp_force"] - still).max() > 100.0  # the random forces act


def test_a_second_actuator_breaks_the_contract(tmp_path):
    folder = model_path("quarter_car", "")
    text = (folder / "quarter_car.xml").read_text()
    text = text.replace("</actuator>", '<motor name="extra" tendon="susp"/></actuator>')
    (tmp_path / "quarter_car.xml").write_text(text)
    (tmp_path / "scene.xml").write_text((folder / "scene.xml").read_text())
    for load in (ReducedQuarterCar.from_mjcf, FullQuarterCar.from_mjcf):
        with pytest.raises(ModelFileError, match="allows one, a motor on tendon 'susp'"):
            load(tmp_path / "scene.xml")


def test_skyhook_damping_earns_more_comfort_than_the_passive_car():
    """The reward rewards comfort: a skyhook force -c v_body (v from the heave's difference per period) lowers
    the sprung mass's acceleration on the class C road, so its mean reward beats ctrl 0 (measured at c = 3 kN s/m:
    0.434 against 0.406 over these 3 s, 0.384 against 0.345 over the 10 s episode)."""
    env = suite.load("quarter_car", "active_suspension", "reduced")

    def mean_reward(c: float) -> float:
        step = env.reset()
        before, action, rewards = step.observation["body_heave"], np.zeros(1), []
        for _ in range(3000):
            step = env.step(action)
            rewards.append(step.reward)
            heave = step.observation["body_heave"]
            action, before = np.array([-c * (heave - before) / env.task.period]), heave
        return float(np.mean(rewards))

    passive, skyhook = mean_reward(0.0), mean_reward(3000.0)
    assert skyhook > passive + 0.01, (skyhook, passive)
