"""``bondbench bench``: the speed/accuracy frontier of a machine's models on its bench scenario.

Every model and setting is a point: the reduced bond graph, the full model at the MJCF's own settings, and every
full-model integrator and timestep of the machine's ``Bench``. Cost is the wall time of the whole ``simulate``
call per simulated second (median of interleaved warm repeats, :mod:`.timing`); error is the worst NRMSE over the
scenario's checked signals against a converged reference of the full model (``Bench.reference``, itself checked
against the same integrator at twice its step), so the reduced model has an error of its own too. All in one
process, so the ratios are comparable even on a shared, noisy machine.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.results import SimResult

from .formatting import pct, size
from .frontier import CONVERGED, Frontier, Point, markdown, pareto, plot, write_csv
from .machine import Machine, Setting
from .metrics import compare_signal, resample
from .registry import builtin, get, machines
from .scenarios import Scenario
from .timing import CallTiming, Spread, first_calls, host, paired_ratio, repeat_calls

SIZE_KEYS = ("states", "equations", "operations", "dof", "constraint_rows", "contacts")
REPEAT = 5  # interleaved timed repeats per setting (after one untimed first call)
INTEGRATORS = ("euler", "implicit", "implicitfast", "rk4")  # what --setting accepts (MuJoCo's fixed-step ones)


class BenchError(BondbenchError):
    """A bench that cannot give honest figures (e.g. its reference diverged)."""


def _label(model: str, res: SimResult, default: bool, variant: str | None = None) -> str:
    dt = f"{1e3 * res.stats.timestep_s:.3g} ms"
    if model == "reduced":
        return f"reduced bond graph {res.stats.integrator} {dt}" + (f" ({variant})" if variant else "")
    return f"MuJoCo {res.stats.integrator} {dt}" + (" (default)" if default else "")


def _setting_label(setting: Setting) -> str:
    dt = f"{1e3 * setting.timestep:.3g} ms" if setting.timestep else "MJCF step"
    return f"MuJoCo {setting.integrator or 'MJCF integrator'} {dt}"


def error_against(scenario: Scenario, res: SimResult, ref: SimResult) -> tuple[float, str, bool]:
    """Worst NRMSE of ``res`` over the scenario's checked signals against ``ref`` (normalised by ``ref``'s range),
    that signal, and whether every signal is within its tolerance."""
    misses = [
        (compare_signal(t.signal, res.t, resample(ref.t, ref.signals[t.signal], res.t), res.signals[t.signal],
                        t.floor), t.nrmse)
        for t in scenario.tolerances
    ]  # fmt: skip
    worst = max((m for m, _ in misses), key=lambda m: m.nrmse)
    return worst.nrmse, worst.signal, all(m.nrmse <= tol for m, tol in misses)


def measure(
    machine: Machine,
    scenario: Scenario,
    repeat: int = REPEAT,
    mjcf: Path | None = None,
    settings: tuple[Setting, ...] | None = None,
    reduced: str | None = None,
) -> Frontier:
    """Time every setting (interleaved, :mod:`.timing`) and measure its error against the converged reference.

    ``settings`` replaces the machine's bench settings; ``reduced`` picks the reduced variant (None: the
    machine's default). A setting that diverges is a point marked diverged.
    """
    variant = machine.variant(reduced)

    def call(model: str, setting: Setting | None = None):
        return lambda: machine.simulate(scenario, model, mjcf, setting, poses=False)  # poses: only for the 3D view

    calls = {"reduced": call("reduced", Setting(reduced=variant)), "default": call("fullbody")}
    # every other reduced variant is a point of its own (the simplifications' price on the frontier)
    calls |= {f"reduced {v}": call("reduced", Setting(reduced=v)) for v in machine.variants if v != variant}
    calls |= {f"reduced step {dt:g}": call("reduced", Setting(reduced=variant, reduced_step=dt))
              for dt in machine.bench.reduced_steps}  # fmt: skip
    results, first, failed = first_calls(calls)
    if failed:
        raise BenchError(
            f"bench {machine.name}: the {next(iter(failed))} model diverged: {next(iter(failed.values()))}"
        )
    default = results["default"][0].stats
    own = (default.integrator, round(default.timestep_s, 12))
    extra = {}
    for setting in machine.bench.settings if settings is None else settings:
        key = (setting.integrator or default.integrator, round(setting.timestep or default.timestep_s, 12))
        if key != own and key not in extra:
            extra[key] = setting
    by_key = {f"{k[0]} {k[1]:g}": s for k, s in extra.items()}
    setting_calls = {k: call("fullbody", s) for k, s in by_key.items()}
    more, more_first, failed = first_calls(setting_calls)
    results |= more
    first |= more_first
    calls |= {k: c for k, c in setting_calls.items() if k in more}
    timed = repeat_calls(calls, repeat, lambda r: r[0].stats.wall_time_s)
    timings = {k: CallTiming(first[k], tuple(w), tuple(c), tuple(i)) for k, (w, c, i) in timed.items()}

    ref, ref_error = _reference(machine, scenario, mjcf, default.timestep_s)

    points = []
    for key, (res, _) in results.items():
        model = "reduced" if key.startswith("reduced") else "fullbody"
        which = key.removeprefix("reduced ") if key.startswith("reduced ") and "step" not in key else variant
        p = Point(_label(model, res, key == "default", which), model, res.stats.integrator,
                  res.stats.timestep_s, key in ("reduced", "default"), scenario.duration, timings[key])  # fmt: skip
        p.error, p.worst_signal, p.passes = error_against(scenario, res, ref)
        p.ratio = paired_ratio(timings[key], timings["reduced"])
        points.append(p)
    for key, err in failed.items():
        s = by_key[key]
        points.append(Point(_setting_label(replace(s, integrator=s.integrator or default.integrator)), "fullbody",
                            s.integrator or default.integrator, s.timestep or default.timestep_s, False,
                            scenario.duration, diverged=str(err)))  # fmt: skip
    pareto(points)
    counts = {"reduced": results["reduced"][1], "fullbody": results["default"][1]}
    return Frontier(machine.name, scenario, repeat, _label("fullbody", ref, False), ref_error, points, counts, host())


def _reference(machine: Machine, scenario: Scenario, mjcf: Path | None, own_step: float) -> tuple[SimResult, float]:
    """The converged full-model run every error is measured against, and its own error: its distance from the
    same integrator at twice its step (the machine's ``Bench.reference``, or its MJCF integrator at a tenth of
    ``own_step`` s)."""
    ref_setting = machine.bench.reference or Setting(None, own_step / 10)
    try:
        ref = machine.simulate(scenario, "fullbody", mjcf, ref_setting, poses=False)[0]
        coarse_setting = replace(ref_setting, timestep=2 * ref.stats.timestep_s)
        coarse = machine.simulate(scenario, "fullbody", mjcf, coarse_setting, poses=False)[0]
    except BondbenchError as err:
        raise BenchError(f"bench {machine.name}: the reference {_setting_label(ref_setting)} failed: {err}") from None
    return ref, error_against(scenario, coarse, ref)[0]


@dataclass(frozen=True)
class Overhead:
    """The full model's driver (its whole ``simulate`` call at the MJCF's settings, no poses) against the bare
    MuJoCo steps of the same run (``Machine.raw_full``), timed interleaved: ``how`` says what the bare steps are."""

    machine: str
    how: str
    driver: CallTiming
    raw: CallTiming

    @property
    def whole(self) -> Spread:
        """Whole call over bare steps, repeat by repeat."""
        return paired_ratio(self.driver, self.raw)

    @property
    def loop(self) -> Spread:
        """The driver's own stepping loop (its RunStats wall time) over bare steps, repeat by repeat."""
        return Spread.of([a / max(b, 1e-12) for a, b in zip(self.driver.inner_s, self.raw.wall_s, strict=True)])

    @property
    def cpu(self) -> Spread:
        """Whole call over bare steps in process CPU time, repeat by repeat (steadier on a shared machine)."""
        return Spread.of([a / max(b, 1e-12) for a, b in zip(self.driver.cpu_s, self.raw.cpu_s, strict=True)])

    def text(self) -> str:
        return (f"driver overhead ({self.machine}, full model at the MJCF's settings): whole simulate call "
                f"{self.whole.text('.3g')}x the bare MuJoCo steps ({self.how}; CPU time {self.cpu.text('.3g')}x), "
                f"its stepping loop {self.loop.text('.3g')}x (paired over {self.raw.repeats} interleaved "
                "repeats)")  # fmt: skip


def driver_overhead(machine: Machine, scenario: Scenario, repeat: int = REPEAT, mjcf: Path | None = None
                    ) -> Overhead | None:  # fmt: skip
    """Time the full model's driver against its bare MuJoCo steps on ``scenario`` (None: the machine has no
    ``raw_full``)."""
    if machine.raw_full is None:
        return None
    bare = machine.raw_full(scenario, mjcf)
    calls = {"driver": lambda: machine.simulate(scenario, "fullbody", mjcf, None, poses=False), "raw": bare}
    _, first, failed = first_calls(calls)
    if failed:
        raise BenchError(f"bench {machine.name}: the full model diverged: {next(iter(failed.values()))}")
    timed = repeat_calls(calls, repeat, lambda r: r[0].stats.wall_time_s if isinstance(r, tuple) else r)
    t = {k: CallTiming(first[k], tuple(w), tuple(c), tuple(i)) for k, (w, c, i) in timed.items()}
    return Overhead(machine.name, getattr(bare, "how", "bare steps"), t["driver"], t["raw"])


def print_frontier(f: Frontier) -> None:
    """The frontier of one machine for the terminal: every point, the reference and the headline ratios."""
    print(f"bench {f.machine}: scenario {f.scenario.name} ({f.scenario.duration:g} s simulated); each setting's "
          f"whole simulate call run once untimed, then {f.repeat} interleaved warm repeats")  # fmt: skip
    print(f"machine: {f.host}")
    verdict = "converged" if f.converged else f"NOT converged: above {CONVERGED:g} x the smallest error below"
    print(f"errors against {f.reference} (the converged reference); its own error, against the same at twice its "
          f"step: {pct(f.reference_error)} ({verdict})")  # fmt: skip
    print(f"reduced model: {size(f.counts.get('reduced', {}), SIZE_KEYS)}")
    print(f"full model:    {size(f.counts.get('fullbody', {}), SIZE_KEYS)}")
    print(f"\n{'model / setting':36s} {'ms per sim s [min-max]':>24s} {'RTF':>6s} {'CPU':>6s} {'loop':>6s} "
          f"{'first':>7s} {'x reduced':>9s} {'error':>8s}  worst signal")  # fmt: skip
    for p in f.points:
        if not p.ok:
            print(f"{p.label:36s} diverged: {p.diverged}")
            continue
        assert p.timing is not None and p.ratio is not None
        c, per = p.cost.scaled(1e3), 1e3 / p.duration
        flags = " ".join(w for w, on in (("pareto", p.pareto), ("within tolerance", p.passes)) if on)
        print(
            f"{p.label:36s} {c.text():>24s} {1e3 / c.median:6.0f} {per * p.timing.cpu.median:6.3g} "
            f"{per * p.timing.inner.median:6.3g} {1e3 * p.timing.first_s:5.0f}ms {p.ratio.median:8.3g}x "
            f"{pct(p.error):>8s}  {p.worst_signal} {flags}"
        )
    red, full = f.point("reduced"), f.point("fullbody")
    assert full.ratio is not None
    print("\ncost: ms of wall time per simulated second (whole call); CPU, loop (the model's own inner-loop "
          "figure) and first call (compiles, model build) beside it")  # fmt: skip
    print(f"speed ratio, full (default) / reduced: {full.ratio.text('.3g')}x (paired over {f.repeat} repeats)")
    print(f"reduced model's error against the converged full model: {pct(red.error)} ({red.worst_signal}); "
          f"the default full model's: {pct(full.error)} ({full.worst_signal})")  # fmt: skip
    ok = [p for p in f.points if p.ok and p.model == "fullbody" and p.passes]
    if ok:
        fastest = min(ok, key=lambda p: p.cost.median)
        assert fastest.ratio is not None
        tolerance = max(t.nrmse for t in f.scenario.tolerances)
        print(f"fastest full-model setting within the scenario's tolerances (up to {pct(tolerance)}): "
              f"{fastest.label} ({1 / fastest.cost.median:.0f}x real time; the reduced model is "
              f"{fastest.ratio.text('.3g')}x faster)")  # fmt: skip


def _setting(text: str) -> Setting:
    """``INTEGRATOR:MS`` (e.g. ``rk4:0.5``), or ``:MS`` to keep the MJCF's integrator."""
    integrator, sep, ms = text.partition(":")
    if not sep or (integrator and integrator not in INTEGRATORS):
        raise argparse.ArgumentTypeError(f"{text!r}: want INTEGRATOR:MS with INTEGRATOR one of {', '.join(INTEGRATORS)}"
                                         " (or empty for the MJCF's), e.g. rk4:0.5")  # fmt: skip
    try:
        dt = float(ms) * 1e-3
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: the timestep {ms!r} (ms) is not a number") from None
    if not (np.isfinite(dt) and dt > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: the timestep must be > 0 ms")
    return Setting(integrator or None, dt)


def add_parser(sub: argparse._SubParsersAction, mjcf_type=Path, variants: list[str] | None = None) -> None:
    """The ``bench`` subcommand and its options (``mjcf_type`` checks ``--mjcf``; ``variants``: the reduced
    variants ``--reduced`` accepts)."""
    p = sub.add_parser("bench", help="the speed/accuracy frontier of the models and integrator settings")
    p.add_argument("--machine", choices=list(machines()), action="append", help="only this machine (default: all)")
    p.add_argument("--repeat", type=int, default=REPEAT, help=f"interleaved timed repeats (default {REPEAT})")
    p.add_argument("--mjcf", type=mjcf_type, help="benchmark your own MJCF (with --machine)")
    p.add_argument("--setting", type=_setting, action="append", metavar="INTEGRATOR:MS",
                   help="a full-model setting instead of the machine's list (repeatable), e.g. rk4:0.5")  # fmt: skip
    p.add_argument("--duration", type=float, help="s: bench only the first part of the scenario")
    p.add_argument("--csv", type=Path, help="write the frontier table (one row per point) to this CSV file")
    p.add_argument("--plot", type=Path, help="write the frontier picture (error against cost) to this PNG")
    p.add_argument("--markdown", action="store_true", help="print the frontier as Markdown tables (for the README)")
    if variants:
        p.add_argument("--reduced", choices=variants, help="reduced model variant (default: each machine's own)")
    p.add_argument("--drive", action="store_true", help="the real-time targets of `bondbench drive` instead: paced "
                   "sessions of --duration s (default 60) and the reduced env step")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """``bondbench bench``: measure each chosen machine, print, and write the CSV/PNG asked for; exit code 0."""
    if args.repeat < 1:
        raise BenchError(f"--repeat must be >= 1, got {args.repeat}")
    if args.duration is not None and not (np.isfinite(args.duration) and args.duration > 0):
        raise BenchError(f"--duration must be > 0 s, got {args.duration:g}")
    for out in (args.csv, args.plot):
        if out is not None and not out.parent.exists():
            raise BenchError(f"{out.parent} does not exist (for {out})")
    frontiers = []
    for i, name in enumerate(args.machine or list(machines())):
        machine = get(name)
        scenario = builtin()[machine.bench.scenario]
        if args.duration is not None:
            scenario = replace(scenario, duration=min(scenario.duration, args.duration))
        variant = getattr(args, "reduced", None)
        variant = variant if variant in machine.variants else None
        f = measure(machine, scenario, args.repeat, args.mjcf, tuple(args.setting) if args.setting else None, variant)
        frontiers.append(f)
        overhead = driver_overhead(machine, scenario, args.repeat, args.mjcf)
        if i:
            print()
        if args.markdown:
            print(markdown(f))
        else:
            print_frontier(f)
        if overhead is not None:
            print(f"\n{overhead.text()}")
    if args.csv is not None:
        print(f"\nwrote {write_csv(frontiers, args.csv)}")
    if args.plot is not None:
        print(f"wrote {plot(frontiers, args.plot)}")
    return 0
