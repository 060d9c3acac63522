"""The loader's step interfaces against its batch path, levers sampled once per period.

Full model: identical samples and poses on a lift/unload and a turning scenario. Reduced model (both variants):
to 1e-9 relative everywhere (its stage-input pipeline is causal, reduced/loader/stepper.py): levers held through a
turn and over a bump, the speed and steering ramps of a turn, a lift ramp with the payload's release, and the work
cycle's lever ramps, release and bucket moves.
"""

from dataclasses import replace

import numpy as np
import pytest

from bondbench.compare.loader import runs
from bondbench.compare.registry import builtin
from bondbench.mjcf.errors import BondbenchError, SimulationError
from bondbench.mjcf.loader.names import INPUTS
from bondbench.reduced.loader.stepper import ReducedLoaderStepper

FLOOR = 1e-12  # nominal floor (SI units) for signals at round-off (roll on a straight path ~1e-17)


def _lift_unload():
    """loader_raise_unload shortened: the lift lever ramps up over 0.5 s, the payload goes at 1 s."""
    s = builtin()["loader_raise_unload"]
    return replace(s, duration=1.5, options=replace(s.options, unload_time=1.0))


def _turn():
    """loader_turn's first 2.5 s: the speed ramps up over 1 s, the steering over the next."""
    return replace(builtin()["loader_turn"], duration=2.5)


def _held_turn():
    """loader_turn with its final levers held from t = 0 (the operator's rate limit and the drives ramp them)."""
    s = builtin()["loader_turn"]
    o = s.options
    return replace(s, duration=2.0, options=replace(o, speed=(o.speed[-1],), steer=(o.steer[-1],)))


def _held_bump():
    """loader_bump_rear_left reversing at its 1 m/s from t = 0: the rear-left wheel meets the bump at ~2 s."""
    s = builtin()["loader_bump_rear_left"]
    return replace(s, duration=4.0, options=replace(s.options, speed=((0.0, s.options.speed[-1][1]),)))


def _levers(scenario, period: float) -> dict[str, np.ndarray]:
    """The scenario's levers sampled at the start of each period."""
    n = int(round(scenario.duration / period))
    return runs.inputs(scenario)(np.arange(n) * period)


def _stepped(stepper, levers: dict[str, np.ndarray]):
    rows, poses = [stepper.signals()], [stepper.poses()]
    for k in range(len(levers["steer"])):
        stepper.step({name: float(levers[name][k]) for name in INPUTS})
        rows.append(stepper.signals())
        poses.append(stepper.poses())
    return {n: np.array([r[n] for r in rows]) for n in rows[0]}, {n: np.array([p[n] for p in poses]) for n in poses[0]}


@pytest.mark.parametrize("scenario", [_lift_unload, _turn], ids=["lift_unload", "turn"])
def test_full_loader_step_is_the_batch_loop(scenario):
    s = scenario()
    full = runs.full_loader()
    period = 4 * full.model.opt.timestep
    levers = _levers(s, period)
    n = len(levers["steer"])

    def held(t):  # the batch run's inputs: each period's sample held over it
        k = np.minimum(np.floor(np.asarray(t) / period + 1e-9).astype(int), n - 1)
        return {name: levers[name][k] for name in INPUTS}

    batch = full.simulate(held, s.duration, 1.0 / period)
    signals, poses = _stepped(runs.stepper(s, "fullbody", period=period), levers)
    for name, values in batch.signals.items():
        np.testing.assert_array_equal(signals[name], values, err_msg=name)
    for name, values in batch.poses.items():
        np.testing.assert_array_equal(poses[name], values, err_msg=name)
    if scenario is _lift_unload:  # the payload went at 1 s in both: it is falling in the last sample
        assert signals["load_z"][-1] < signals["load_z"][0] - 0.1


def _work_cycle():
    """loader_work_cycle to 22 s: lever ramps of every kind (speed, lift, steering, tilt) and the payload's
    release."""
    return replace(builtin()["loader_work_cycle"], duration=22.0)


def _compare_reduced(scenario, variant: str, period: float) -> None:
    """Stepper vs batch on the same lever samples, each held over its period."""
    loader = runs.reduced_loader(None, runs.bumps(scenario), variant)
    levers = _levers(scenario, period)
    n = len(levers["steer"])

    def held(t):  # lever k on (k P, (k + 1) P], lever 0 at t = 0
        k = np.clip(np.ceil(np.asarray(t) / period - 1e-9).astype(int) - 1, 0, n - 1)
        return {name: levers[name][k] for name in INPUTS}

    batch = loader.simulate(held, scenario.duration, 1.0 / period)
    stepper = ReducedLoaderStepper(loader, period)
    signals, poses = _stepped(stepper, levers)
    assert stepper.time == pytest.approx(scenario.duration)
    # the first sample is the machine at rest before any lever (the batch's already reads lever 0)
    rows = slice(1, None)
    for name, values in batch.signals.items():
        scale = max(float(np.abs(values).max()), 1e-12)
        np.testing.assert_allclose(signals[name][rows], values[rows], rtol=0, atol=1e-9 * scale + FLOOR, err_msg=name)
    for name, values in batch.poses.items():
        scale = float(np.abs(values).max())
        np.testing.assert_allclose(poses[name][rows], values[rows], rtol=0, atol=1e-9 * scale, err_msg=name)


@pytest.mark.parametrize("variant", ["extended", "paper"])
@pytest.mark.parametrize("period", [0.01, 0.02])
def test_reduced_loader_step_matches_batch_turning(variant, period):
    _compare_reduced(_held_turn(), variant, period)


@pytest.mark.parametrize("variant", ["extended", "paper"])
def test_reduced_loader_step_matches_batch_over_a_bump(variant):
    _compare_reduced(_held_bump(), variant, 0.01)


@pytest.mark.parametrize("variant", ["extended", "paper"])
@pytest.mark.parametrize("scenario", [_lift_unload, _turn, _work_cycle], ids=["lift_unload", "turn", "work_cycle"])
def test_reduced_loader_step_matches_batch_with_lever_ramps_and_a_release(scenario, variant):
    """Lever ramps (speed, steering, lift, tilt) and the payload's release: the batch run's samples to 1e-9."""
    s, period = scenario(), 0.01 if scenario is not _work_cycle else 0.02
    levers = _levers(s, period)
    assert levers["unload"].max() == 1.0 or scenario is _turn
    assert np.ptp(levers["lift_lever"]) > 0.5 or np.ptp(levers["steer"]) > 0.1
    _compare_reduced(s, variant, period)


def test_reduced_signals_move_as_commanded():
    """The stepper's own kinematics: the articulation follows the held steering toward its request, the lift
    cylinder extends under the lever, and the speed lever moves the machine forward."""
    stepper = runs.stepper(_turn(), "reduced", period=0.01)
    rest = stepper.signals()
    stepper.step({"steer": 0.3, "speed": 1.0, "lift_lever": 1.0}, 100)
    now = stepper.signals()
    assert stepper.time == pytest.approx(1.0)
    assert 0.0 < now["artic"] <= 0.3
    assert now["lift_cyl_len"] > rest["lift_cyl_len"] + 0.1
    assert now["x"] > rest["x"] + 0.3
    assert now["yaw"] < 0.0 < now["yaw"] + now["artic"]  # articulating left swings the rear frame right


@pytest.mark.parametrize("model", ["reduced", "fullbody"])
def test_reset_repeats_and_bad_levers_are_refused(model):
    stepper = runs.stepper(_turn(), model)
    stepper.step({"speed": 1.0, "steer": 0.2}, 20)
    first = stepper.signals()
    stepper.reset()
    assert stepper.time == 0.0
    stepper.step({"speed": 1.0, "steer": 0.2}, 20)
    assert stepper.signals() == first
    with pytest.raises(BondbenchError, match="no lever"):
        stepper.step({"bucket": 1.0})
    with pytest.raises(BondbenchError, match="not finite"):
        stepper.step({"speed": float("nan")})


def _random_levers(n: int, seed: int) -> list[dict[str, float] | None]:
    """n periods of levers: a new random set on about a third of them, held (None) on the rest."""
    rng = np.random.default_rng(seed)
    out: list[dict[str, float] | None] = []
    for k in range(n):
        if rng.random() < 0.3:
            out.append({"steer": rng.uniform(-0.4, 0.4), "speed": rng.uniform(-1.0, 2.0),
                        "lift_lever": rng.uniform(-1, 1), "tilt_lever": rng.uniform(-1, 1),
                        "unload": float(k > 0.8 * n)})  # fmt: skip
        else:
            out.append(None)
    return out


@pytest.mark.parametrize("variant", ["extended", "paper"])
def test_reduced_stepper_reads_the_same_however_often_asked(variant):
    """The signals of a stretch's periods, computed for all of them at once, are bit for bit those of one period
    alone (the poses' path computes them so), and reading them, or not, changes nothing of the run."""
    loader = runs.reduced_loader(None, runs.bumps(_held_bump(), None), variant)
    levers = _random_levers(300, 7)
    every, alone, sparse = (ReducedLoaderStepper(loader, 0.01) for _ in range(3))
    for k, action in enumerate(levers):
        for stepper in (every, alone, sparse):
            stepper.step(action)
        now = every.signals()
        alone.poses()  # the present period's signals and poses from its own row
        assert alone.signals() == now
        if k % 37 == 0:
            assert sparse.signals() == now
    assert every.time == pytest.approx(3.0)
    assert now["x"] != 0.0 and now["lift_cyl_len"] != every.loader.params.linkage.lift_length0


@pytest.mark.parametrize("model", ["reduced", "fullbody"])
def test_prepare_makes_the_next_step_ready_and_changes_nothing(model, monkeypatch):
    """``prepare(action)`` (what ``bondbench drive`` calls in a tick's slack) does the next step's new stretch or
    plan at once, so that the step itself does none; the run is bit for bit the one without it."""
    levers = _random_levers(120, 3)
    plain, ready = runs.stepper(_held_bump(), model), runs.stepper(_held_bump(), model)
    rebuild = "_run" if model == "reduced" else "_replan"
    made = {"n": 0}
    original = getattr(type(ready), rebuild)

    def counted(self, *args):
        made["n"] += 1
        return original(self, *args)

    monkeypatch.setattr(type(ready), rebuild, counted)
    for action in levers:
        plain.step(action)
        ready.prepare(action)
        before = made["n"]
        ready.step(action)
        assert made["n"] == before  # the step found its stretch (plan) ready
        assert ready.signals() == plain.signals()
    assert made["n"] > sum(a is not None for a in levers) // 2 and ready.time == pytest.approx(plain.time)
    np.testing.assert_array_equal(ready.poses()["rear_frame"], plain.poses()["rear_frame"])


def test_reduced_stepper_raises_a_non_finite_state_when_its_period_is_taken(monkeypatch):
    """A stretch is integrated ahead of the periods taken: a state that becomes non-finite in a later period is
    raised when that period is stepped, with its time, and the periods before it read as usual."""
    loader = runs.reduced_loader(None, (), "paper")
    stepper = ReducedLoaderStepper(loader, 0.01)  # one RK4 step a period
    advance = loader.system.advance

    def poisoned(x, rows, dt, nsteps, every, t0):
        if nsteps >= 4:  # the stretch of periods 3..6 (held levers double it: 1, 2, 4): poison period 5's midpoint
            rows = rows.copy()
            rows[2 * 2 + 1, :] = np.nan
        return advance(x, rows, dt, nsteps, every, t0)

    monkeypatch.setattr(loader.system, "advance", poisoned)
    stepper.step({"speed": 1.0}, 5)
    assert stepper.time == pytest.approx(0.05)
    assert np.isfinite(list(stepper.signals().values())).all()
    with pytest.raises(SimulationError, match=r"became nan at t = 0\.06 s"):
        stepper.step(None)
    assert stepper.time == pytest.approx(0.05)


def test_system_advance_is_the_batch_loop():
    """System.advance from a state on given stage rows gives simulate's samples bit for bit."""
    loader = runs.reduced_loader(None, (), "paper")
    system, dt = loader.system, 0.01
    home = dict(zip(system.inputs, loader.u_home, strict=True))
    push = {f"road_rate_{w}": 0.05 for w in ("fl", "rr")}  # two wheels driven up: the state moves

    def inputs(t):
        return {name: np.full(len(t), push.get(name, value)) for name, value in home.items()}

    batch = system.simulate(loader.x_eq, inputs, 0.2, dt, 50.0)
    rows = system.sample_inputs(inputs, np.arange(41) * (0.5 * dt))
    x = loader.x_eq.copy()
    xs, ys, error = system.advance(x, rows, dt, 20, 2)
    assert error is None
    np.testing.assert_array_equal(xs, batch.x)
    np.testing.assert_array_equal(ys, batch.y)
    np.testing.assert_array_equal(x, batch.x[-1])
    assert np.abs(batch.x[-1] - loader.x_eq).max() > 1e-6
