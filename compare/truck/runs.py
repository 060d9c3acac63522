"""Running the truck's two models on a scenario: cached models, the road inputs, the ``run truck`` options."""

from __future__ import annotations

import argparse
from dataclasses import replace
from functools import cache, lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco

from bondbench.mjcf import model_path
from bondbench.mjcf.files import XmlIndex, compile_file
from bondbench.mjcf.names import WHEELS
from bondbench.mjcf.results import SimResult, Sink
from bondbench.mjcf.truck.control import MODES
from bondbench.mjcf.truck.names import SCENES
from bondbench.reduced.bondgraph.batch import VariantSystem
from bondbench.reduced.truck import ReducedTruck
from bondbench.reduced.truck.params import TruckParams
from bondbench.reduced.vehicle import RoadInputs

from ..arguments import add_run_window, one_off
from ..arguments import positive as _positive
from ..machine import Counts, Setting
from ..registry import builtin_of
from ..roads import CLASSES, check_seed
from ..scenarios import Scenario, ScenarioError
from .options import RIGS, SAMPLE_RATE, TruckOptions

if TYPE_CHECKING:  # the full model loads only when it runs: `run --model reduced` never imports it
    from bondbench.fullbody.bare import BareRun
    from bondbench.fullbody.truck import FullTruck

TEMPLATE = "truck_rig_60kmh_passive"  # `run truck` without --scenario takes this scenario's tolerances


@cache
def reduced_truck(mjcf: Path | None = None) -> ReducedTruck:
    """The reduced truck of the built-in MJCF, or of a sweep's edited scene ``mjcf`` on the parametric form of
    the core (every variant of the graph shares one compiled module)."""
    if mjcf is None:
        return ReducedTruck.from_mjcf()
    return ReducedTruck(TruckParams.from_mjcf(mjcf), system=VariantSystem)


@cache
def full_truck(rig: str = "vertical", setting: Setting | None = None, mjcf: Path | None = None) -> FullTruck:
    from bondbench.fullbody.truck import FullTruck  # noqa: PLC0415 - see TYPE_CHECKING above

    setting = setting or Setting()
    return FullTruck.from_mjcf(mjcf, rig=rig, integrator=setting.integrator, timestep=setting.timestep)


def sweep_scene(scenario: Scenario) -> Path:
    """The scene a sweep edits for ``scenario``: its rig's (both models read every number from it)."""
    return model_path("truck", SCENES[scenario.options.rig])


@cache
def contact_points(mjcf: Path | None = None) -> dict[str, tuple[float, float]]:
    """World (x, y) (m) of each tyre's road contact at qpos0, read from the compiled truck MJCF."""
    model = compile_file(mjcf or model_file(None))
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return {w: (float(data.site(f"tyre_contact_{w}").xpos[0]), float(data.site(f"tyre_contact_{w}").xpos[1]))
            for w in WHEELS}  # fmt: skip


def wheel_x(mjcf: Path | None = None) -> dict[str, float]:
    """Longitudinal position (m) of each tyre's road contact at qpos0."""
    return {w: xy[0] for w, xy in contact_points(mjcf).items()}


def wheel_y(mjcf: Path | None = None) -> dict[str, float]:
    """Lateral position (m, left +) of each tyre's road contact at qpos0."""
    return {w: xy[1] for w, xy in contact_points(mjcf).items()}


@lru_cache(maxsize=256)
def inputs(scenario: Scenario, mjcf: Path | None = None) -> RoadInputs:
    """Road height and rate under each tyre, the same for both models; a scenario's road is static, so made once
    (a random road's profile too) and shared by every run of it.

    ``mjcf`` is only ever an edited copy of a built-in truck scene (a sweep's variant): the command line offers
    ``--mjcf`` only for machines with a contract check."""
    return scenario.options.road(wheel_x(mjcf), wheel_y(mjcf), scenario.duration)


def simulate(
    scenario: Scenario,
    model: str,
    mjcf: Path | None = None,
    setting: Setting | None = None,
    sink: Sink | None = None,
    poses: bool = True,
) -> tuple[SimResult, Counts]:
    """One truck model on ``scenario`` (on a sweep's edited scene ``mjcf`` if given); ``setting`` overrides the
    full model's integrator and timestep; ``sink`` takes the result's parts as the model computes them;
    ``poses`` False: a result without poses (nothing to draw; timed runs)."""
    o = scenario.options
    if model == "reduced":
        truck = reduced_truck(mjcf)
        step = {"dt": setting.reduced_step} if setting and setting.reduced_step else {}
        result = truck.simulate(
            inputs(scenario, mjcf),
            scenario.duration,
            control=o.control,
            sample_rate=scenario.sample_rate,
            sink=sink,
            poses=poses,
            **step,
        )
        return result, truck.counts()
    full = full_truck(o.rig, setting, mjcf)
    result = full.simulate(
        inputs(scenario, mjcf),
        scenario.duration,
        control=o.control,
        sample_rate=scenario.sample_rate,
        bump=_bump(o),
        sink=sink,
        poses=poses,
    )
    return result, full.counts()


def raw_full(scenario: Scenario, mjcf: Path | None = None) -> BareRun:
    """The full model's MuJoCo steps on ``scenario`` without its driver (``bondbench bench``'s yardstick)."""
    o = scenario.options
    return full_truck(o.rig, None, mjcf).bare_run(inputs(scenario, mjcf), scenario.duration, o.control,
                                                  scenario.sample_rate, _bump(o))  # fmt: skip


def _bump(o: TruckOptions) -> dict[str, float] | None:
    """The drive-over rig's bump (height m, length m, speed m/s) for the full truck; None on the vertical rig."""
    return {"height": o.bump_height, "length": o.bump_length, "speed": o.speed} if o.rig == "drive" else None


def model_file(mjcf: Path | None = None) -> Path:
    return model_path("truck", "truck.xml")


def world(scenario: Scenario, mjcf: Path | None = None) -> mujoco.MjModel:
    """The compiled scene of the scenario's rig (road plates, or the floor and the moving road): its file as it
    is, the full model's scene (no truck built or settled for it)."""
    return compile_file(Path(mjcf) if mjcf is not None else model_path("truck", SCENES[scenario.options.rig]))


def mjcf_files(mjcf: Path | None = None) -> list[Path]:
    """Both scenes and every file they include."""
    files = [f for scene in ("scene_rig.xml", "scene.xml") for f in XmlIndex.read(model_path("truck", scene)).files]
    return sorted(set(files))


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """``bondbench run truck`` options (each with its unit and default)."""
    parser.add_argument("--speed", type=_positive("speed (km/h)"), default=60.0, help="km/h (default 60)")
    parser.add_argument("--control", choices=tuple(MODES), default="passive", help="rear controllers (default passive)")
    parser.add_argument("--rig", choices=RIGS, default="vertical", help="road under each tyre or drive-over")
    parser.add_argument("--bump-height", type=_positive("bump height (m)"), default=0.03, help="m (default 0.03)")
    parser.add_argument("--bump-length", type=_positive("bump length (m)"), default=1.0, help="m (default 1)")
    parser.add_argument("--road-class", choices=tuple(CLASSES), help="an ISO 8608 random road instead of the bump")
    parser.add_argument("--road-seed", type=int, default=1, help="seed of the random road (integer, default 1)")
    add_run_window(parser, 3.0, SAMPLE_RATE)


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """A one-off truck scenario from ``run`` options, with the built-in truck tolerances."""
    template = builtin_of("truck")[TEMPLATE]
    options = replace(
        template.options,
        speed_kmh=args.speed,
        control=args.control,
        rig=args.rig,
        bump_height=args.bump_height,
        bump_length=args.bump_length,
        road_class=args.road_class,
        road_seed=check_seed(args.road_seed),
    )
    if args.road_class is not None and args.rig != "vertical":
        raise ScenarioError("run: --road-class runs on the vertical rig only (--rig vertical)")
    road = f"_road_{args.road_class.lower()}_seed{args.road_seed}" if args.road_class else ""
    name = f"truck_{args.rig}{road}_{args.speed:g}kmh_{args.control}"
    return one_off(template, args, name, options, checked=args.rig == "vertical")
