"""Running the quarter-car's two models on a scenario: cached models, the road input, the ``run`` options."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import replace
from functools import cache, lru_cache
from pathlib import Path

import numpy as np

from bondbench.fullbody import rollout
from bondbench.fullbody.bare import BareRun
from bondbench.fullbody.quarter_car import FullQuarterCar
from bondbench.fullbody.quarter_car.stepper import FullQuarterCarStepper
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.files import XmlIndex
from bondbench.mjcf.names import Inputs
from bondbench.mjcf.quarter_car.contract import Actuator
from bondbench.mjcf.results import SimResult, Sink
from bondbench.reduced.bondgraph.batch import VariantSystem, simulate_batch
from bondbench.reduced.quarter_car import QuarterCarParams, ReducedQuarterCar
from bondbench.reduced.quarter_car.model import DT as REDUCED_DT
from bondbench.reduced.quarter_car.stepper import QuarterCarStepper
from bondbench.reduced.vehicle import RoadInputs

from ..arguments import add_run_window, one_off
from ..arguments import positive as _positive
from ..machine import Counts, Setting
from ..registry import builtin_of
from ..scenarios import Scenario
from .options import SAMPLE_RATE

TEMPLATE = "quarter_car_bump_30kmh"  # `run quarter_car` without --scenario takes this scenario's tolerances


@cache
def reduced_model(mjcf: Path | None = None) -> ReducedQuarterCar:
    """The built-in model, or an edited scene's on the parametric family (compiled once for every variant)."""
    return ReducedQuarterCar.from_mjcf() if mjcf is None else _variant_car(mjcf)


@cache
def full_model(setting: Setting | None = None, mjcf: Path | None = None) -> FullQuarterCar:
    setting = setting or Setting()
    return FullQuarterCar.from_mjcf(mjcf, integrator=setting.integrator, timestep=setting.timestep)


@lru_cache(maxsize=256)
def inputs(scenario: Scenario, mjcf: Path | None = None) -> RoadInputs:
    """Road height and rate under the tyre, the same for both models; made once a scenario (it is static)."""
    return scenario.options.road()


def simulate(
    scenario: Scenario,
    model: str,
    mjcf: Path | None = None,
    setting: Setting | None = None,
    sink: Sink | None = None,
    poses: bool = True,
) -> tuple[SimResult, Counts]:
    """One quarter-car model on ``scenario``; ``setting`` overrides the full model's integrator and timestep;
    ``sink`` takes the result's parts as the model computes them; ``poses`` False: a result without poses
    (nothing to draw; timed runs).

    ``mjcf`` is only ever an edited copy of the built-in scene (a sweep's variant): the command line offers
    ``--mjcf`` only for machines with a contract check.
    """
    sim = reduced_model(mjcf) if model == "reduced" else full_model(setting, mjcf)
    step = {"dt": setting.reduced_step} if model == "reduced" and setting and setting.reduced_step else {}
    result = sim.simulate(inputs(scenario, mjcf), scenario.duration, sample_rate=scenario.sample_rate, sink=sink,
                          poses=poses, **step)  # fmt: skip
    return result, sim.counts()


def stepper(
    scenario: Scenario, model: str, mjcf: Path | None = None, setting: Setting | None = None,
    period: float | None = None,
) -> QuarterCarStepper | FullQuarterCarStepper:  # fmt: skip
    """One quarter-car model stepped over ``scenario``'s road (interface A, see :func:`road_stepper`)."""
    return road_stepper(inputs(scenario, mjcf), model, mjcf, setting, period)


def road_stepper(
    road: Inputs, model: str, mjcf: Path | None = None, setting: Setting | None = None, period: float | None = None
) -> QuarterCarStepper | FullQuarterCarStepper:
    """One quarter-car model stepped over ``road(t)`` (``road``, m; ``road_rate``, m/s) from static equilibrium,
    ``period`` s a step (None: the MJCF's control period ``1 / ctrl_rate_hz``); ``setting`` as in :func:`simulate`.
    """
    if model == "reduced":
        car = reduced_model(mjcf)
        step = {"dt": setting.reduced_step} if setting and setting.reduced_step else {}
        return QuarterCarStepper(car, road, period or _control_period(car.params.actuator, mjcf), **step)
    full = full_model(setting, mjcf)
    return FullQuarterCarStepper(full, road, period or _control_period(full.layout.actuator, mjcf))


def _control_period(actuator: Actuator | None, mjcf: Path | None) -> float:
    if actuator is None:
        raise BondbenchError(f"{model_path('quarter_car', 'scene.xml') if mjcf is None else mjcf}: no actuator, "
                             "so no control period: give the step period")  # fmt: skip
    return actuator.period


def raw_full(scenario: Scenario, mjcf: Path | None = None) -> BareRun:
    """The full model's MuJoCo steps on ``scenario`` without its driver (``bondbench bench``'s yardstick)."""
    return full_model(None, mjcf).bare_run(inputs(scenario, mjcf), scenario.duration, scenario.sample_rate)


def sweep_scene(scenario: Scenario) -> Path:
    """The scene a sweep edits (the vertical rig)."""
    return model_path("quarter_car", "scene.xml")


def _groups(items: Sequence[tuple[Scenario, Path | None]]) -> dict[tuple[float, float], list[int]]:
    """Indices of ``items`` by (duration s, sample rate Hz): the variants one batched call can take."""
    groups: dict[tuple[float, float], list[int]] = {}
    for i, (scenario, _) in enumerate(items):
        groups.setdefault((scenario.duration, scenario.sample_rate), []).append(i)
    return groups


@cache
def _variant_car(mjcf: Path | None) -> ReducedQuarterCar:
    return ReducedQuarterCar(QuarterCarParams.from_mjcf(mjcf), system=VariantSystem)


def batch_reduced(
    items: Sequence[tuple[Scenario, Path | None]], threads: int | None = None, poses: bool = True
) -> list:
    """The reduced model on many (scenario, mjcf) variants in batched compiled calls (one per duration and
    sample rate); each result equals :func:`simulate`'s bit for bit (its poses whatever ``poses`` asks). A failed
    variant gives its error."""
    out: list = [None] * len(items)
    for (duration, rate), index in _groups(items).items():
        cars = {}
        for i in index:
            try:
                cars[i] = _variant_car(items[i][1])
            except BondbenchError as err:
                out[i] = err
        ok = list(cars)
        runs = simulate_batch([cars[i].system for i in ok], [cars[i].x_eq for i in ok],
                              [cars[i].system_inputs(inputs(items[i][0])) for i in ok], duration, REDUCED_DT, rate,
                              threads=threads)  # fmt: skip
        for i, tr in zip(ok, runs, strict=True):
            out[i] = tr if isinstance(tr, BondbenchError) else (cars[i].result(tr), cars[i].counts())
    return out


def rollout_full(items: Sequence[tuple[Scenario, Path | None]], threads: int = 2, poses: bool = True) -> list:
    """The full model on many variants open loop through ``mujoco.rollout`` (one call per duration and rate).

    Not bitwise equal to :func:`simulate`: there the road plate is reset to the road before every step, here it
    integrates the same per-step forces; at the bump's end the road rate jumps, which leaves the plate about half
    a step of that rate off (1e-4 m at 30 km/h over a 15 mm bump). A failed variant gives its error; its poses are
    whatever ``poses`` asks.
    """
    out: list = [None] * len(items)
    for (duration, rate), index in _groups(items).items():
        prepared = {}
        for i in index:
            try:
                car = full_model(None, items[i][1])
                model = car.rollout_model()
                prepared[i] = (car, model, *car.open_loop(model, inputs(items[i][0]), duration, rate))
            except BondbenchError as err:
                out[i] = err
        ok = list(prepared)
        if not ok:
            continue
        try:
            runs = rollout.run([prepared[i][1] for i in ok], np.stack([prepared[i][2] for i in ok]),
                               np.stack([prepared[i][3] for i in ok]), threads=threads)  # fmt: skip
        except BondbenchError as err:
            for i in ok:
                out[i] = err
            continue
        for k, i in enumerate(ok):
            car, every = prepared[i][0], prepared[i][4]
            result = car.from_rollout(runs.sensordata[k], every, runs.wall_time_s / len(ok), duration, rate)
            out[i] = (result, car.counts())
    return out


def model_file(mjcf: Path | None = None) -> Path:
    return Path(mjcf) if mjcf else model_path("quarter_car", "quarter_car.xml")


def world(scenario: Scenario, mjcf: Path | None = None):
    """The full model's compiled scene (the rig's road plate under the tyre)."""
    return full_model(None, mjcf).model


def mjcf_files(mjcf: Path | None = None) -> list[Path]:
    """The scene and every file it includes."""
    return sorted(set(XmlIndex.read(Path(mjcf) if mjcf else model_path("quarter_car", "scene.xml")).files))


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """``bondbench run quarter_car`` options (each with its unit and default)."""
    parser.add_argument("--speed", type=_positive("speed (km/h)"), default=30.0, help="km/h (default 30)")
    parser.add_argument("--bump-height", type=_positive("bump height (m)"), default=0.05, help="m (default 0.05)")
    parser.add_argument("--bump-length", type=_positive("bump length (m)"), default=1.0, help="m (default 1)")
    add_run_window(parser, 2.0, SAMPLE_RATE)


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """A one-off quarter-car scenario from ``run`` options, with the built-in quarter-car tolerances."""
    template = builtin_of("quarter_car")[TEMPLATE]
    options = replace(template.options, speed_kmh=args.speed, bump_height=args.bump_height,
                      bump_length=args.bump_length)  # fmt: skip
    return one_off(template, args, f"quarter_car_bump_{args.speed:g}kmh", options)
