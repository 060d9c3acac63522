"""``bondbench bench``: speed and accuracy of both models, and of the full model's integrator settings.

Timings are the best of ``repeat`` warm runs (numba and MuJoCo compile outside the timed loop), all in this one
process, so the ratios are comparable even on a shared, noisy machine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bondbench.mjcf.errors import SimulationError

from .harness import full_truck, reduced_truck, truck_wheel_x
from .metrics import compare_signal, resample
from .report import pct
from .scenarios import builtin

TRUCK_SCENARIO = "truck_rig_60kmh_paper"
# Full-model settings compared with the MJCF's own <option> (the default, always listed first):
# (integrator, timestep s).
TRUCK_SETTINGS: tuple[tuple[str, float], ...] = (
    ("euler", 5e-4),
    ("euler", 2.5e-4),
    ("implicitfast", 1e-3),
    ("implicitfast", 5e-4),
    ("implicitfast", 2.5e-4),
    ("rk4", 1e-3),
    ("rk4", 5e-4),
    ("rk4", 2.5e-4),
)


@dataclass
class Row:
    """One benchmarked model setting."""

    label: str
    wall_s: float
    rtf: float
    worst_nrmse: float
    worst_signal: str
    note: str = ""
    passes: bool = False  # every signal within the scenario's tolerance against the reduced model


def best_of(repeat: int, fn):
    """Run ``fn`` ``repeat`` times after one warm-up; return the result with the smallest stats wall time."""
    fn()
    results = [fn() for _ in range(repeat)]
    return min(results, key=lambda r: r.stats.wall_time_s)


def bench(machine: str = "truck", repeat: int = 3, mjcf=None) -> int:
    """Print the speed/accuracy table for ``machine``; exit code 0."""
    if machine == "loader":
        from .loader_runs import bench_loader

        return bench_loader(repeat, mjcf)
    scenario = builtin()[TRUCK_SCENARIO]
    inputs = scenario.truck_inputs(truck_wheel_x())
    model = reduced_truck()

    def run_reduced():
        return model.simulate(inputs, scenario.duration, control=scenario.control, sample_rate=scenario.sample_rate)

    ref = best_of(repeat, run_reduced)
    counts = model.counts()
    rows = [
        Row(
            "reduced bond graph (rk4, %.2g ms)" % (1e3 * ref.stats.timestep_s),
            ref.stats.wall_time_s,
            scenario.duration / ref.stats.wall_time_s,
            0.0,
            "-",
            "reference for this table",
        )
    ]
    default = full_truck("vertical")
    default_key = (default.integrator_name, round(default.timestep, 12))
    others = [s for s in TRUCK_SETTINGS if (s[0], round(s[1], 12)) != default_key]
    for integrator, dt in [(default.integrator_name, default.timestep), *others]:
        is_default = (integrator, round(dt, 12)) == default_key
        label = f"MuJoCo {integrator} {1e3 * dt:.3g} ms" + (" (default)" if is_default else "")
        full = full_truck("vertical", integrator=integrator, timestep=dt)
        try:
            res = best_of(
                repeat,
                lambda f=full: f.simulate(
                    inputs, scenario.duration, control=scenario.control, sample_rate=scenario.sample_rate
                ),
            )
        except SimulationError as err:
            rows.append(Row(label, float("nan"), float("nan"), float("inf"), "-", f"diverged: {err}"))
            continue
        misses = [
            (compare_signal(t.signal, res.t, res.signals[t.signal], resample(ref.t, ref.signals[t.signal], res.t),
                            t.floor), t.nrmse)
            for t in scenario.tolerances
        ]  # fmt: skip
        worst = max((m for m, _ in misses), key=lambda m: m.nrmse)
        passes = all(m.nrmse <= tol for m, tol in misses)
        rtf = scenario.duration / res.stats.wall_time_s
        rows.append(Row(label, res.stats.wall_time_s, rtf, worst.nrmse, worst.signal, passes=passes))
    print(f"bench truck: scenario {TRUCK_SCENARIO} ({scenario.duration:g} s simulated), best of {repeat} warm runs")
    print("reduced model: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    print("full model:    " + ", ".join(f"{k} {v}" for k, v in default.counts().items()))
    print(f"\n{'model / setting':40s} {'wall (s)':>9s} {'RTF':>8s} {'vs reduced':>9s}  worst NRMSE vs reduced")
    for r in rows:
        speed = ref.stats.wall_time_s and r.wall_s / ref.stats.wall_time_s
        print(
            f"{r.label:40s} {r.wall_s:9.4f} {r.rtf:8.0f} {speed:8.1f}x  "
            f"{pct(r.worst_nrmse) if np.isfinite(r.worst_nrmse) else '-':>8s} {r.worst_signal} {r.note}"
        )
    ok = [r for r in rows[1:] if r.passes]
    if ok:
        fastest = max(ok, key=lambda r: r.rtf)
        tolerance = max(t.nrmse for t in scenario.tolerances)
        print(
            f"\nfastest full-model setting within {pct(tolerance)}: {fastest.label} "
            f"({fastest.rtf:.0f}x real time; reduced is {fastest.wall_s / ref.stats.wall_time_s:.0f}x faster)"
        )
    return 0
