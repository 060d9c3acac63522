"""The validation suite: every built-in scenario on both models, analytical checks, one report, exit 0/1."""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from bondbench.mjcf.errors import BondbenchError

from .harness import Check, Outcome, full_truck, reduced_truck, run
from .report import all_signals_table, paper_figures, pct, relpath, speed_table, summary_table, worst_per_scenario
from .report import overlay as overlay_plot
from .scenarios import Scenario, analytic_tolerance, builtin, resolve

# Besides the checked signals, each overlay plot shows these (what the reduced model gives up, in pictures).
EXTRA_PLOTS = {
    "truck": ("base_heave", "base_pitch", "susp_defl_rl", "susp_defl_rr", "tyre_load_fl", "tyre_load_rl"),
    "loader": ("heave", "pitch", "roll", "axle_roll", "artic", "boom_angle", "bucket_angle", "load_x"),
}
QUICK = (  # one scenario per family
    "truck_rig_60kmh_paper",
    "truck_drive_60kmh_passive",
    "loader_static",
    "loader_bump_rear_left",
    "loader_raise_unload",
    "loader_turn",
)


class ReportError(BondbenchError):
    """The report directory cannot be written."""


def select(machines: Sequence[str] | None, names: Sequence[str] | None, quick: bool) -> list[Scenario]:
    """The scenarios a validate call runs, in registry order."""
    if names:
        chosen = [s for name in names for s in resolve(name)]
    else:
        chosen = list(builtin().values())
        if quick:
            chosen = [s for s in chosen if s.name in QUICK]
    if machines:
        chosen = [s for s in chosen if s.machine in machines]
    return chosen


# Seed 000's figures: (scenario, signals, caption); each drawn for both models from that scenario's run.
LOADER_FIGURES = (
    (
        "loader_bump_rear_left",
        ("axle_roll", "tyre_defl_rl", "tyre_defl_rr", "heave"),
        "Seed 000 Figs. 12-13: a bump under one rear wheel - the axle rolls, the rear wheels move oppositely, the "
        "machine heaves by the wheels' average",
    ),
    (
        "loader_own_weight",
        ("axle_roll", "roll"),
        "Seed 000 Fig. 14: the machine's own weight rolls the axle by nothing",
    ),
    (
        "loader_raise_unload",
        ("pitch", "tyre_defl_fl", "tyre_defl_rl", "boom_angle"),
        "Seed 000 Fig. 19: raise the loaded bucket, unload it - the chassis pitches and settles at a new angle, "
        "front and rear tyre deformations differ",
    ),
)


def loader_figures(outcomes: Sequence[Outcome], out: Path) -> list[tuple[str, Path]]:
    """The loader paper's figures, for both models, from the scenarios that reproduce them."""
    runs = {o.scenario.name: o for o in outcomes if len(o.results) == 2}
    figures = []
    for name, signals, caption in LOADER_FIGURES:
        if name in runs:
            path = overlay_plot(
                runs[name], signals, out / f"paper_{name}.png", title=caption.split(":")[0] + f" ({name})"
            )
            figures.append((caption, path))
    return figures


def warm_up(scenarios: Sequence[Scenario], mjcf: Path | None) -> None:
    """Run each machine's first scenario once, untimed and unlogged, so that one-off work (numba compiles,
    MJCF compiles, settling) does not count in the first scenario's speed figures."""
    seen = set()
    for scenario in scenarios:
        if scenario.machine not in seen:
            seen.add(scenario.machine)
            print(f"warming up the {scenario.machine} models ...", flush=True)
            run(
                replace(scenario, duration=min(scenario.duration, 0.5)),
                mjcf=mjcf if scenario.machine == "loader" else None,
            )


def match_eigenvalues(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Relative distance of each eigenvalue in ``a`` to its nearest unused one in ``b`` (both in 1/s)."""
    remaining = list(b)
    errors = []
    for lam in sorted(a, key=abs):
        j = int(np.argmin([abs(lam - mu) for mu in remaining]))
        errors.append(abs(lam - remaining.pop(j)) / abs(lam))
    return np.array(errors)


def truck_analytic() -> tuple[list[Check], str]:
    """Natural frequencies of the two truck models (passive linearisation) must agree within 1%."""
    tolerance = analytic_tolerance("truck", "eigenvalues")
    red = reduced_truck().eigenvalues()
    full = full_truck("vertical").eigenvalues()
    scale = max(np.max(np.abs(red)), 1.0)
    red = red[np.abs(red) > 1e-8 * scale]
    full = full[np.abs(full) > 1e-8 * scale]
    errors = match_eigenvalues(full, red)
    worst = int(np.argmax(errors))
    lam = sorted(full, key=abs)[worst]
    check = Check("truck_eigenvalues", "eigenvalues", float(np.max(errors)), tolerance, float(np.max(errors)), 0.0)
    osc = sorted({round(abs(x.imag) / (2 * np.pi), 4) for x in full if abs(x.imag) > 1e-6})
    text = (
        f"{len(full)} non-zero eigenvalues of the full model's linearisation (mjd_transitionFD) matched to "
        f"the reduced model's {len(red)}: worst relative distance {pct(check.nrmse)} (at "
        f"lambda = {lam.real:.4g}{lam.imag:+.4g}j 1/s), tolerance {pct(tolerance)}.\n"
        f"Damped natural frequencies of the full model (Hz): {', '.join(f'{f:g}' for f in osc)}."
    )
    return [check], text


def validate(
    machines: Sequence[str] | None = None,
    names: Sequence[str] | None = None,
    quick: bool = False,
    report_dir: Path = Path("report"),
    mjcf: Path | None = None,
    logs: bool = True,
) -> int:
    """Run the suite, write ``report_dir/report.md`` with plots and MCAP logs; 0 if everything passed."""
    scenarios = select(machines, names, quick)
    if not scenarios:
        raise BondbenchError("no scenario matches the given --machine/--scenario")
    log_dir, plots = report_dir / "logs", report_dir / "plots"
    try:
        if logs:
            log_dir.mkdir(parents=True, exist_ok=True)
        plots.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ReportError(f"{report_dir}: cannot create the report directory ({err.strerror})") from None
    outcomes: list[Outcome] = []
    started = time.perf_counter()
    warm_up(scenarios, mjcf)
    for i, scenario in enumerate(scenarios, start=1):
        t0 = time.perf_counter()
        outcome = run(
            scenario,
            log=log_dir / f"{scenario.name}.mcap" if logs else None,
            mjcf=mjcf if scenario.machine == "loader" else None,
        )
        outcomes.append(outcome)
        if outcome.checks:
            worst = max(outcome.checks, key=lambda c: c.nrmse / c.tolerance)
            status = f"{'ok  ' if outcome.passed else 'FAIL'} worst {worst.signal} {pct(worst.nrmse)}"
        else:
            worst_m = max(outcome.metrics, key=lambda m: m.nrmse)
            status = f"finding: worst {worst_m.signal} {pct(worst_m.nrmse)}"
        print(
            f"[{i}/{len(scenarios)}] {scenario.name:36s} {status}  ({time.perf_counter() - t0:.1f} s)",
            flush=True,
        )
    analytic: list[Check] = []
    notes: list[str] = []
    if any(s.machine == "truck" for s in scenarios):
        checks, text = truck_analytic()
        analytic += checks
        notes.append(text)
    all_checks = [c for o in outcomes for c in o.checks] + analytic
    failed = [c for c in all_checks if not c.passed]
    write_report(report_dir, outcomes, analytic, notes, time.perf_counter() - started)
    print()
    print(worst_per_scenario(outcomes))
    for c in analytic:
        print(f"{c.scenario}: {pct(c.nrmse)} <= {pct(c.tolerance)}: {'ok' if c.passed else 'FAIL'}")
    print(f"\n{len(all_checks) - len(failed)} of {len(all_checks)} checks passed; report: {report_dir / 'report.md'}")
    for c in failed:
        print(
            f"FAIL {c.scenario} {c.signal}: NRMSE {pct(c.nrmse)} > {pct(c.tolerance)}, worst miss "
            f"{c.peak_error:.3g} at t = {c.worst_t:.3f} s",
            file=sys.stderr,
        )
    return 1 if failed else 0


DRIVE_NOTE = """The drive-over scenarios run the full model with the tyres touching a half-sine bump through contact
while the road under the fixed truck moves at V; the reduced model keeps the paper's point-follower road
(the road height at one point under each tyre). A tyre of 0.6 m radius rolling over a 1 m bump touches it
before and after the point follower would and rounds off the profile (geometric enveloping), and the contact
tyre can lose contact where the linear spring would pull. The NRMSE of these rows is the cost of the
point-follower simplification, not a defect of either model: it is reported, never checked."""


def write_report(
    out: Path, outcomes: Sequence[Outcome], analytic: Sequence[Check], notes: Sequence[str], wall: float
) -> Path:
    """``out/report.md`` with the summary, speed and check tables, paper figures and overlay plots."""
    plots = out / "plots"
    lines = ["# bondbench validation report", ""]
    checks = [c for o in outcomes for c in o.checks] + list(analytic)
    failed = sum(not c.passed for c in checks)
    lines += [
        f"{len(outcomes)} scenarios, {len(checks)} checks, {failed} failed; the runs took {wall:.0f} s of wall "
        "time (plots and report writing not included).",
        "",
        "## Summary (worst signal of each scenario)",
        "",
        worst_per_scenario(outcomes),
        "",
    ]
    missed = [o for o in outcomes if not o.passed]
    if missed:
        lines += ["## Misses and why", ""]
        for o in missed:
            bad = ", ".join(f"{c.signal} {pct(c.nrmse)}" for c in o.checks if not c.passed)
            why = o.scenario.notes or "no explanation recorded for this scenario yet"
            lines += [f"* **{o.scenario.name}** ({bad}): {why}"]
        lines += [""]
    if analytic:
        lines += ["## Analytical checks", "", summary_table(analytic), ""] + [f"{n}\n" for n in notes]
    lines += [
        "## Speed (measured in the same run)",
        "",
        "RTF: simulated seconds per wall-clock second of the model's own integration loop.",
        "",
        speed_table(outcomes),
        "",
    ]
    figures = paper_figures(outcomes, plots) + loader_figures(outcomes, plots)
    if figures:
        lines += ["## The paper's figures, both models", ""]
        lines += [f"**{title}**\n\n![{title}]({relpath(p, out)})\n" for title, p in figures]
    if any(not o.scenario.checked for o in outcomes):
        lines += ["## Drive-over: what the point-follower road costs", "", DRIVE_NOTE, ""]
    lines += [
        "## Every check",
        "",
        summary_table([c for o in outcomes for c in o.checks]),
        "",
        "## Overlays",
        "",
    ]
    for o in outcomes:
        if len(o.results) < 2:
            continue
        compared = {m.signal for m in o.metrics}
        wanted = [t.signal for t in o.scenario.tolerances] + list(EXTRA_PLOTS[o.scenario.machine])
        signals = [name for name in dict.fromkeys(wanted) if name in compared][:14]
        path = overlay_plot(o, signals, plots / f"{o.scenario.name}.png")
        lines += [
            f"### {o.scenario.name}",
            "",
            o.scenario.description,
            "",
            *([f"*Where the reduced model differs:* {o.scenario.notes}", ""] if o.scenario.notes else []),
            f"![{o.scenario.name}]({relpath(path, out)})",
            "",
            f"Log: `{relpath(o.log_path, out) if o.log_path else 'not written (--no-logs)'}`",
            "",
        ]
        if o.scenario.machine == "loader":
            lines += ["<details><summary>every signal</summary>", "", all_signals_table(o), "", "</details>", ""]
    path = out / "report.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path
