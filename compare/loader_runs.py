"""Loader scenarios: operator-input schedules, bumps placed under chosen wheels, and the loader runs."""

from __future__ import annotations

from functools import cache

import mujoco
import numpy as np

from bondbench.mjcf import model_path
from bondbench.mjcf.files import compile_file
from bondbench.mjcf.names import WHEELS

from .scenarios import Inputs, Scenario, ScenarioError

LEVERS = ("steer", "speed", "lift_lever", "tilt_lever")
LIMITS = {"steer": (-0.8, 0.8), "speed": (-5.0, 5.0), "lift_lever": (-1.0, 1.0), "tilt_lever": (-1.0, 1.0)}


def schedule(scenario: Scenario, key: str):
    """A scalar or a piecewise-linear ``[[t, value], ...]`` schedule from the scenario, checked."""
    value = scenario.loader.get(key, 0.0)
    low, high = LIMITS[key]
    where = f"{scenario.source}: scenario {scenario.name}: key '{key}'"
    if isinstance(value, int | float) and not isinstance(value, bool):
        points = np.array([[0.0, float(value)]])
    else:
        try:
            points = np.array(value, dtype=float).reshape(-1, 2)
        except (TypeError, ValueError):
            raise ScenarioError(f"{where}: must be a number or a list of [time, value] pairs") from None
        if points.size == 0 or np.any(np.diff(points[:, 0]) < 0):
            raise ScenarioError(f"{where}: schedule times must be non-empty and non-decreasing")
    if not np.all(np.isfinite(points)) or np.any(points[:, 1] < low) or np.any(points[:, 1] > high):
        raise ScenarioError(f"{where}: values must lie in [{low:g}, {high:g}]")
    return points


def loader_inputs(scenario: Scenario) -> Inputs:
    """Vectorised operator inputs (names of mjcf/names.py LOADER_INPUTS) from the scenario's schedules."""
    tables = {key: schedule(scenario, key) for key in LEVERS}
    unload_time = scenario.loader.get("unload_time")
    if unload_time is not None and (
        isinstance(unload_time, bool) or not isinstance(unload_time, int | float) or unload_time < 0
    ):
        raise ScenarioError(
            f"{scenario.source}: scenario {scenario.name}: key 'unload_time' must be a "
            f"time >= 0 (s), got {unload_time!r}"
        )

    def inputs(t: np.ndarray) -> dict[str, np.ndarray]:
        t = np.asarray(t, dtype=float)
        out = {key: np.interp(t, tab[:, 0], tab[:, 1]) for key, tab in tables.items()}
        out["unload"] = (t >= unload_time).astype(float) if unload_time is not None else np.zeros_like(t)
        return out

    return inputs


@cache
def wheel_positions(path: str | None = None) -> dict[str, tuple[float, float]]:
    """World (x, y) of each wheel centre at the home pose, from the compiled loader MJCF (m)."""
    model = compile_file(path or model_path("loader", "scene.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.keyframe("home").id)
    mujoco.mj_kinematics(model, data)
    return {w: (float(data.site(f"wheel_{w}").xpos[0]), float(data.site(f"wheel_{w}").xpos[1])) for w in WHEELS}


def bumps(scenario: Scenario, path: str | None = None) -> tuple:
    """The scenario's bumps as :class:`bondbench.mjcf.terrain.Bump`, placed ``ahead`` m in front of a wheel."""
    from bondbench.mjcf.terrain import Bump

    out = []
    for i, spec in enumerate(scenario.loader.get("bumps", [])):
        where = f"{scenario.source}: scenario {scenario.name}: bumps[{i}]"
        allowed = {"wheel", "ahead", "length", "width", "height", "shape", "x", "y"}
        unknown = set(spec) - allowed
        if unknown:
            raise ScenarioError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
        if "wheel" in spec:
            if spec["wheel"] not in WHEELS:
                raise ScenarioError(f"{where}: key 'wheel' must be one of {', '.join(WHEELS)}")
            wx, wy = wheel_positions(path)[spec["wheel"]]
            x, y = wx + float(spec.get("ahead", 0.0)), wy
        else:
            x, y = float(spec.get("x", 0.0)), float(spec.get("y", 0.0))
        try:
            out.append(
                Bump(
                    x=x,
                    y=y,
                    length=float(spec["length"]),
                    width=float(spec["width"]),
                    height=float(spec["height"]),
                    shape=str(spec.get("shape", "block")),
                )
            )
        except (KeyError, ValueError) as err:
            raise ScenarioError(f"{where}: {err}") from None
    return tuple(out)


@cache
def reduced_loader(path: str | None = None, bump_set: tuple = ()):
    from bondbench.reduced.loader import ReducedLoader

    return ReducedLoader.from_mjcf(path, bumps=bump_set)


@cache
def full_loader(path: str | None = None, bump_set: tuple = (), timestep: float | None = None):
    from bondbench.fullbody.loader import FullLoader

    return FullLoader.from_mjcf(path, timestep=timestep, bumps=bump_set)


@cache
def require_contract(path: str) -> None:
    """A user's loader MJCF must pass `bondbench check` before either model runs on it (one-line error)."""
    from bondbench.mjcf.errors import ModelFileError

    from .check import check_file

    problems = check_file(path)
    if problems:
        more = f" (and {len(problems) - 1} more: run `bondbench check {path}`)" if len(problems) > 1 else ""
        raise ModelFileError(f"{problems[0]}{more}")


def run_loader(scenario: Scenario, models: tuple[str, ...], mjcf: str | None = None):
    """Both loader models on ``scenario`` (the full model is the reference)."""
    from .harness import MODELS, Outcome, compare

    if mjcf is not None:
        require_contract(mjcf)
    inputs = loader_inputs(scenario)
    bump_set = bumps(scenario, mjcf)
    results, counts = {}, {}
    for name, factory in (("reduced", reduced_loader), ("fullbody", full_loader)):
        if name in models:
            model = factory(mjcf, bump_set)
            results[name] = model.simulate(inputs, scenario.duration, sample_rate=scenario.sample_rate)
            counts[name] = model.counts()
    outcome = Outcome(scenario, results, counts=counts)
    if set(MODELS) <= set(results):
        compare(outcome)
    return outcome


LOADER_BENCH_SCENARIO = "loader_work_cycle"
LOADER_TIMESTEPS = (1e-3, 5e-3)  # extra full-model timesteps (s) besides the MJCF's own


def bench_loader(repeat: int = 3, mjcf: str | None = None) -> int:
    """Speed of the reduced and full loader on the work cycle, measured in this one process."""
    from .bench import best_of
    from .harness import Outcome
    from .harness import compare as compare_outcome
    from .report import pct
    from .scenarios import builtin

    scenario = builtin()[LOADER_BENCH_SCENARIO]
    inputs = loader_inputs(scenario)
    path = str(mjcf) if mjcf else None
    bump_set = bumps(scenario, path)
    red_model = reduced_loader(path, bump_set)
    full_model = full_loader(path, bump_set)
    red = best_of(repeat, lambda: red_model.simulate(inputs, scenario.duration, sample_rate=scenario.sample_rate))
    full = best_of(repeat, lambda: full_model.simulate(inputs, scenario.duration, sample_rate=scenario.sample_rate))
    outcome = Outcome(scenario, {"reduced": red, "fullbody": full})
    compare_outcome(outcome)
    print(f"bench loader: scenario {scenario.name} ({scenario.duration:g} s simulated), best of {repeat} warm runs")
    print("reduced model: " + ", ".join(f"{k} {v}" for k, v in red_model.counts().items()))
    print("full model:    " + ", ".join(f"{k} {v}" for k, v in full_model.counts().items()))
    print(f"\n{'model / setting':40s} {'wall (s)':>9s} {'RTF':>8s} {'vs reduced':>10s}  worst check (NRMSE)")
    rows = [
        ("reduced bond graph", red, None),
        (f"MuJoCo {full.stats.integrator} {1e3 * full.stats.timestep_s:g} ms (default)", full, outcome),
    ]
    for dt in LOADER_TIMESTEPS:
        if abs(dt - full.stats.timestep_s) < 1e-12:
            continue
        other = full_loader(path, bump_set, dt)
        res = best_of(1, lambda o=other: o.simulate(inputs, scenario.duration, sample_rate=scenario.sample_rate))
        out = Outcome(scenario, {"reduced": red, "fullbody": res})
        compare_outcome(out)
        rows.append((f"MuJoCo {res.stats.integrator} {1e3 * dt:g} ms", res, out))
    for label, res, out in rows:
        wall = res.stats.wall_time_s
        worst = max(out.checks, key=lambda c: c.nrmse / c.tolerance) if out and out.checks else None
        note = f"{worst.signal} {pct(worst.nrmse)} (reduced vs this)" if worst else "-"
        print(f"{label:40s} {wall:9.4f} {scenario.duration / wall:8.1f} {wall / red.stats.wall_time_s:9.1f}x  {note}")
    print(f"\nspeed ratio, full (default) / reduced: {full.stats.wall_time_s / red.stats.wall_time_s:.0f}x")
    return 0
