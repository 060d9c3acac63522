"""The articulated wheel loader (seed 000) in the registry: its scenarios, runs, figures and contract check."""

from pathlib import Path

from bondbench.mjcf.loader.names import INPUTS, SIGNALS
from bondbench.reduced.loader import VARIANTS

from ..machine import Bench, Machine, Setting
from . import keys, options, runs
from .check import check_file
from .costs import report_notes
from .figures import figures

HERE = Path(__file__).resolve().parent

MACHINE = Machine(
    name="loader",
    description="articulated wheel loader of Romero et al. (seed 000): steering, oscillating axle, bucket, payload",
    signals=SIGNALS,
    input_names=INPUTS,
    option_keys=options.KEYS,
    parse_options=options.parse,
    default_sample_rate=100.0,  # Hz: divides the loaders' 2.5 ms timestep
    inputs=runs.inputs,
    simulate=runs.simulate,
    model_file=runs.model_file,
    world=runs.world,
    mjcf_files=runs.mjcf_files,
    raw_full=runs.raw_full,
    # converged reference: the MJCF's own integrator at 0.25 ms, a tenth of its step (checked against 0.5 ms)
    bench=Bench(
        scenario="loader_work_cycle",
        settings=(Setting(timestep=1e-3), Setting(timestep=5e-3)),
        reference=Setting(timestep=2.5e-4),
    ),
    add_run_arguments=runs.add_run_arguments,
    scenario_from_args=runs.scenario_from_args,
    quick=("loader_static", "loader_bump_rear_left", "loader_raise_unload", "loader_turn"),
    extra_plots=("heave", "pitch", "roll", "axle_roll", "artic", "boom_angle", "bucket_angle", "load_x"),
    figures=figures,
    every_signal_table=True,
    check=check_file,
    foxglove_layout=HERE / "foxglove_layout.json",
    scenario_files=(HERE / "scenarios.toml",),
    variants=tuple(VARIANTS),
    report_notes=report_notes,
    drive=keys.spec,
)
