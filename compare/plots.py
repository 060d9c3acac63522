"""Plots both models share: one colour and one line style per model, page-sized figures at a readable dpi, axis
labels with units, the error trace (reduced minus full) under every overlay, and axis limits floored at the
signal family's nominal size so that numerical noise is never blown up into an apparent motion.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from .metrics import resample
from .registry import get
from .results import MODELS, REFERENCE, Outcome
from .scenarios import ScenarioError, floor_for

if TYPE_CHECKING:
    import matplotlib.pyplot as plt
    from matplotlib.axes import Axes

DPI = 150  # dots per inch of every saved figure
PAGE_WIDTH_IN = 7.0  # inches: a figure fits an A4/letter page's text width
FONT_SIZE = 8  # points: tick labels are FONT_SIZE - 1
COLORS = {"fullbody": "tab:blue", "reduced": "tab:orange"}
STYLE = {"fullbody": "-", "reduced": "--"}
MARKERS = {"fullbody": "o", "reduced": "s"}
LABELS = {"fullbody": "full (MuJoCo)", "reduced": "reduced (bond graph)"}
ERROR_COLOR = "tab:red"
ERROR_LABEL = "reduced - full"
# The error axis spans at least this fraction of the family's nominal floor: an error below it is noise.
ERROR_FLOOR_FRACTION = 1e-3


@cache
def pyplot() -> ModuleType:
    """``matplotlib.pyplot`` on the Agg backend, imported on first use: commands that draw nothing (``bondbench
    run``) never load matplotlib."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot

    return matplotlib.pyplot


def __getattr__(name: str) -> ModuleType:
    """``plots.plt``: :func:`pyplot`, for the figure modules that draw with it."""
    if name == "plt":
        return pyplot()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def units(outcome: Outcome) -> dict[str, str]:
    """Unit of each signal of ``outcome``'s machine (from its signal list)."""
    return {s.name: s.unit for s in get(outcome.scenario.machine).signals}


def nominal(signal: str) -> float:
    """The signal family's nominal size (SI units; 0 for a signal of no family, whose axis then autoscales)."""
    try:
        return floor_for(signal)
    except ScenarioError:
        return 0.0


def floor_limits(ax: Axes, values: Sequence[np.ndarray], span: float) -> None:
    """Y limits of ``ax``: the data's, widened about its middle to at least ``span`` (the nominal size)."""
    finite = [np.asarray(v, dtype=float) for v in values if np.size(v)]
    if not finite or span <= 0:
        return
    lo = min(float(np.nanmin(v)) for v in finite)
    hi = max(float(np.nanmax(v)) for v in finite)
    if hi - lo < span:
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.5 * span, mid + 0.5 * span
    pad = 0.05 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)


def style(ax: Axes) -> None:
    """Grid and tick label size every bondbench axis shares."""
    ax.grid(alpha=0.3)
    ax.tick_params(labelsize=FONT_SIZE - 1)
    ax.yaxis.get_offset_text().set_fontsize(FONT_SIZE - 1)


def save(fig: plt.Figure, path: Path) -> Path:
    """Lay out ``fig``, write it as a PNG at :data:`DPI` and close it."""
    fig.savefig(path, dpi=DPI)
    pyplot().close(fig)
    return path


def error_trace(outcome: Outcome, signal: str) -> tuple[np.ndarray, np.ndarray] | None:
    """``(t, reduced - full)`` of ``signal`` on the full model's time base (s, signal unit); None unless both ran."""
    if not outcome.compared:
        return None
    ref, other = outcome.results[REFERENCE], outcome.results["reduced"]
    if signal not in ref.signals or signal not in other.signals:
        return None
    return ref.t, resample(other.t, other.signals[signal], ref.t) - ref.signals[signal]


def draw_models(ax: Axes, outcome: Outcome, signal: str, scale: float = 1.0, legend_suffix: str = "") -> None:
    """Both models' ``signal`` (times ``scale``) on ``ax``, each in its colour and line style."""
    for model in sorted(MODELS, key=lambda m: m != REFERENCE):  # the reference first, the other drawn over it
        result = outcome.results.get(model)
        if result is not None and signal in result.signals:
            ax.plot(
                result.t,
                scale * np.asarray(result.signals[signal]),
                STYLE[model],
                color=COLORS[model],
                lw=1.2,
                label=LABELS[model] + legend_suffix,
            )


def draw_error(ax: Axes, outcome: Outcome, signal: str, unit: str, scale: float = 1.0) -> None:
    """The error trace of ``signal`` on ``ax`` (times ``scale``), its axis floored at a fraction of the nominal."""
    trace = error_trace(outcome, signal)
    if trace is None:
        ax.set_visible(False)
        return
    t, err = trace
    ax.plot(t, scale * err, "-", color=ERROR_COLOR, lw=0.9, label=ERROR_LABEL)
    ax.axhline(0.0, color="0.5", lw=0.6)
    floor_limits(ax, [scale * err, np.zeros(1)], 2 * scale * ERROR_FLOOR_FRACTION * nominal(signal))
    ax.set_ylabel(f"error ({unit})", fontsize=FONT_SIZE - 1)
    style(ax)


def overlay(outcome: Outcome, signals: Sequence[str], path: Path, title: str = "") -> Path:
    """Both models' ``signals`` against time, one panel per signal (two columns beyond three signals), each with
    the error trace under it, as a page-wide PNG at :data:`DPI`."""
    return save(overlay_figure(outcome, signals, title), path)


def overlay_figure(outcome: Outcome, signals: Sequence[str], title: str = "") -> plt.Figure:
    """The figure :func:`overlay` saves."""
    unit = units(outcome)
    ncols = 2 if len(signals) > 3 else 1
    nrows = -(-len(signals) // ncols)
    fig = pyplot().figure(figsize=(PAGE_WIDTH_IN, 2.1 * nrows + 0.9), layout="constrained")
    grid = fig.add_gridspec(2 * nrows, ncols, height_ratios=[3, 1] * nrows)
    first = None
    for i, name in enumerate(signals):
        row, col = divmod(i, ncols)
        ax = fig.add_subplot(grid[2 * row, col], sharex=first)
        err = fig.add_subplot(grid[2 * row + 1, col], sharex=ax)
        first = first or ax
        draw_models(ax, outcome, name)
        values = [r.signals[name] for r in outcome.results.values() if name in r.signals]
        floor_limits(ax, values, nominal(name))
        ax.set_title(name, fontsize=FONT_SIZE, pad=2)
        ax.set_ylabel(f"{name} ({unit.get(name, '?')})", fontsize=FONT_SIZE - 1)
        ax.tick_params(labelbottom=False)
        style(ax)
        draw_error(err, outcome, name, unit.get(name, "?"))
        err.set_xlabel("t (s)", fontsize=FONT_SIZE - 1)
        if i == 0:
            handles = ax.get_legend_handles_labels()[0] + err.get_legend_handles_labels()[0]
            fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=FONT_SIZE - 1)
    fig.suptitle(title or outcome.scenario.name, fontsize=FONT_SIZE + 1)
    return fig
