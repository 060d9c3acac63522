"""What a comparison run produces: both models' results, per-signal metrics and tolerance checks.

These types sit below the runner (:mod:`.harness`): reports, logs and benchmarks read them, nothing here runs
a model.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bondbench.mjcf.results import SimResult

from .metrics import SignalMetrics, resample
from .scenarios import Scenario
from .timing import CallTiming, paired_ratio

if TYPE_CHECKING:
    import pandas

MODELS = ("reduced", "fullbody")
REFERENCE = "fullbody"


@dataclass(frozen=True)
class Check:
    """One tolerance check: passes when ``nrmse <= tolerance``."""

    scenario: str
    signal: str
    nrmse: float
    tolerance: float
    peak_error: float
    worst_t: float

    @property
    def passed(self) -> bool:
        return bool(self.nrmse <= self.tolerance)


@dataclass
class Outcome:
    """Everything one scenario run produced: both results, metrics, checks, model sizes, the log path."""

    scenario: Scenario
    results: dict[str, SimResult]
    metrics: list[SignalMetrics] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)
    counts: dict[str, dict[str, int]] = field(default_factory=dict)
    log_path: Path | None = None
    mjcf: Path | None = None
    timings: dict[str, CallTiming] = field(default_factory=dict)  # whole simulate calls, see .timing
    flags: list[str] = field(default_factory=list)  # physically implausible moments (see .plausibility)

    @property
    def passed(self) -> bool:
        """Every check within its tolerance and nothing physically implausible."""
        return all(c.passed for c in self.checks) and not self.flags

    @property
    def compared(self) -> bool:
        """Both models ran, so metrics and checks exist."""
        return set(MODELS) <= set(self.results)

    def speed(self) -> dict[str, dict[str, float]]:
        """Per model: wall time (s) of the whole simulate call (median of the warm repeats when timed, else the
        model's own figure), real-time factor, CPU and inner-loop time, first-call time, steps, RHS calls; and
        the paired full/reduced ratio (median, min, max) when both ran."""
        out = {}
        for name, result in self.results.items():
            timing = self.timings.get(name)
            wall = timing.wall.median if timing else result.stats.wall_time_s
            out[name] = {
                "wall_time_s": wall,
                "real_time_factor": self.scenario.duration / wall if wall > 0 else float("inf"),
                "steps": result.stats.steps,
                "rhs_calls": result.stats.rhs_calls,
            }
            if timing:
                out[name] |= {
                    "wall_min_s": timing.wall.lo,
                    "wall_max_s": timing.wall.hi,
                    "cpu_time_s": timing.cpu.median,
                    "inner_loop_s": timing.inner.median,
                    "first_call_s": timing.first_s,
                    "first_call_log_s": timing.sink_s,  # writing the log it streamed into, not in first_call_s
                    "repeats": timing.repeats,
                }
        if self.compared:
            if set(MODELS) <= set(self.timings):
                ratio = paired_ratio(self.timings["fullbody"], self.timings["reduced"])
                out["ratio"] = {"speedup": ratio.median, "speedup_min": ratio.lo, "speedup_max": ratio.hi}
            else:
                out["ratio"] = {"speedup": out["fullbody"]["wall_time_s"] / max(out["reduced"]["wall_time_s"], 1e-12)}
        return out

    def to_pandas(self, units: Mapping[str, str] | None = None) -> pandas.DataFrame:
        """Both models' signals as one DataFrame, in the manner of python-control's ``TimeResponseData``.

        The index is the reference model's time ``t`` (s); the columns are ``(model, signal)`` pairs (a
        :class:`pandas.MultiIndex`), the other model resampled linearly onto the reference's time base when its
        own differs. ``attrs`` holds the column metadata: ``units`` (signal -> unit, ``t`` included, from
        ``units``), ``scenario`` and ``machine``. :func:`bondbench.compare.api.to_pandas` fills ``units`` from
        the machine's signal list.
        """
        import pandas

        base = self.results.get(REFERENCE) or next(iter(self.results.values()))
        t = np.asarray(base.t, dtype=float)
        data: dict[tuple[str, str], np.ndarray] = {}
        for model in MODELS:
            result = self.results.get(model)
            if result is None:
                continue
            same = result.t.shape == t.shape and np.array_equal(result.t, t)
            for name, values in result.signals.items():
                if name != "t":
                    data[(model, name)] = np.asarray(values, float) if same else resample(result.t, values, t)
        frame = pandas.DataFrame(data, index=pandas.Index(t, name="t"))
        frame.columns = pandas.MultiIndex.from_tuples(list(data), names=["model", "signal"])
        signals = {"t", *(name for _, name in data)}
        frame.attrs = {
            "units": {k: v for k, v in (units or {}).items() if k in signals},
            "scenario": self.scenario.name,
            "machine": self.scenario.machine,
        }
        return frame

    def metrics_frame(self, units: Mapping[str, str] | None = None) -> pandas.DataFrame:
        """The per-signal metrics (one row per compared signal, :class:`.metrics.SignalMetrics` fields as columns,
        errors in the signal's unit, ``nrmse`` a fraction); ``attrs["units"]`` maps each signal to its unit."""
        import pandas

        frame = pandas.DataFrame([asdict(m) for m in self.metrics]).set_index("signal") if self.metrics else None
        frame = frame if frame is not None else pandas.DataFrame(index=pandas.Index([], name="signal"))
        frame.attrs = {
            "units": {k: v for k, v in (units or {}).items() if k in frame.index},
            "scenario": self.scenario.name,
        }
        return frame
