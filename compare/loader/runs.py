"""Running the loader's two models on a scenario: cached models, bumps placed under wheels, the user's MJCF
checked against the contract before either model runs on it."""

from __future__ import annotations

import argparse
from functools import cache
from pathlib import Path

import mujoco

from bondbench.fullbody.bare import BareRun
from bondbench.fullbody.loader import FullLoader
from bondbench.fullbody.loader.stepper import FullLoaderStepper
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import ModelFileError
from bondbench.mjcf.files import XmlIndex, compile_file
from bondbench.mjcf.names import WHEELS, Inputs
from bondbench.mjcf.results import SimResult, Sink
from bondbench.mjcf.terrain import Bump
from bondbench.reduced.loader import VARIANTS, ReducedLoader
from bondbench.reduced.loader.stepper import ReducedLoaderStepper

from ..machine import Counts, Setting
from ..scenarios import Scenario
from .check import check_file


@cache
def wheel_positions(path: Path | None = None) -> dict[str, tuple[float, float]]:
    """World (x, y) of each wheel centre at the home pose, from the compiled loader MJCF (m)."""
    model = compile_file(path or model_path("loader", "scene.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.keyframe("home").id)
    mujoco.mj_kinematics(model, data)
    return {w: (float(data.site(f"wheel_{w}").xpos[0]), float(data.site(f"wheel_{w}").xpos[1])) for w in WHEELS}


def bumps(scenario: Scenario, path: Path | None = None) -> tuple[Bump, ...]:
    """The scenario's bumps on the ground of the loader ``path`` (default: the built-in one)."""
    return tuple(spec.place(wheel_positions(path)) for spec in scenario.options.bumps)


@cache
def reduced_loader(
    path: Path | None = None, bump_set: tuple[Bump, ...] = (), variant: str | None = None
) -> ReducedLoader:
    """The reduced loader ``variant`` (a name of VARIANTS; None: the default, its first)."""
    return VARIANTS[variant or next(iter(VARIANTS))].from_mjcf(path, bumps=bump_set)


@cache
def full_loader(path: Path | None = None, bump_set: tuple[Bump, ...] = (), timestep: float | None = None) -> FullLoader:
    return FullLoader.from_mjcf(path, timestep=timestep, bumps=bump_set)


@cache
def require_contract(path: Path) -> None:
    """A user's loader MJCF must pass `bondbench check` before either model runs on it (one-line error)."""
    problems = check_file(path)
    if problems:
        more = f" (and {len(problems) - 1} more: run `bondbench check {path}`)" if len(problems) > 1 else ""
        raise ModelFileError(f"{problems[0]}{more}")


def inputs(scenario: Scenario, mjcf: Path | None = None) -> Inputs:
    """The operator's lever schedules, the same for both models."""
    return scenario.options.inputs()


def simulate(
    scenario: Scenario,
    model: str,
    mjcf: Path | None = None,
    setting: Setting | None = None,
    sink: Sink | None = None,
    poses: bool = True,
) -> tuple[SimResult, Counts]:
    """One loader model on ``scenario`` (on the user's MJCF ``mjcf`` if given); ``setting`` may change the full
    model's timestep (its integrator is the MJCF's: the loader needs the discrete one) and picks the reduced
    variant (``setting.reduced``, a name of VARIANTS; None: the default); ``sink`` takes the result's parts as
    the model computes them; ``poses`` False: a result without poses (nothing to draw; timed runs)."""
    loader = _model(model, mjcf, _ground(scenario, mjcf), setting)
    result = loader.simulate(
        inputs(scenario), scenario.duration, sample_rate=scenario.sample_rate, sink=sink, poses=poses
    )
    return result, loader.counts()


def raw_full(scenario: Scenario, mjcf: Path | None = None) -> BareRun:
    """The full model's MuJoCo steps on ``scenario`` without its driver (``bondbench bench``'s yardstick)."""
    return full_loader(mjcf, _ground(scenario, mjcf)).bare_run(inputs(scenario), scenario.duration)


def stepper(
    scenario: Scenario,
    model: str,
    mjcf: Path | None = None,
    setting: Setting | None = None,
    period: float | None = None,
) -> ReducedLoaderStepper | FullLoaderStepper:
    """One loader model on ``scenario``'s ground (its bumps) stepped ``period`` s at a time (None: the MJCF's
    control period, its timestep: the full model sets its controls every step), from the scenario's start; the
    levers are the caller's (``step(action)``, names of INPUTS). ``setting`` as in :func:`simulate`."""
    bump_set = _ground(scenario, mjcf)
    loader = _model(model, mjcf, bump_set, setting)
    if model == "reduced":
        return ReducedLoaderStepper(loader, period or float(full_loader(mjcf, bump_set).model.opt.timestep))
    return FullLoaderStepper(loader, period)


def _ground(scenario: Scenario, mjcf: Path | None = None) -> tuple[Bump, ...]:
    """The scenario's bumps on the loader ``mjcf`` (default: the built-in one), a user's file checked against
    the contract first (:func:`require_contract`)."""
    if mjcf is not None:
        require_contract(Path(mjcf))
    return bumps(scenario, mjcf)


def _model(
    model: str, mjcf: Path | None, bump_set: tuple[Bump, ...], setting: Setting | None
) -> ReducedLoader | FullLoader:
    """The cached ``model`` ("reduced": the variant ``setting.reduced``; else the full model at
    ``setting.timestep``; None: the defaults) on ``bump_set``."""
    if model == "reduced":
        return reduced_loader(mjcf, bump_set, setting.reduced if setting else None)
    return full_loader(mjcf, bump_set, setting.timestep if setting else None)


def model_file(mjcf: Path | None = None) -> Path:
    """The loader MJCF (the user's scene, or the built-in machine file)."""
    return Path(mjcf) if mjcf else model_path("loader", "loader.xml")


def world(scenario: Scenario, mjcf: Path | None = None) -> mujoco.MjModel:
    """The full model's compiled scene for ``scenario``: floor and the scenario's bumps (for render, 3D view)."""
    return full_loader(mjcf, bumps(scenario, mjcf)).model


def mjcf_files(mjcf: Path | None = None) -> list[Path]:
    """The scene and every file it includes."""
    return XmlIndex.read(Path(mjcf) if mjcf else model_path("loader", "scene.xml")).files


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """The loader has no one-off options: it runs a scenario (``--scenario``)."""


def scenario_from_args(args: argparse.Namespace) -> None:
    return None
