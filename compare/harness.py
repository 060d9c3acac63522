"""Run both models of a machine on one scenario, compare them, and log both to one MCAP file."""

from __future__ import annotations

import hashlib
import json
import platform
from dataclasses import asdict, dataclass, field, replace
from functools import cache
from importlib import metadata
from pathlib import Path

import mujoco

from bondbench.mjcf import model_path
from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import WHEELS
from bondbench.mjcf.results import SimResult

from .metrics import SignalMetrics, compare_signal, resample
from .scenarios import Scenario, floor_for

MODELS = ("reduced", "fullbody")
REFERENCE = "fullbody"
REDUCED_OFFSET_Y = 6.0  # m: the reduced model is drawn this far to the left of the full one in the 3D view
TF_RATE_HZ = 50.0  # poses for the 3D view are logged at this rate; signals at the scenario's sample rate


@dataclass(frozen=True)
class Check:
    """One tolerance check: passes when ``nrmse <= tolerance``."""

    scenario: str
    signal: str
    nrmse: float
    tolerance: float
    peak_error: float
    worst_t: float

    @property
    def passed(self) -> bool:
        return bool(self.nrmse <= self.tolerance)


@dataclass
class Outcome:
    """Everything one scenario run produced: both results, metrics, checks, model sizes, the log path."""

    scenario: Scenario
    results: dict[str, SimResult]
    metrics: list[SignalMetrics] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)
    counts: dict[str, dict[str, int]] = field(default_factory=dict)
    log_path: Path | None = None
    mjcf: Path | None = None

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def speed(self) -> dict[str, dict[str, float]]:
        """Per model: wall time (s), real-time factor (simulated s per wall s), steps, RHS calls."""
        out = {}
        for name, result in self.results.items():
            wall = result.stats.wall_time_s
            out[name] = {
                "wall_time_s": wall,
                "real_time_factor": self.scenario.duration / wall if wall > 0 else float("inf"),
                "steps": result.stats.steps,
                "rhs_calls": result.stats.rhs_calls,
            }
        if set(MODELS) <= set(out):
            out["ratio"] = {"speedup": out["fullbody"]["wall_time_s"] / max(out["reduced"]["wall_time_s"], 1e-12)}
        return out


# ---- model construction (cached: numba compiles and MuJoCo compiles happen once per process) -------------


@cache
def reduced_truck():
    from bondbench.reduced.truck import ReducedTruck

    return ReducedTruck.from_mjcf()


@cache
def full_truck(rig: str = "vertical", integrator: str | None = None, timestep: float | None = None):
    from bondbench.fullbody.truck import FullTruck

    return FullTruck.from_mjcf(None, rig=rig, integrator=integrator, timestep=timestep)


@cache
def truck_wheel_x() -> dict[str, float]:
    """Longitudinal position (m) of each tyre's road contact at qpos0, read from the compiled truck MJCF."""
    model = mujoco.MjModel.from_xml_path(str(model_path("truck", "truck.xml")))
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return {w: float(data.site(f"tyre_contact_{w}").xpos[0]) for w in WHEELS}


def scenario_inputs(scenario: Scenario):
    """The vectorised input function both models of the scenario's machine receive."""
    if scenario.machine == "truck":
        return scenario.truck_inputs(truck_wheel_x())
    from .loader_runs import loader_inputs

    return loader_inputs(scenario)


def run_truck(scenario: Scenario, models: tuple[str, ...] = MODELS, full_options: dict | None = None) -> Outcome:
    """Run the truck models on ``scenario``; the full model's integrator/timestep may be overridden."""
    inputs = scenario_inputs(scenario)
    results: dict[str, SimResult] = {}
    counts: dict[str, dict[str, int]] = {}
    if "reduced" in models:
        model = reduced_truck()
        results["reduced"] = model.simulate(
            inputs, scenario.duration, control=scenario.control, sample_rate=scenario.sample_rate
        )
        counts["reduced"] = model.counts()
    if "fullbody" in models:
        model = full_truck(scenario.rig, **(full_options or {}))
        bump = {"height": scenario.bump_height, "length": scenario.bump_length, "speed": scenario.speed}
        results["fullbody"] = model.simulate(
            inputs,
            scenario.duration,
            control=scenario.control,
            sample_rate=scenario.sample_rate,
            bump=bump if scenario.rig == "drive" else None,
        )
        counts["fullbody"] = model.counts()
    outcome = Outcome(scenario, results, counts=counts)
    if set(MODELS) <= set(results):
        compare(outcome)
    return outcome


def run(
    scenario: Scenario,
    models: tuple[str, ...] = MODELS,
    log: Path | None = None,
    full_options: dict | None = None,
    mjcf: Path | None = None,
) -> Outcome:
    """Run ``scenario`` on the chosen models, compare them and (if ``log``) write one MCAP file.

    ``mjcf`` replaces the built-in loader model (a scene or loader file following mjcf/loader/README.md).
    """
    if scenario.machine == "truck":
        if mjcf is not None:
            raise BondbenchError("--mjcf swaps the loader's model; the truck runs its built-in MJCF")
        outcome = run_truck(scenario, models, full_options)
    else:
        from .loader_runs import run_loader

        outcome = run_loader(scenario, models, str(mjcf) if mjcf else None)
        outcome.mjcf = mjcf
    if log is not None:
        write_log(outcome, Path(log))
        outcome.log_path = Path(log)
    return outcome


def compare(outcome: Outcome) -> None:
    """Fill ``outcome.metrics`` (every shared signal) and ``outcome.checks`` (the scenario's tolerances)."""
    ref, other = outcome.results[REFERENCE], outcome.results["reduced"]
    for name in ref.signals:
        if name == "t" or name not in other.signals:
            continue
        values = resample(other.t, other.signals[name], ref.t)
        outcome.metrics.append(compare_signal(name, ref.t, ref.signals[name], values, floor_for(name)))
    by_name = {m.signal: m for m in outcome.metrics}
    if not outcome.scenario.checked:
        return
    for tol in outcome.scenario.tolerances:
        m = by_name[tol.signal]
        outcome.checks.append(Check(outcome.scenario.name, tol.signal, m.nrmse, tol.nrmse, m.peak_error, m.worst_t))


# ---- MCAP ------------------------------------------------------------------------------------------------


def versions() -> dict[str, str]:
    """Versions of the packages that decide the numbers."""
    out = {"python": platform.python_version()}
    for pkg in ("bondbench", "mujoco", "numpy", "scipy", "numba", "mcap"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def mjcf_files(machine: str) -> list[Path]:
    """The built-in MJCF files a machine's models read."""
    return sorted(model_path(machine, "").glob("*.xml"))


def sha256(paths: list[Path]) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in paths}


def write_log(outcome: Outcome, path: Path) -> None:
    """One MCAP file: both models' signals, the inputs, metrics, 3D scene and metadata."""
    from .check import XmlIndex
    from .mcaplog import RunLog

    scenario = outcome.scenario
    meta = {
        "scenario": {k: json.dumps(v) if not isinstance(v, str) else v for k, v in asdict(scenario).items()},
        "parameters": {name: json.dumps(c) for name, c in outcome.counts.items()},
        "mjcf": sha256(XmlIndex.read(Path(outcome.mjcf)).files if outcome.mjcf else mjcf_files(scenario.machine)),
        "versions": versions(),
    }
    any_result = next(iter(outcome.results.values()))
    with RunLog(path, scenario.machine, meta) as log:
        t = any_result.t
        log.write_inputs(t, scenario_inputs(scenario)(t))
        for result in outcome.results.values():
            log.write_signals(result)
        model = mujoco.MjModel.from_xml_path(
            str(outcome.mjcf or model_path(scenario.machine, f"{scenario.machine}.xml"))
        )
        stride = max(1, round(scenario.sample_rate / TF_RATE_HZ))
        for result in outcome.results.values():
            # bodies the scene adds around the machine (road plates, a moving road) are not drawn
            drawn = {
                b: p for b, p in result.poses.items() if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) >= 0
            }
            result = replace(result, poses=drawn)
            log.write_scene(
                model, result, offset_y=REDUCED_OFFSET_Y if result.model == "reduced" else 0.0, stride=stride
            )
        log.write_metrics(metrics_dict(outcome))


def metrics_dict(outcome: Outcome) -> dict:
    """The /metrics message: per-signal metrics, checks, per-model sizes and speed."""
    return {
        "scenario": outcome.scenario.name,
        "passed": outcome.passed,
        "signals": {m.signal: asdict(m) for m in outcome.metrics},
        "checks": [dict(asdict(c), passed=c.passed) for c in outcome.checks],
        "counts": outcome.counts,
        "speed": outcome.speed(),
    }
