"""The Markdown validation report with its PNG plots (the tables it shares with the terminal: :mod:`.tables`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from .comfort import section as comfort_section
from .formatting import pct, relpath
from .frontier import Frontier
from .frontier import markdown as frontier_table
from .frontier import plot as plot_frontier
from .outputs import write_text
from .plots import overlay
from .registry import get
from .results import Check, Outcome
from .tables import all_signals_table, by_machine, speed_table, summary_table, worst_per_scenario
from .timing import host


@dataclass(frozen=True)
class Drawn:
    """One machine's drawn part of the report: its paper figures (caption, PNG) and its comfort section's lines."""

    figures: list[tuple[str, Path]]
    comfort: list[str]


def draw_machine(name: str, group: Sequence[Outcome], out: Path) -> Drawn:
    """Draw one machine's paper figures and comfort plot into ``out/plots`` (in a worker process, see
    :mod:`.validate`)."""
    machine, plots = get(name), out / "plots"
    comfort = comfort_section(group, machine.comfort, plots, out, name) if machine.comfort is not None else []
    return Drawn(machine.figures(group, plots), comfort)


def overlay_signals(o: Outcome) -> list[str]:
    """The signals of a scenario's overlay plot: its checked ones, then the machine's extra ones (at most 14)."""
    compared = {m.signal for m in o.metrics}
    wanted = [t.signal for t in o.scenario.tolerances] + list(get(o.scenario.machine).extra_plots)
    return [name for name in dict.fromkeys(wanted) if name in compared][:14]


def draw_overlay(o: Outcome, out: Path) -> Path:
    """Draw a compared scenario's overlay plot as ``out/plots/<scenario>.png`` (in a worker process)."""
    return overlay(o, overlay_signals(o), out / "plots" / f"{o.scenario.name}.png")


def write_report(
    out: Path,
    outcomes: Sequence[Outcome],
    analytic: Sequence[tuple[Check, str]],
    wall: float,
    drawn: Mapping[str, Drawn] | None = None,
    overlays: Mapping[str, Path] | None = None,
    frontiers: Sequence[Frontier] = (),
    jobs: int = 1,
) -> Path:
    """``out/report.md`` with the summary, speed and check tables, paper figures, comfort sections and one section
    per scenario, with its overlay plot where ``overlays`` (scenario name -> PNG) has one.

    ``drawn`` (machine -> :class:`Drawn`) holds what was drawn already; a machine missing from it is drawn here.
    ``jobs``: how many scenarios ran at once (said beside the speed table when more than one).
    """
    plots = out / "plots"
    groups = by_machine(outcomes)
    drawn = {name: (drawn or {}).get(name) or draw_machine(name, group, out) for name, group in groups.items()}
    checks = [c for o in outcomes for c in o.checks] + [c for c, _ in analytic]
    failed = sum(not c.passed for c in checks)
    lines = [
        "# bondbench validation report",
        "",
        f"{len(outcomes)} scenarios, {len(checks)} checks, {failed} failed; the runs took {wall:.0f} s of wall "
        "time (plots and report writing not included).",
        "",
        "## Summary (worst signal of each scenario)",
        "",
        worst_per_scenario(outcomes),
        "",
    ]
    lines += _misses(outcomes)
    if analytic:
        lines += ["## Analytical checks", "", summary_table([c for c, _ in analytic]), ""]
        lines += [f"{note}\n" for _, note in analytic]
    lines += _speed(outcomes, frontiers, out, plots, jobs)
    figures = [f for name in groups for f in drawn[name].figures]
    if figures:
        lines += ["## The paper's figures, both models", ""]
        lines += [f"**{title}**\n\n![{title}]({relpath(p, out)})\n" for title, p in figures]
    for name, group in groups.items():
        lines += get(name).report_notes(group)
        lines += drawn[name].comfort
    lines += ["## Every check", "", summary_table([c for o in outcomes for c in o.checks]), "", "## Overlays", ""]
    for o in outcomes:
        if o.compared:
            lines += _overlay_section(o, out, (overlays or {}).get(o.scenario.name))
    path = out / "report.md"
    write_text(path, "\n".join(lines))
    return path


def _speed(
    outcomes: Sequence[Outcome], frontiers: Sequence[Frontier], out: Path, plots: Path, jobs: int = 1
) -> list[str]:
    """The speed section (every run's timing) and, when measured, each machine's frontier picture and table."""
    lines = [
        "## Speed (measured in the same run)",
        "",
        "Each model's whole simulate call (inputs to signals), warm: run once untimed (its wall time is the "
        '"first call" column: compiles, model build, caches), then timed in interleaved repeats (reduced, full, '
        "reduced, ...); median [min-max] in ms, the model's own inner-loop figure beside it. RTF: simulated "
        "seconds per wall second of the whole call. The ratio is taken repeat by repeat. The machine may be "
        f"shared: {host()}."
        + (
            f" {jobs} scenarios ran at once (`--jobs {jobs}`): every timing shared the cores with the others'."
            if jobs > 1
            else ""
        ),  # fmt: skip
        "",
        speed_table(outcomes),
        "",
    ]
    if frontiers:
        picture = plot_frontier(frontiers, plots / "frontier.png")
        lines += ["## The speed/accuracy frontier", "", f"![frontier]({relpath(picture, out)})", ""]
        lines += [f"{frontier_table(f)}\n" for f in frontiers]
    return lines


def _misses(outcomes: Sequence[Outcome]) -> list[str]:
    """The scenarios that missed a tolerance or left the physically plausible, each with its explanation."""
    missed = [o for o in outcomes if not o.passed]
    if not missed:
        return []
    lines = ["## Misses and why", ""]
    for o in missed:
        bad = ", ".join([f"{c.signal} {pct(c.nrmse)}" for c in o.checks if not c.passed] +
                        [f"implausible: {line}" for line in o.flags])  # fmt: skip
        why = o.scenario.notes or "no explanation recorded for this scenario yet"
        lines += [f"* **{o.scenario.name}** ({bad}): {why}"]
    return lines + [""]


def _overlay_section(o: Outcome, out: Path, picture: Path | None) -> list[str]:
    """One scenario's section: its overlay plot (``picture``, when drawn), notes, log."""
    machine = get(o.scenario.machine)
    if picture is not None:
        image = f"![{o.scenario.name}]({relpath(picture, out)})"
    else:
        command = f"bondbench run {o.scenario.machine} --scenario {o.scenario.name}"
        image = f"*Overlay not drawn (`validate --overlays` draws it): `{command}`, then `bondbench inspect --plot`.*"
    lines = [
        f"### {o.scenario.name}",
        "",
        o.scenario.description,
        "",
        *([f"*Where the reduced model differs:* {o.scenario.notes}", ""] if o.scenario.notes else []),
        image,
        "",
        f"Log: `{relpath(o.log_path, out) if o.log_path else 'not written (--no-logs)'}`",
        "",
    ]
    if machine.every_signal_table:
        lines += ["<details><summary>every signal</summary>", "", all_signals_table(o), "", "</details>", ""]
    return lines
