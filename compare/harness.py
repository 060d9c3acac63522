"""Run both models of a machine on one scenario, compare them, and log both to one MCAP file as they run.

Data flows one way: scenario -> both models (through the machine's adapter) -> signals (streamed into the log)
-> metrics -> log.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, replace
from pathlib import Path

import mujoco
import numpy as np

from bondbench.mjcf.files import compile_file
from bondbench.mjcf.results import SimResult, Sink

from .comparison import compare
from .machine import Counts, Setting
from .mcaplog import LogError, RunLog
from .plausibility import findings, require_finite
from .provenance import versions
from .registry import get
from .results import MODELS, Outcome
from .scenarios import Scenario
from .timing import measure

REDUCED_OFFSET_Y = 6.0  # m: the reduced model is drawn this far to the left of the full one in the 3D view
TF_RATE_HZ = 50.0  # poses for the 3D view are logged at this rate; signals at the scenario's sample rate
REPEAT = 3  # timed, interleaved repeats of each model's whole simulate call (after one untimed first call)


def run(
    scenario: Scenario,
    models: tuple[str, ...] = MODELS,
    log: Path | None = None,
    setting: Setting | None = None,
    mjcf: Path | None = None,
    repeat: int = REPEAT,
    reduced: str | None = None,
) -> Outcome:
    """Run ``scenario`` on the chosen models, compare them and (if ``log``) write one MCAP file as they run.

    ``setting`` overrides the full model's integrator/timestep; ``mjcf`` replaces the built-in model of a
    machine whose contract can be checked (a scene following ``mjcf/<machine>/README.md``). Speed follows
    :mod:`.timing`: each model's whole ``simulate`` call runs once untimed (compiles, first-call figure), then
    ``repeat`` times interleaved with the other model's, without poses (they are for the 3D view, made only when
    asked for); the first call's result, with its poses, is the one compared and logged.
    ``reduced`` picks the reduced model's variant (None: the machine's default; ignored without variants).

    The log is opened before the models run: metadata and inputs first, then each model's signals and ``/tf``
    poses as its first call streams them (``sink``, every slice flushed to the OS), the metrics last; a run
    killed at any moment leaves a ``.part`` log readable up to its last slice (a full model's slices span at
    most ``mjcf.timing.STREAM_SECONDS`` of simulated time). A model that does not stream (it never calls the
    sink) has its whole result written when it returns. The time spent writing is reported apart from the first
    call's (``CallTiming.sink_s``); the timed repeats write nothing.
    """
    machine = get(scenario.machine)
    if machine.variants:
        setting = replace(setting or Setting(), reduced=machine.variant(reduced or (setting and setting.reduced)))
    chosen = [name for name in MODELS if name in models]

    def call(name: str, sink: Sink | None = None, poses: bool = True) -> Callable[[], tuple[SimResult, Counts]]:
        return lambda: machine.simulate(scenario, name, mjcf, setting, sink=sink, poses=poses)

    with contextlib.ExitStack() as stack:
        writer = stack.enter_context(_open_log(scenario, mjcf, Path(log))) if log is not None else None
        first = {name: (call(name), lambda: 0.0) for name in chosen}  # the result kept, with its poses
        for name in chosen if writer else ():
            stream = writer.stream(name)
            first[name] = (stream.whole(call(name, stream)), stream.seconds)
        timed = {name: call(name, poses=False) for name in chosen}  # poses are for the 3D view: not timed
        measured = measure(timed, repeat, lambda r: r[0].stats.wall_time_s, first)
        for err in measured.failed.values():  # a diverged model: its error, as simulate itself raises it
            raise err
        results = {name: r for name, (r, _) in measured.results.items()}
        counts = {name: c for name, (_, c) in measured.results.items()}
        for result in results.values():
            require_finite(result, f"scenario {scenario.name}")
        flags = [line for result in results.values() for line in findings(result, machine.plausibility)]
        outcome = Outcome(scenario, results, counts=counts, mjcf=mjcf, timings=measured.timings, flags=flags)
        if outcome.compared:
            compare(outcome)
        if writer is not None:
            writer.finish(outcome)
            outcome.log_path = Path(log)
    return outcome


def sample_times(scenario: Scenario) -> np.ndarray:
    """The scenario's sample times (s): 0 to its duration at its sample rate, as both models sample it."""
    return np.arange(round(scenario.duration * scenario.sample_rate) + 1) / scenario.sample_rate


def sha256(paths: list[Path]) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in paths}


def metadata(scenario: Scenario, mjcf: Path | None) -> dict[str, dict[str, str]]:
    """The log's first metadata records: the scenario, MJCF hashes, versions (``parameters``, the models' sizes,
    follows when they have run)."""
    return {
        "scenario": {k: json.dumps(v) if not isinstance(v, str) else v for k, v in asdict(scenario).items()},
        "mjcf": sha256(get(scenario.machine).mjcf_files(mjcf)),
        "versions": versions(),
    }


class LogWriter:
    """One run's MCAP log while the models run: the inputs and metadata first, then each model's slices
    through :meth:`stream`, the metrics by :meth:`finish`. Closing (leaving its ``with``) finishes the file."""

    def __init__(self, scenario: Scenario, mjcf: Path | None, log: RunLog) -> None:
        machine = get(scenario.machine)
        self.scenario, self.log = scenario, log
        self.model = compile_file(machine.model_file(mjcf))
        self.world = machine.world(scenario, mjcf) if machine.world else None
        self.stride = max(1, round(scenario.sample_rate / TF_RATE_HZ))
        self.samples = 0  # model samples written so far, every model's
        t = sample_times(scenario)
        log.write_inputs(t, machine.inputs(scenario, mjcf)(t))
        log.flush()

    def stream(self, model: str) -> Stream:
        """The sink of ``model``'s first call."""
        return Stream(self, model)

    def finish(self, outcome: Outcome) -> None:
        """The models' sizes (the ``parameters`` record) and the metrics, after every model has run."""
        self.log.write_metadata("parameters", {name: json.dumps(c) for name, c in outcome.counts.items()})
        self.log.write_metrics(metrics_dict(outcome))


class Stream:
    """The sink one model's first call is given: each slice (``SimResult`` of the next samples) is written as it
    arrives, signals and ``/tf`` poses of the bodies the machine's MJCF draws, and flushed; the seconds spent
    here are counted (``seconds``) so that the first call's figure leaves them out."""

    def __init__(self, writer: LogWriter, model: str) -> None:
        self.writer, self.model = writer, model
        self.spent = 0.0  # s spent writing
        self.samples = 0
        self.drawn: list[str] | None = None  # bodies drawn in the 3D view (the scene's own bodies are not)

    def seconds(self) -> float:
        return self.spent

    def __call__(self, part: SimResult) -> None:
        t0 = time.perf_counter()
        log, model = self.writer.log, self.writer.model
        if part.model != self.model:
            raise LogError(f"{log.path}: a {part.model} slice came through the {self.model} sink")
        require_finite(part, f"scenario {self.writer.scenario.name}")  # the same error as a run without a log
        if self.drawn is None:
            self.drawn = [b for b in part.poses if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) >= 0]
            offset = REDUCED_OFFSET_Y if self.model == "reduced" else 0.0
            log.start_scene(model, self._drawn(part), offset, self.writer.stride, self.writer.world)
        log.write_signals(part)
        log.write_tf(self._drawn(part))
        log.flush()
        self.samples += len(part.t)
        self.writer.samples += len(part.t)
        self.spent += time.perf_counter() - t0

    def _drawn(self, part: SimResult) -> SimResult:
        return replace(part, poses={b: part.poses[b] for b in self.drawn or ()})

    def whole(self, call: Callable[[], tuple[SimResult, Counts]]) -> Callable[[], tuple[SimResult, Counts]]:
        """``call`` (the model's first call, streaming here or not), then its whole result written if it did not
        stream; a stream that does not add up to the result is a :class:`LogError`."""

        def first() -> tuple[SimResult, Counts]:
            result, counts = call()
            if self.samples == 0:
                self(result)
            elif self.samples != len(result.t):
                raise LogError(f"{self.writer.log.path}: the {self.model} model streamed {self.samples} samples but "
                               f"returned {len(result.t)}")  # fmt: skip
            return result, counts

        return first


@contextlib.contextmanager
def _open_log(scenario: Scenario, mjcf: Path | None, path: Path) -> Iterator[LogWriter]:
    """The run's log, finished on leaving (``aborted`` on an error), or discarded when the run fails before any
    model's sample was written (a bad input leaves no file)."""
    machine = get(scenario.machine)
    with RunLog(path, machine.name, machine.signals, machine.input_names, metadata(scenario, mjcf)) as log:
        writer = LogWriter(scenario, mjcf, log)
        try:
            yield writer
        except BaseException:
            if not writer.samples:
                log.discard()
            raise


def write_log(outcome: Outcome, path: Path) -> None:
    """One MCAP file of a finished run (the sweeps' logs): both models' signals, the inputs, metrics, 3D scene and
    metadata, written the way :func:`run` streams them."""
    with _open_log(outcome.scenario, outcome.mjcf, Path(path)) as writer:
        for name, result in outcome.results.items():
            writer.stream(name)(result)
        writer.finish(outcome)


def metrics_dict(outcome: Outcome) -> dict:
    """The /metrics message: per-signal metrics, checks, per-model sizes and speed."""
    return {
        "scenario": outcome.scenario.name,
        "passed": outcome.passed,
        "signals": {m.signal: asdict(m) for m in outcome.metrics},
        "checks": [dict(asdict(c), passed=c.passed) for c in outcome.checks],
        "implausible": outcome.flags,
        "counts": outcome.counts,
        "speed": outcome.speed(),
    }
