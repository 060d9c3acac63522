"""Terminal summaries, the Markdown report and its PNG plots."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .harness import Check, Outcome  # noqa: E402

COLORS = {"fullbody": "tab:blue", "reduced": "tab:orange"}
STYLE = {"fullbody": "-", "reduced": "--"}


def pct(x: float) -> str:
    return f"{100 * x:.3g}%"


def print_outcome(outcome: Outcome) -> None:
    """The worst signals of one run, the checks and the speed, for the terminal."""
    s = outcome.scenario
    print(f"scenario {s.name}: {s.description}")
    for name, counts in outcome.counts.items():
        print(f"  {name:9s} " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    for name, sp in outcome.speed().items():
        if name == "ratio":
            print(f"  speed ratio (fullbody wall / reduced wall): {sp['speedup']:.1f}x")
        else:
            print(
                f"  {name:9s} wall {sp['wall_time_s']:.4f} s, {sp['real_time_factor']:.1f}x real time, "
                f"{sp['steps']} steps, {sp['rhs_calls']} RHS calls"
            )
    for c in outcome.checks:
        print(
            f"  {'ok  ' if c.passed else 'FAIL'} {c.signal:14s} NRMSE {pct(c.nrmse):>8s} <= {pct(c.tolerance)}"
            + ("" if c.passed else f"  worst miss {c.peak_error:.3g} at t = {c.worst_t:.3f} s")
        )
    if not outcome.checks and outcome.metrics:
        worst = sorted(outcome.metrics, key=lambda m: -m.nrmse)[:5]
        for m in worst:
            print(
                f"  finding {m.signal:14s} NRMSE {pct(m.nrmse):>8s}  peak error {m.peak_error:.3g} "
                f"at t = {m.worst_t:.3f} s"
            )


def summary_table(checks: Sequence[Check]) -> str:
    """Markdown table of every check: scenario, signal, NRMSE, peak error, tolerance, pass."""
    lines = [
        "| scenario | signal | NRMSE | peak error | worst at (s) | tolerance | pass |",
        "|---|---|---:|---:|---:|---:|:---:|",
    ]
    for c in checks:
        lines.append(
            f"| {c.scenario} | {c.signal} | {pct(c.nrmse)} | {c.peak_error:.3g} | {c.worst_t:.3f} | "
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


def size(counts: dict[str, int], keys: Sequence[str]) -> str:
    """The model-size figures that matter, e.g. 'states 29, equations 74'."""
    return ", ".join(f"{k} {counts[k]}" for k in keys if k in counts)


def all_signals_table(outcome: Outcome) -> str:
    """Every compared signal of one run (checked or not): NRMSE, peak error and when."""
    checked = {c.signal: c for c in outcome.checks}
    lines = ["| signal | NRMSE | peak error | worst at (s) | tolerance |", "|---|---:|---:|---:|---:|"]
    for m in outcome.metrics:
        tol = pct(checked[m.signal].tolerance) if m.signal in checked else "-"
        lines.append(f"| {m.signal} | {pct(m.nrmse)} | {m.peak_error:.3g} | {m.worst_t:.2f} | {tol} |")
    return "\n".join(lines)


def speed_table(outcomes: Sequence[Outcome]) -> str:
    """States/DOF of each model, wall time, real-time factor and the speed ratio, per scenario."""
    lines = [
        "| scenario | reduced size | full size | reduced wall (s) | reduced RTF | full wall (s) | "
        "full RTF | speed ratio |",
        "|---|---|---|---:|---:|---:|---:|---:|",
    ]
    for o in outcomes:
        sp = o.speed()
        if "ratio" not in sp:
            continue
        red = size(o.counts.get("reduced", {}), ("states", "equations", "operations"))
        full = size(o.counts.get("fullbody", {}), ("dof", "constraint_rows", "constraints", "contacts"))
        lines.append(
            f"| {o.scenario.name} | {red} | {full} | {sp['reduced']['wall_time_s']:.4f} | "
            f"{sp['reduced']['real_time_factor']:.0f} | {sp['fullbody']['wall_time_s']:.4f} | "
            f"{sp['fullbody']['real_time_factor']:.0f} | {sp['ratio']['speedup']:.1f} |"
        )
    return "\n".join(lines)


def overlay(outcome: Outcome, signals: Sequence[str], path: Path, title: str = "", dpi: int = 50) -> Path:
    """Both models' values of ``signals`` against time, one small axis per signal (two columns), as a PNG."""
    ncols = 2 if len(signals) > 3 else 1
    nrows = -(-len(signals) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 1.5 * nrows + 0.7), sharex=True, squeeze=False)
    for ax, name in zip(axes.flat, signals, strict=False):
        for model, result in outcome.results.items():
            if name in result.signals:
                ax.plot(result.t, result.signals[name], STYLE[model], color=COLORS[model], lw=1.1, label=model)
        ax.set_title(name, fontsize=7, pad=2)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=6)
    for ax in list(axes.flat)[len(signals) :]:
        ax.set_visible(False)
    axes[0, 0].legend(fontsize=6, loc="best")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)", fontsize=7)
    fig.suptitle(title or outcome.scenario.name, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def relpath(path: Path, start: Path) -> str:
    return os.path.relpath(path, start).replace(os.sep, "/")


def paper_figures(outcomes: Sequence[Outcome], out: Path) -> list[tuple[str, Path]]:
    """Seed 002 Figs. 8-19 for both models: rear deflection (PID left, P right) per speed, left-rear force,
    peak deflection and peak force against speed."""
    runs = sorted(
        (
            o
            for o in outcomes
            if o.scenario.machine == "truck"
            and o.scenario.rig == "vertical"
            and o.scenario.control == "paper"
            and o.scenario.bump_length == 1.0
            and len(o.results) == 2
        ),
        key=lambda o: o.scenario.speed_kmh,
    )
    if not runs:
        return []
    figs: list[tuple[str, Path]] = []
    fig, axes = plt.subplots(len(runs), 2, figsize=(9, 1.7 * len(runs) + 0.6), squeeze=False)
    for row, o in enumerate(runs):
        for model, r in o.results.items():
            axes[row, 0].plot(
                r.t,
                1e3 * r.signals["susp_defl_rl"],
                STYLE[model],
                color="tab:green",
                lw=1,
                label=f"{model} PID (rl)",
            )
            axes[row, 0].plot(
                r.t,
                1e3 * r.signals["susp_defl_rr"],
                STYLE[model],
                color="tab:red",
                lw=1,
                label=f"{model} P (rr)",
            )
            axes[row, 1].plot(
                r.t, 1e-3 * r.signals["susp_force_rl"], STYLE[model], color=COLORS[model], lw=1, label=model
            )
        axes[row, 0].set_ylabel(f"{o.scenario.speed_kmh:g} km/h\ndefl (mm)", fontsize=7)
        axes[row, 1].set_ylabel("force rl (kN)", fontsize=7)
        for ax in axes[row]:
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=6)
    axes[0, 0].legend(fontsize=6, ncol=2)
    axes[0, 1].legend(fontsize=6)
    axes[-1, 0].set_xlabel("t (s)", fontsize=7)
    axes[-1, 1].set_xlabel("t (s)", fontsize=7)
    fig.suptitle(
        "Rear suspension deflection, PID left-rear vs P right-rear; left-rear suspension force (seed 002 Figs. 8-17)",
        fontsize=8,
    )
    fig.tight_layout()
    path = out / "truck_rear_deflection_force.png"
    fig.savefig(path, dpi=72)
    plt.close(fig)
    figs.append(("Rear suspension deflection and left-rear force against time", path))

    speeds = [o.scenario.speed_kmh for o in runs]
    fig, axes = plt.subplots(1, 2, figsize=(9, 3))
    for model in ("fullbody", "reduced"):
        for sig, color, label in (
            ("susp_defl_rl", "tab:green", "PID (rl)"),
            ("susp_defl_rr", "tab:red", "P (rr)"),
        ):
            peaks = [1e3 * np.max(np.abs(o.results[model].signals[sig])) for o in runs]
            axes[0].plot(speeds, peaks, STYLE[model], marker="o", color=color, label=f"{model} {label}")
        static = [o.results[model].signals["susp_force_rl"][0] for o in runs]
        peaks = [
            1e-3 * np.max(np.abs(o.results[model].signals["susp_force_rl"] - f0))
            for o, f0 in zip(runs, static, strict=True)
        ]
        axes[1].plot(speeds, peaks, STYLE[model], marker="o", color=COLORS[model], label=model)
    axes[0].set_ylabel("peak rear deflection (mm)", fontsize=8)
    axes[1].set_ylabel("peak dynamic force, rl (kN)", fontsize=8)
    for ax in axes:
        ax.set_xlabel("speed (km/h)", fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.tick_params(labelsize=7)
    fig.suptitle("Peak deflection and force against speed (seed 002 Figs. 18-19)", fontsize=8)
    fig.tight_layout()
    path = out / "truck_peaks_vs_speed.png"
    fig.savefig(path, dpi=72)
    plt.close(fig)
    figs.append(("Peak deflection and force against speed", path))
    return figs
