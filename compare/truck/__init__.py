"""The three-body off-road truck (seed 002) in the registry: its scenarios, runs, figures and analytic check."""

from pathlib import Path

from bondbench.mjcf.truck.names import INPUTS, SIGNALS

from ..machine import Bench, Machine, Setting
from . import fast, keys, options, runs
from .analytic import analytic, report_notes
from .comfort import SPEC as COMFORT

HERE = Path(__file__).resolve().parent


def figures(outcomes, out):
    """The truck's report figures (:func:`.figures.figures`), imported when drawn: ``run`` never loads matplotlib."""
    from .figures import figures as draw

    return draw(outcomes, out)


MACHINE = Machine(
    name="truck",
    description="three-body off-road truck of Gupta & Rastogi (seed 002): PID/P rear suspension over a bump or "
    "an ISO 8608 road",
    signals=SIGNALS,
    input_names=INPUTS,
    option_keys=options.KEYS,
    parse_options=options.parse,
    default_sample_rate=options.SAMPLE_RATE,
    inputs=runs.inputs,
    simulate=runs.simulate,
    model_file=runs.model_file,
    world=runs.world,
    sweep_scene=runs.sweep_scene,
    batch_reduced=fast.batch_reduced,
    rollout_full=fast.rollout_full,
    mjcf_files=runs.mjcf_files,
    raw_full=runs.raw_full,
    bench=Bench(
        scenario="truck_rig_60kmh_paper",
        reduced_steps=(2.5e-4,),  # s, beside its own 0.5 ms (1 ms is beyond RK4's stability limit: refused)
        settings=tuple(
            Setting(integrator, dt)
            for integrator, dt in (
                ("euler", 5e-4),
                ("euler", 2.5e-4),
                ("implicitfast", 1e-3),
                ("implicitfast", 5e-4),
                ("implicitfast", 2.5e-4),
                ("rk4", 1e-3),
                ("rk4", 5e-4),
                ("rk4", 2.5e-4),
            )
        ),
        # converged reference: RK4 at 0.1 ms (Euler at a tenth of the MJCF's 1/3 ms is still 0.0066% off, a quarter
        # of the reduced model's own error); bench checks it against RK4 at 0.2 ms
        reference=Setting("rk4", 1e-4),
    ),
    add_run_arguments=runs.add_run_arguments,
    scenario_from_args=runs.scenario_from_args,
    quick=("truck_rig_60kmh_paper", "truck_drive_60kmh_passive"),
    extra_plots=("base_heave", "base_pitch", "susp_defl_rl", "susp_defl_rr", "tyre_load_fl", "tyre_load_rl"),
    expand_sweep=options.expand_sweep,
    figures=figures,
    analytic=analytic,
    report_notes=report_notes,
    foxglove_layout=HERE / "foxglove_layout.json",
    scenario_files=(HERE / "scenarios.toml",),
    comfort=COMFORT,
    drive=keys.spec,
)
