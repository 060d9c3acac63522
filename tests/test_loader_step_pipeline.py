"""The extended loader's compiled stage-input pipeline and signals (reduced/loader/pipeline.py) against the numpy
pipeline (the model's own ``_stage_inputs`` and ``_signals``, which the bump path still runs), kept here as the
independent reference: the same input rows, grid values, signals and poses to 1e-12 of each one's scale, on whole
runs and on stretches that start where a step interface's would (after the payload's release, at the
articulation limit, in lever ramps)."""

from dataclasses import replace

import numpy as np
import pytest

from bondbench.compare.loader import runs
from bondbench.compare.registry import builtin
from bondbench.mjcf.loader.names import INPUTS
from bondbench.mjcf.names import evaluate_inputs
from bondbench.reduced.loader.model import ReducedLoader
from bondbench.reduced.loader.stepper import ReducedLoaderStepper

TIGHT = 1e-12  # relative to each array's scale: the two pipelines differ at most by their libraries' round-off


def _close(a, b, what: str) -> None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, what
    scale = max(float(np.nanmax(np.abs(b))) if b.size else 0.0, 1e-300)
    np.testing.assert_allclose(a, b, rtol=0, atol=TIGHT * scale, err_msg=what)
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b), err_msg=what)


@pytest.fixture(scope="module")
def loader():
    model = runs.reduced_loader(None, (), "extended")
    assert not len(model.profiles.x)  # flat ground: the compiled path
    return model


def _levers(name: str, duration: float | None = None, dt: float = 0.01) -> tuple[dict, float]:
    """A scenario's levers on the stage grid of RK4 steps ``dt`` (s) and the stage step (s)."""
    s = builtin()[name]
    n = 2 * int(round((duration or s.duration) / dt)) + 1
    return evaluate_inputs(runs.inputs(s), np.arange(n) * (0.5 * dt), INPUTS, "test"), 0.5 * dt


def _both(loader, u: dict, h: float, start: dict | None = None) -> tuple:
    """(rows, grid) of the compiled and of the numpy pipeline on the same levers and start."""
    compiled, numpy = ({"start": start} if start else {}), ({"start": start} if start else {})
    return (loader._stage_rows(u, h, compiled), compiled), (ReducedLoader._stage_rows(loader, u, h, numpy), numpy)


def _same_grids(fast: dict, slow: dict) -> None:
    for k in ("artic", "lift_length", "tilt_length", "request"):
        _close(getattr(fast["cmd"], k), getattr(slow["cmd"], k), f"cmd.{k}")
    np.testing.assert_array_equal(fast["cmd"].held, slow["cmd"].held)
    for j in range(2):
        _close(fast["cmd"].extension[j], slow["cmd"].extension[j], "extension")
        _close(fast["cmd"].followed[j], slow["cmd"].followed[j], "followed")
    for k in ("link", "lift", "tilt", "speed", "turning", "artic_rate", "speed_rate", "com", "jump"):
        _close(fast[k], slow[k], k)
    for k in ("x", "y", "yaw"):
        _close(getattr(fast["track"], k), getattr(slow["track"], k), f"track.{k}")
    for w, (x, y) in slow["track"].wheels.items():
        _close(fast["track"].wheels[w][0], x, f"wheel {w} x")
        _close(fast["track"].wheels[w][1], y, f"wheel {w} y")
    assert ("release_jump" in fast) == ("release_jump" in slow)
    if "release_jump" in slow:
        _close(fast["release_jump"], slow["release_jump"], "release_jump")


def _same_rows(loader, fast: np.ndarray, slow: np.ndarray) -> None:
    assert fast.shape == slow.shape
    for j, name in enumerate(loader.system.inputs):
        _close(fast[:, j], slow[:, j], name)


@pytest.mark.parametrize(
    "name",
    ["loader_work_cycle", "loader_turn", "loader_raise_unload", "loader_artic_40_slow_loaded", "loader_steer_rolling"],
)
def test_compiled_pipeline_is_the_numpy_one_on_whole_runs(loader, name):
    """Whole runs: lever ramps of every kind, the payload's release, the articulation at its 40 degree limit."""
    u, h = _levers(name)
    (fast, fg), (slow, sg) = _both(loader, u, h)
    _same_rows(loader, fast, slow)
    _same_grids(fg, sg)
    assert np.all(np.isfinite(fast))
    if name == "loader_raise_unload":  # the release happens on the run: its jump is found and taken out
        assert not fg["cmd"].held.all() and np.abs(fg["release_jump"]).max() > 1e-3
    if name == "loader_artic_40_slow_loaded":  # steered to near the joint's limit
        assert fg["cmd"].artic.max() > 0.95 * loader.params.operator.artic_limit


def test_compiled_pipeline_at_the_articulation_limit(loader):
    """Steering asked beyond the articulation's limit, both ways, while lifting: the request stops at the limit."""
    u, h = _levers("loader_steer_rolling")
    limit = loader.params.operator.artic_limit
    u = {
        **u,
        "steer": 3.0 * u["steer"] / max(np.abs(u["steer"]).max(), 1e-9) * limit,
        "lift_lever": np.ones_like(u["steer"]),
    }
    (fast, fg), (slow, sg) = _both(loader, u, h)
    assert fg["cmd"].request.max() == limit and fg["cmd"].request.min() == -limit
    _same_rows(loader, fast, slow)
    _same_grids(fg, sg)


def test_compiled_signals_are_the_numpy_ones(loader):
    """The signals and poses of a whole run (payload released, implement moving, turning) from each pipeline's
    grid with the same states and outputs."""
    u, h = _levers("loader_work_cycle")
    (rows, fg), (_, sg) = _both(loader, u, h)
    dt, every = 2 * h, 10
    x, y, error = loader.system.advance(loader.x_eq.copy(), rows, dt, (len(rows) - 1) // 2, every // 2)
    assert error is None
    ends = np.arange(len(x)) * every
    t = ends * h
    fast, fast_poses = loader._signals_at(t, x, y, fg, ends, True)
    slow, slow_poses = ReducedLoader._signals_at(loader, t, x, y, sg, ends, True)
    assert fast.keys() == slow.keys() and fast_poses.keys() == slow_poses.keys()
    for k in slow:
        _close(fast[k], slow[k], k)
    for k in slow_poses:
        _close(fast_poses[k], slow_poses[k], k)
    assert np.ptp(fast["heave"]) > 1e-3 and np.ptp(fast["roll"]) > 1e-4  # the chassis moves: not all zero
    none, no_poses = loader._signals_at(t, x, y, fg, ends, False)
    assert no_poses == {} and all(np.array_equal(none[k], fast[k]) for k in fast)


@pytest.mark.parametrize("at", [0.3, 0.55, 0.8], ids=["lifting", "after_release", "dumping"])
def test_compiled_stretch_from_a_step_interfaces_start(loader, at):
    """A stretch that starts where the stepper's would (its _start from the last stretch): the numpy pipeline's
    values from the same start, in the lift, after the release (the jump carried over) and while dumping."""
    u, h = _levers("loader_work_cycle")
    n = len(u["steer"])
    j = int(at * n)
    stepper = ReducedLoaderStepper(loader, 0.02)
    (_, grid), _ = _both(loader, {k: v[: j + 1] for k, v in u.items()}, h)
    stepper._grid = grid
    start = stepper._start(j)
    tail = {k: v[j:] for k, v in u.items()}
    if not start["held"]:
        tail["unload"] = np.ones(len(tail["unload"]))
        assert "release_jump" in start
    (fast, fg), (slow, sg) = _both(loader, tail, h, start)
    _same_rows(loader, fast, slow)
    _same_grids(fg, sg)
    # and the stretch continues the whole run: the same stages as one call from t = 0 (causal pipeline)
    (whole, _), _ = _both(loader, u, h)
    scale = np.maximum(np.abs(whole).max(axis=0), 1e-12)
    assert np.all(np.abs(fast[4:] - whole[j + 4 :]) <= 1e-9 * scale)


def test_released_payload_inside_a_stretch_and_after(loader):
    """The payload released inside a stretch: its jump found at the release's stage, taken out of the smooth
    centre of mass from there on (the raw one keeps it); the stretch after it carries it in ``start``
    (test_compiled_stretch_from_a_step_interfaces_start)."""
    u, h = _levers("loader_raise_unload")
    (_, fg), _ = _both(loader, u, h)
    held = fg["cmd"].held
    k = int(np.argmax(~held))
    assert 0 < k < len(held) - 1
    jump = fg["jump"]
    assert np.abs(fg["release_jump"]).max() > 1e-3  # the payload's mass leaves the centre of mass at once
    np.testing.assert_array_equal(jump[:k], 0.0)
    _close(jump[k:], np.broadcast_to(-fg["release_jump"], jump[k:].shape), "jump after the release")


def test_bumps_take_the_numpy_path():
    """On bumps the compiled pipeline is not used (its flank passes are the numpy pipeline's)."""
    s = replace(builtin()["loader_bump_rear_left"], duration=0.5)
    model = runs.reduced_loader(None, runs.bumps(s), "extended")
    grid: dict = {}
    u, h = _levers("loader_bump_rear_left", 0.5)
    model._stage_rows(u, h, grid)
    assert "compiled" not in grid and "cmd" in grid


@pytest.mark.parametrize("variant", ["extended", "paper"])
def test_prepare_ahead_changes_nothing(variant):
    """A real-time loop's prepare (the next stretch made a tick ahead, run in the next tick) gives the very samples
    of stepping alone, through held levers, lever ramps and the release (the work cycle's first 12 s)."""
    s = builtin()["loader_work_cycle"]
    model = runs.reduced_loader(None, (), variant)
    period = 0.02
    n = int(round(12.0 / period))
    levers = runs.inputs(s)(np.arange(n + 1) * period)
    plain, ahead = ReducedLoaderStepper(model, period), ReducedLoaderStepper(model, period)
    made = 0
    for k in range(n):
        action = {name: float(levers[name][k]) for name in INPUTS}
        plain.step(action)
        ahead.step(action)
        ahead.prepare({name: float(levers[name][k + 1]) for name in INPUTS})
        made += ahead._ahead is not None
        assert plain.signals() == ahead.signals(), k
        if k % 25 == 0:
            assert all(np.array_equal(v, ahead.poses()[b]) for b, v in plain.poses().items()), k
    assert made > 10  # stretches were made ahead (the levers stay for long stretches of the cycle)
