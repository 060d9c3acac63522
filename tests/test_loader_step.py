"""The loader's step interfaces against its batch path, levers sampled once per period.

Full model: identical samples and poses on a lift/unload and a turning scenario. Reduced model (both variants):
to 1e-9 relative where the batch run does not look ahead of the present lever (reduced/loader/stepper.py):
levers held through a turn and over a bump, and a lift/unload scenario with the linkage solved on every stage (the batch
interpolates between every LINKAGE_EVERY-th stage of the whole run, which no stepper can know in advance); for
the extended variant up to the release (its centre-of-mass rate at the stage before a release takes the linkage's
jump at the release from the next period's lever).
"""

from dataclasses import replace

import numpy as np
import pytest

from bondbench.compare.loader import runs
from bondbench.compare.registry import builtin
from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.loader.names import INPUTS
from bondbench.reduced.loader import model as reduced_model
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


def _compare_reduced(scenario, variant: str, period: float, until: float | None = None) -> None:
    """Stepper vs batch up to ``until`` s (None: the end), the batch run a few periods longer (its central
    differences are one-sided at its end)."""
    loader = runs.reduced_loader(None, runs.bumps(scenario), variant)
    longer = replace(scenario, duration=scenario.duration + 4 * period)
    levers = _levers(longer, period)
    n = len(levers["steer"])

    def held(t):  # lever k on (k P, (k + 1) P], lever 0 at t = 0
        k = np.clip(np.ceil(np.asarray(t) / period - 1e-9).astype(int) - 1, 0, n - 1)
        return {name: levers[name][k] for name in INPUTS}

    batch = loader.simulate(held, longer.duration, 1.0 / period)
    keep = int(round(scenario.duration / period))
    stepper = ReducedLoaderStepper(loader, period)
    signals, poses = _stepped(stepper, {k: v[:keep] for k, v in levers.items()})
    assert stepper.time == pytest.approx(scenario.duration)
    last = keep if until is None else int(round(until / period))
    # the first sample is the machine at rest before any lever (the batch's already sees lever 0's rates)
    rows = slice(1, last + 1)
    for name, values in batch.signals.items():
        scale = max(float(np.abs(values[: keep + 1]).max()), 1e-12)
        np.testing.assert_allclose(signals[name][rows], values[rows], rtol=0, atol=1e-9 * scale + FLOOR, err_msg=name)
    for name, values in batch.poses.items():
        scale = float(np.abs(values[: keep + 1]).max())
        np.testing.assert_allclose(poses[name][rows], values[rows], rtol=0, atol=1e-9 * scale, err_msg=name)


@pytest.mark.parametrize("variant", ["extended", "paper"])
@pytest.mark.parametrize("period", [0.01, 0.02])
def test_reduced_loader_step_matches_batch_turning(variant, period):
    _compare_reduced(_held_turn(), variant, period)


@pytest.mark.parametrize("variant", ["extended", "paper"])
def test_reduced_loader_step_matches_batch_over_a_bump(variant):
    _compare_reduced(_held_bump(), variant, 0.01)


@pytest.mark.parametrize("variant", ["extended", "paper"])
def test_reduced_loader_step_matches_batch_lift_unload(variant, monkeypatch):
    monkeypatch.setattr(reduced_model, "LINKAGE_EVERY", 1)
    scenario = _lift_unload()
    until = None if variant == "paper" else scenario.options.unload_time - 0.01  # the last sample before it
    _compare_reduced(scenario, variant, 0.01, until)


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
