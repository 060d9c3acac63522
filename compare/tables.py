"""Text summaries shared by the terminal and the report: one run's outcome, the check and speed tables
(no plotting here, so that a command that prints needs no plotting library)."""

from __future__ import annotations

from collections.abc import Sequence

from .formatting import pct, size
from .registry import machines
from .results import Check, Outcome


def unit_of(signal: str, default: str = "") -> str:
    """The unit of a signal name of any registered machine, else ``default`` ('' for an analytical check's
    quantity, which has none here)."""
    for machine in machines().values():
        for s in machine.signals:
            if s.name == signal:
                return s.unit
    return default


def with_unit(value: float, signal: str) -> str:
    """``value`` in ``signal``'s unit, e.g. ``'0.0012 m'``."""
    unit = unit_of(signal)
    return f"{value:.3g} {unit}" if unit else f"{value:.3g}"


def print_outcome(outcome: Outcome) -> None:
    """The worst signals of one run, the checks and the speed, for the terminal."""
    s = outcome.scenario
    print(f"scenario {s.name}: {s.description}")
    for name, counts in outcome.counts.items():
        print(f"  {name:9s} " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    for name, sp in outcome.speed().items():
        if name == "ratio":
            spread = f" [{sp['speedup_min']:.1f}-{sp['speedup_max']:.1f}]" if "speedup_min" in sp else ""
            print(f"  speed ratio (fullbody / reduced, whole calls, paired repeats): {sp['speedup']:.1f}x{spread}")
        elif "repeats" in sp:
            log = sp["first_call_log_s"]
            print(
                f"  {name:9s} call {1e3 * sp['wall_time_s']:.3g} ms [{1e3 * sp['wall_min_s']:.3g}-"
                f"{1e3 * sp['wall_max_s']:.3g}] median of {sp['repeats']} warm (CPU {1e3 * sp['cpu_time_s']:.3g} ms, "
                f"inner loop {1e3 * sp['inner_loop_s']:.3g} ms, first call {1e3 * sp['first_call_s']:.3g} ms"
                f"{f' + {1e3 * log:.3g} ms writing the log' if log else ''}), "
                f"{sp['real_time_factor']:.1f}x real time, {sp['steps']} steps, {sp['rhs_calls']} RHS calls"
            )
        else:
            print(
                f"  {name:9s} wall {sp['wall_time_s']:.4f} s, {sp['real_time_factor']:.1f}x real time, "
                f"{sp['steps']} steps, {sp['rhs_calls']} RHS calls"
            )
    for line in outcome.flags:
        print(f"  IMPLAUSIBLE {line}")
    for c in outcome.checks:
        print(
            f"  {'ok  ' if c.passed else 'FAIL'} {c.signal:14s} NRMSE {pct(c.nrmse):>8s} "
            f"{'<=' if c.passed else '>'} {pct(c.tolerance)}"
            + ("" if c.passed else f"  worst miss {with_unit(c.peak_error, c.signal)} at t = {c.worst_t:.3f} s")
        )
    if not outcome.checks and outcome.metrics:
        worst = sorted(outcome.metrics, key=lambda m: -m.nrmse)[:5]
        for m in worst:
            print(
                f"  finding {m.signal:14s} NRMSE {pct(m.nrmse):>8s}  peak error {with_unit(m.peak_error, m.signal)} "
                f"at t = {m.worst_t:.3f} s"
            )


def summary_table(checks: Sequence[Check]) -> str:
    """Markdown table of every check: scenario, signal, NRMSE, peak error (in the signal's unit), tolerance, pass."""
    lines = [
        "| scenario | signal | NRMSE | peak error | worst at (s) | tolerance | pass |",
        "|---|---|---:|---:|---:|---:|:---:|",
    ]
    for c in checks:
        lines.append(
            f"| {c.scenario} | {c.signal} | {pct(c.nrmse)} | {with_unit(c.peak_error, c.signal)} | {c.worst_t:.3f} | "
            f"{pct(c.tolerance)} | {'yes' if c.passed else '**NO**'} |"
        )
    return "\n".join(lines)


def worst_per_scenario(outcomes: Sequence[Outcome]) -> str:
    """One row per scenario: the worst checked signal (compact summary for the terminal and README)."""
    lines = [
        "| scenario | checks | worst signal | NRMSE | tolerance | pass |",
        "|---|---:|---|---:|---:|:---:|",
    ]
    for o in outcomes:
        if o.checks:
            w = max(o.checks, key=lambda c: c.nrmse / c.tolerance)
            lines.append(
                f"| {o.scenario.name} | {len(o.checks)} | {w.signal} | {pct(w.nrmse)} | "
                f"{pct(w.tolerance)} | {'yes' if o.passed else '**NO**'} |"
            )
        elif o.metrics:
            w = max(o.metrics, key=lambda m: m.nrmse)
            lines.append(f"| {o.scenario.name} | finding | {w.signal} | {pct(w.nrmse)} | - | - |")
    return "\n".join(lines)


def all_signals_table(outcome: Outcome) -> str:
    """Every compared signal of one run (checked or not): NRMSE, peak error and when."""
    checked = {c.signal: c for c in outcome.checks}
    lines = ["| signal | NRMSE | peak error | worst at (s) | tolerance |", "|---|---:|---:|---:|---:|"]
    for m in outcome.metrics:
        tol = pct(checked[m.signal].tolerance) if m.signal in checked else "-"
        lines.append(f"| {m.signal} | {pct(m.nrmse)} | {with_unit(m.peak_error, m.signal)} | {m.worst_t:.2f} | {tol} |")
    return "\n".join(lines)


def speed_table(outcomes: Sequence[Outcome]) -> str:
    """Per scenario: each model's size, its whole simulate call (median [min-max] of the warm repeats, ms), its
    inner loop and first call beside it, its real-time factor, and the paired speed ratio full / reduced."""
    lines = [
        "| scenario | reduced size | full size | reduced call (ms) | loop | first call | RTF | full call (ms) | "
        "loop | first call | RTF | speed ratio (paired) |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for o in outcomes:
        sp = o.speed()
        if "ratio" not in sp:
            continue
        red = size(o.counts.get("reduced", {}), ("states", "equations", "operations"))
        full = size(o.counts.get("fullbody", {}), ("dof", "constraint_rows", "constraints", "contacts"))
        cells = [o.scenario.name, red, full]
        for name in ("reduced", "fullbody"):
            m = sp[name]
            spread = f" [{1e3 * m['wall_min_s']:.3g}-{1e3 * m['wall_max_s']:.3g}]" if "wall_min_s" in m else ""
            cells += [
                f"{1e3 * m['wall_time_s']:.3g}{spread}",
                f"{1e3 * m['inner_loop_s']:.3g}" if "inner_loop_s" in m else "-",
                f"{1e3 * m['first_call_s']:.3g}" if "first_call_s" in m else "-",
                f"{m['real_time_factor']:.0f}",
            ]
        r = sp["ratio"]
        cells.append(
            f"{r['speedup']:.1f}" + (f" [{r['speedup_min']:.1f}-{r['speedup_max']:.1f}]" if "speedup_min" in r else "")
        )
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def by_machine(outcomes: Sequence[Outcome]) -> dict[str, list[Outcome]]:
    """Outcomes grouped by machine, in run order."""
    out: dict[str, list[Outcome]] = {}
    for o in outcomes:
        out.setdefault(o.scenario.machine, []).append(o)
    return out
