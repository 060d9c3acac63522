"""The quarter-car on a vertical rig in the registry: its scenarios, runs and analytic check."""

from pathlib import Path

from bondbench.mjcf.quarter_car.names import INPUTS, SIGNALS

from ..machine import Bench, Machine, Setting
from . import keys, options, runs
from .analytic import analytic

HERE = Path(__file__).resolve().parent

MACHINE = Machine(
    name="quarter_car",
    description="passenger-car quarter-car (sprung and unsprung mass) on a vertical rig over a half-sine bump",
    signals=SIGNALS,
    input_names=INPUTS,
    option_keys=options.KEYS,
    parse_options=options.parse,
    default_sample_rate=options.SAMPLE_RATE,
    inputs=runs.inputs,
    simulate=runs.simulate,
    model_file=runs.model_file,
    world=runs.world,
    mjcf_files=runs.mjcf_files,
    raw_full=runs.raw_full,
    bench=Bench(
        scenario="quarter_car_bump_80kmh",
        reduced_steps=(2.5e-4, 1e-3),  # s, beside its own 0.5 ms
        settings=(Setting("euler", 5e-4), Setting("implicitfast", 5e-4), Setting("rk4", 1e-3)),
    ),
    add_run_arguments=runs.add_run_arguments,
    scenario_from_args=runs.scenario_from_args,
    quick=("quarter_car_bump_30kmh",),
    analytic=analytic,
    every_signal_table=True,
    scenario_files=(HERE / "scenarios.toml",),
    sweep_scene=runs.sweep_scene,
    batch_reduced=runs.batch_reduced,
    rollout_full=runs.rollout_full,
    drive=keys.spec,
)
