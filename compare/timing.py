"""One timing method for ``run``, ``validate``, ``bench`` and the report (SPEC §6 "Speed").

Every timed thing is a whole call (for a model: ``machine.simulate``, from the scenario's inputs to its
signals). Each call runs once untimed first (numba compiles or loads its cache, MuJoCo compiles the MJCF, the
model is built and settled); that first call's wall time is kept as its own figure, without the time it spent
writing the log it streamed into (kept apart as ``sink_s``). Then the calls are repeated interleaved (a, b, a,
b, ...) so that a slow spell of a shared machine falls on every setting alike, and each is summarised by its
median and spread. Ratios are taken repeat by repeat from the same run (paired), never from two single timings.
Nothing here decides pass or fail: speed lives in ``bondbench bench``, not in tests.
"""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from bondbench.mjcf.errors import SimulationError

T = TypeVar("T")


@dataclass(frozen=True)
class Spread:
    """Median and spread of ``n`` timings (s): min, max and the quartiles."""

    median: float
    lo: float
    hi: float
    q1: float
    q3: float
    n: int

    @classmethod
    def of(cls, values: Sequence[float]) -> Spread:
        """The summary of ``values`` (at least one)."""
        if not len(values):
            raise ValueError("no timings to summarise")
        v = np.asarray(values, dtype=float)
        q1, med, q3 = np.percentile(v, [25.0, 50.0, 75.0])
        return cls(float(med), float(v.min()), float(v.max()), float(q1), float(q3), len(v))

    def scaled(self, factor: float) -> Spread:
        """The same summary times ``factor`` (e.g. per simulated second)."""
        return Spread(*(factor * x for x in (self.median, self.lo, self.hi, self.q1, self.q3)), self.n)

    def text(self, fmt: str = ".3g") -> str:
        """``median [min-max]``, e.g. ``0.0123 [0.0119-0.0131]``."""
        return f"{self.median:{fmt}} [{self.lo:{fmt}}-{self.hi:{fmt}}]"


@dataclass(frozen=True)
class CallTiming:
    """Timings (s) of one whole call over its repeats: wall, process CPU, and the call's own inner-loop figure.

    ``first_s`` is the wall time of the untimed first call (compiles, model build, caches) without the
    ``sink_s`` seconds it spent handing its results to a sink (the log it streamed into): the part of it above
    the warm median is ``compile_s``.
    """

    first_s: float
    wall_s: tuple[float, ...]
    cpu_s: tuple[float, ...]
    inner_s: tuple[float, ...]
    sink_s: float = 0.0

    @property
    def wall(self) -> Spread:
        return Spread.of(self.wall_s)

    @property
    def cpu(self) -> Spread:
        return Spread.of(self.cpu_s)

    @property
    def inner(self) -> Spread:
        return Spread.of(self.inner_s)

    @property
    def repeats(self) -> int:
        return len(self.wall_s)

    @property
    def compile_s(self) -> float:
        """First-call overhead (s): the first call's wall time above the warm median (never negative)."""
        return max(self.first_s - self.wall.median, 0.0)


def paired_ratio(num: CallTiming, den: CallTiming) -> Spread:
    """``num / den`` repeat by repeat (both from the same interleaved run), summarised."""
    n = min(num.repeats, den.repeats)
    return Spread.of([a / max(b, 1e-12) for a, b in zip(num.wall_s[:n], den.wall_s[:n], strict=True)])


@dataclass
class Measured(Generic[T]):
    """What :func:`measure` returns: each call's first result, its timing, and the calls that failed."""

    results: dict[str, T]
    timings: dict[str, CallTiming]
    failed: dict[str, SimulationError]  # label -> the error of a call that diverged


Streamed = tuple[Callable[[], T], Callable[[], float]]  # a first call and the seconds it spent in its sink


def first_calls(
    calls: Mapping[str, Callable[[], T]], streamed: Mapping[str, Streamed] | None = None
) -> tuple[dict[str, T], dict[str, float], dict[str, SimulationError]]:
    """Run each call once, untimed for the figures; per label the first call's wall time (s) less the time it
    spent in its sink. ``streamed`` replaces a label's first call by one that streams its results
    (``(call, seconds)``: ``seconds()`` is the time spent in the sink, read after the call).

    A call raising :class:`SimulationError` (it diverged) is returned in the third dict, not raised.
    """
    results, first, failed = {}, {}, {}
    for label, call in calls.items():
        call, sink = (streamed or {}).get(label, (call, lambda: 0.0))
        t0 = time.perf_counter()
        try:
            results[label] = call()
        except SimulationError as err:
            failed[label] = err
            continue
        first[label] = max(time.perf_counter() - t0 - sink(), 0.0)
    return results, first, failed


def repeat_calls(
    calls: Mapping[str, Callable[[], T]], repeat: int, inner: Callable[[T], float]
) -> dict[str, tuple[list[float], list[float], list[float]]]:
    """``repeat`` rounds of every call in order (interleaved); per label: wall, CPU and inner-loop times (s)."""
    if repeat < 1:
        raise ValueError(f"repeat must be >= 1, got {repeat}")
    out: dict[str, tuple[list[float], list[float], list[float]]] = {label: ([], [], []) for label in calls}
    for _ in range(repeat):
        for label, call in calls.items():
            c0, t0 = time.process_time(), time.perf_counter()
            result = call()
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            walls, cpus, inners = out[label]
            walls.append(wall)
            cpus.append(cpu)
            inners.append(inner(result))
    return out


def measure(
    calls: Mapping[str, Callable[[], T]],
    repeat: int,
    inner: Callable[[T], float],
    streamed: Mapping[str, Streamed] | None = None,
) -> Measured[T]:
    """Each call once untimed (``streamed``: the first calls that feed a sink, see :func:`first_calls`), then
    ``repeat`` interleaved timed rounds of the calls that did not fail (``calls``, which feed none)."""
    results, first, failed = first_calls(calls, streamed)
    ok = {label: call for label, call in calls.items() if label in results}
    timed = repeat_calls(ok, repeat, inner)
    sinks = {label: seconds() for label, (_, seconds) in (streamed or {}).items()}
    timings = {
        label: CallTiming(first[label], tuple(w), tuple(c), tuple(i), sink_s=sinks.get(label, 0.0))
        for label, (w, c, i) in timed.items()
    }
    return Measured(results, timings, failed)


def host() -> str:
    """The machine the timings come from, and a warning that it may be shared."""
    try:
        load = f", load average {os.getloadavg()[0]:.2f}"
    except OSError:
        load = ""
    cpu = platform.processor() or platform.machine()
    return (
        f"{platform.system()} {cpu}, {os.cpu_count()} CPUs{load}, Python {platform.python_version()}; "
        "the machine may be shared and noisy: compare ratios and medians, not single seconds"
    )
