"""``bondbench drive``: one model of a machine stepped in real time, paced to the wall clock one control period a
tick, with the operator's commands from the keyboard or a script (:mod:`.drive_input`), recorded to an MCAP log
as it goes (:mod:`.mcaplog`: ``/<model>/signals``, ``/inputs`` = the held commands, ``/tf``, ``/scene``,
``/metrics``) and shown live (:mod:`.live`). What a machine offers is its :class:`~.drive_spec.DriveSpec`.

Pacing: tick k starts at t0 + k P (P the stepper's period); the loop sleeps until shortly before then and spins
the rest (:func:`sleep_until`) and steps once; then, in its slack, every sample, it reads the signals (the
machine's default sample rate) and poses (:data:`TF_RATE_HZ`) and queues them for the recorder thread, which
publishes the live view and writes the log in slices of :data:`SLICE_SECONDS`; and it reads the input for the
next tick (at the simulated time that tick starts from) and has the stepper make ready what that step needs
(``prepare``, where the stepper has it: the reduced loader's stretch of stage inputs after a lever change).
Then it opens the recorder's window up to shortly before the next tick (:class:`Recorder`): the recorder works
only while the loop sleeps, so a tick never waits for the interpreter. A tick's step latency is the time from
its start to the end of its step (the model's state at the tick's end is ready); its work latency adds the
slack's work: work that ran past the next tick's start would make that tick start late, and so count in its step
latency. A tick whose work ends after its deadline (one period after its start) is an overrun; the next tick then
starts at once and the schedule moves with it: simulated time falls behind the wall clock by the overrun
(``behind_s`` in the metrics) instead of the ticks after it running back to back to catch up.

The loop asks the operating system for a real-time priority for its own thread (Linux SCHED_FIFO, where the
user may) and one just below it for the recorder thread (in its window it must not wait behind other
programs), keeps the garbage collector out of the session (the objects made before the clock starts frozen, no
collection while it runs: a session makes no cyclic garbage) and sets the interpreter's switch interval to
:data:`SWITCH_SHARE` of a period. What it got is in the metrics (``drive.scheduling``). What is left of the
latency is the operating system's: a tick that wakes late while no thread of ours holds the interpreter
(``wake`` in the metrics) was woken late by the system, as any other program's real-time thread was.
"""

from __future__ import annotations

import array
import collections
import ctypes
import gc
import json
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from bondbench.mjcf.errors import BondbenchError, SimulationError
from bondbench.mjcf.files import compile_file
from bondbench.mjcf.results import RunStats, SimResult

from .drive_input import Source
from .drive_spec import DriveSpec
from .environment import Physics
from .harness import TF_RATE_HZ, sha256
from .live import LiveView
from .machine import Machine
from .mcaplog import RunLog
from .provenance import versions
from .registry import builtin

_NO_STATS = RunStats(0.0, 0, 0, "", 0.0)  # the run statistics of a slice of samples written to the log (none)
SLICE_SECONDS = 1.0  # s of simulated time per slice written to the log (what a killed session loses at most)
SHOW_SECONDS = 0.1  # s of wall time between status lines
PIECE_SAMPLES = 4  # samples of a slice the recorder writes at a time (about 0.1 ms of the pacing loop's slack)
WINDOW_MARGIN = 3e-4  # s: the recorder starts no piece later than this before the loop's spin (see Recorder)
SWITCH_SHARE = 0.02  # the interpreter's switch interval during a session, as a share of the period
REALTIME_PRIORITY = 10  # SCHED_FIFO priority asked for the pacing thread (1-99; low: above every normal thread)
SPIN_SECONDS = 3e-4  # s before a tick's start that the loop stops sleeping and spins (see sleep_until)
BUDGET = 0.2  # the latency target: p99 under this share of the period, and no overrun


class DriveError(BondbenchError):
    """A session that cannot start or went wrong (the message says which and when)."""


@dataclass(frozen=True)
class Latency:
    """Latency of a session's ticks: ``n`` ticks of ``period`` s; median, p99 and max latency (s) from a tick's
    start to the end of its step (or of whatever it measures, see :meth:`of`); ``overruns``, ticks whose work
    ended after their deadline (one period after the start)."""

    period: float
    n: int
    median: float
    p99: float
    max: float
    overruns: int

    @classmethod
    def of(cls, latencies: np.ndarray, period: float, work: np.ndarray | None = None) -> Latency:
        """The statistics of ``latencies`` (s); overruns counted on ``work`` (s, each tick's whole work; default
        the latencies themselves)."""
        late = np.asarray(latencies, dtype=float)
        if late.size == 0:
            return cls(period, 0, 0.0, 0.0, 0.0, 0)
        done = late if work is None else np.asarray(work, dtype=float)
        median, p99 = np.percentile(late, [50, 99])
        return cls(period, int(late.size), float(median), float(p99), float(late.max()), int((done > period).sum()))

    @property
    def on_target(self) -> bool:
        """p99 within :data:`BUDGET` of the period and no overrun."""
        return self.p99 <= BUDGET * self.period and self.overruns == 0

    def text(self) -> str:
        """One line: the figures in ms and as shares of the period."""
        ms = lambda s: f"{1e3 * s:.3f} ms"  # noqa: E731
        share = lambda s: f"{100 * s / self.period:.0f}%"  # noqa: E731
        return (f"step latency over {self.n} ticks of {1e3 * self.period:g} ms: median {ms(self.median)}, p99 "
                f"{ms(self.p99)} ({share(self.p99)} of the period; target {100 * BUDGET:.0f}%), max "
                f"{ms(self.max)} ({share(self.max)}), {self.overruns} overrun{'s' * (self.overruns != 1)}")  # fmt: skip


@dataclass
class Sample:
    """What the loop hands the recorder: simulated time (s), signals, held commands, poses (or None)."""

    t: float
    signals: dict[str, float]
    commands: dict[str, float]
    poses: dict[str, np.ndarray] | None


@dataclass
class Outcome:
    """How a session went: ``status`` complete or aborted, simulated and wall seconds, latency, the log."""

    status: str
    duration: float
    wall: float
    latency: Latency
    log: Path | None
    error: str = ""
    metrics: dict = field(default_factory=dict)
    latencies: np.ndarray = field(default_factory=lambda: np.zeros(0))  # s, tick by tick


def fewer_timer_slack() -> None:
    """Ask Linux to wake this thread's sleeps within 1 us (the default slack of 50 us is a fifth of a 1 kHz budget);
    nothing elsewhere."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None).prctl(29, 1, 0, 0, 0)  # PR_SET_TIMERSLACK, 1 ns
        except (OSError, AttributeError):
            pass


def realtime_priority(priority: int = REALTIME_PRIORITY) -> str:
    """Ask for SCHED_FIFO at ``priority`` for the calling thread (Linux); what it got, in words."""
    if not hasattr(os, "sched_setscheduler"):
        return "normal (no real-time scheduling on this system)"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, AttributeError):
        return "normal (not permitted to ask for a real-time priority)"
    return f"SCHED_FIFO priority {priority} (the pacing thread; the recorder's one below)"


def normal_priority() -> None:
    """The calling thread back to the normal scheduling policy."""
    if hasattr(os, "sched_setscheduler"):
        try:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        except OSError:
            pass


def sleep_until(target: float) -> None:
    """Wait until ``time.perf_counter()`` reaches ``target`` (s): asleep until :data:`SPIN_SECONDS` before it,
    then spinning, so that the tick wakes on time and its work finds the core awake and its caches warm."""
    delay = target - time.perf_counter() - SPIN_SECONDS
    if delay > 0:
        time.sleep(delay)
    while time.perf_counter() < target:
        pass


IDLE = ""  # what the recorder's work yields when there is nothing left to do (else the piece's name)


class Recorder:
    """The log writer and live publisher, on a thread of its own that works only in the pacing loop's slack.

    The loop queues samples (:meth:`put`) and, at the end of each tick's work, opens a window up to shortly
    before the next tick (:meth:`allow`). The thread works in pieces (a sample published, :data:`PIECE_SAMPLES`
    samples or one pose sample written) and looks at the clock before each: it holds the interpreter only while
    the loop sleeps, so a tick never has to take it back (the interpreter changes hands only between bytecodes,
    and the thread waiting for it sleeps on a lock whose wake-up the operating system may delay). Each channel of
    the log gets the messages whole slices would give, in the same order. Before the clock starts
    (:meth:`settle`) and once it has stopped (:meth:`close`) the window has no end.
    """

    def __init__(self, log: RunLog | None, live: LiveView | None, model_name: str, model: mujoco.MjModel,
                 world: mujoco.MjModel | None) -> None:  # fmt: skip
        self.log, self.live, self.model_name, self.model, self.world = log, live, model_name, model, world
        self.error: BaseException | None = None
        self._queue: collections.deque[Sample] = collections.deque()
        self._until = math.inf  # time.perf_counter() s: when the window closes
        self._go = threading.Event()  # set: a window is open (or the thread is to stop)
        self._idle = threading.Event()  # set: the queue is written out
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="bondbench-recorder", daemon=True)
        self._thread.start()

    def put(self, sample: Sample) -> None:
        self._idle.clear()
        self._queue.append(sample)

    @property
    def pending(self) -> int:
        """Samples queued and not yet taken up."""
        return len(self._queue)

    def allow(self, until: float) -> None:
        """Let the thread work until ``until`` (``time.perf_counter()`` s), if it has work."""
        self._until = until
        if self._queue or not self._idle.is_set():
            self._go.set()

    def settle(self) -> None:
        """Wait until what is queued is published (and the log's scene written), the window open meanwhile."""
        self._until = math.inf
        self._go.set()
        while not self._idle.wait(0.05) and self._thread.is_alive():  # s: then a look whether the thread died
            pass
        self._until = -math.inf
        if self.error is not None:
            raise self.error

    def close(self) -> None:
        """Write what is queued and stop; re-raises an error the thread met."""
        self._stop.set()
        self._until = math.inf
        self._go.set()
        self._thread.join()
        if self.error is not None:
            raise self.error

    def _run(self) -> None:
        # just below the pacing thread: holding the interpreter, it must not wait behind other programs
        realtime_priority(REALTIME_PRIORITY - 1)
        pieces = self._pieces()
        try:
            while True:
                self._go.wait()
                self._go.clear()
                while time.perf_counter() < self._until and next(pieces):  # a piece done, not IDLE
                    pass
        except StopIteration:
            pass
        except BaseException as err:  # noqa: BLE001 - handed to the loop, which stops the session with it
            self.error = err

    def _pieces(self) -> Iterator[str]:
        """The thread's work, one piece per ``next``: yields each piece's name after it, :data:`IDLE` when the
        queue is empty; once stopped, writes the last slice and returns."""
        scene = False
        slice_: list[Sample] = []
        while True:
            if not self._queue:
                if self._stop.is_set():
                    break
                self._idle.set()
                yield IDLE
                continue
            sample = self._queue.popleft()
            if self.live is not None:
                self.live.publish(sample.t, sample.signals, sample.commands)
                if sample.poses is not None:
                    self.live.publish_poses(sample.t, sample.poses)
            if sample.poses is not None and self.log is not None and not scene:  # once: then only the frames move
                self.log.start_scene(self.model, self._posed([sample]), world=self.world)
                scene = True
            slice_.append(sample)
            yield "sample"
            if slice_[-1].t - slice_[0].t >= SLICE_SECONDS:
                yield from self._write(slice_)
                slice_ = []
                if self.live is not None:
                    self.live.scene_wanted = True  # once a second, for clients that missed it
        if slice_:
            yield from self._write(slice_)

    def _posed(self, samples: list[Sample]) -> SimResult:
        """The poses of ``samples`` (those that have them) as a result for the log's ``/tf``."""
        bodies = samples[0].poses or {}
        poses = {b: np.array([s.poses[b] for s in samples]) for b in bodies}
        return SimResult(self.model_name, np.array([s.t for s in samples]), {}, _NO_STATS, poses)

    def _write(self, samples: list[Sample]) -> Iterator[str]:
        """A slice to the log in pieces: its signals, then its inputs, then its frames; then flushed."""
        if self.log is None:
            return
        pieces = [samples[i : i + PIECE_SAMPLES] for i in range(0, len(samples), PIECE_SAMPLES)]
        for part in pieces:
            t = np.array([s.t for s in part])
            self.log.write_signals(SimResult(self.model_name, t, {n: np.array([s.signals[n] for s in part])
                                                                  for n in part[0].signals}, _NO_STATS))  # fmt: skip
            yield "signals"
        for part in pieces:
            self.log.write_inputs(np.array([s.t for s in part]),
                                  {n: np.array([s.commands[n] for s in part]) for n in part[0].commands})  # fmt: skip
            yield "inputs"
        for sample in samples:
            if sample.poses is not None:
                self.log.write_tf(self._posed([sample]))
                yield "tf"
        self.log.flush()  # the slice is in the OS's hands: a killed session keeps it
        yield "flush"


@dataclass
class Session:
    """Everything a drive session runs on, built before the clock starts (see :func:`prepare`)."""

    machine: Machine
    spec: DriveSpec
    model_name: str
    stepper: Physics
    period: float
    sample_every: int  # ticks per logged sample
    pose_every: int  # ticks per logged pose
    model: mujoco.MjModel
    world: mujoco.MjModel | None
    bodies: list[str]


def prepare(machine: Machine, model_name: str) -> Session:
    """The session's stepper (reset), its rates and the drawn scene; a machine that cannot be driven raises."""
    if machine.drive is None:
        raise DriveError(f"drive: {machine.name} cannot be driven (it has no key map)")
    spec = machine.drive()
    stepper, period = spec.stepper(model_name)
    stepper.step(spec.action(spec.neutral()) if spec.action else spec.neutral(), 1)  # compiles what a tick runs
    stepper.signals(), stepper.poses()
    stepper.reset()
    scenario = builtin()[spec.scenario]
    model = compile_file(machine.model_file(None))
    world = machine.world(scenario, None) if machine.world else None
    bodies = [b for b in stepper.poses() if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) >= 0]
    sample_every = max(1, round(1.0 / (machine.default_sample_rate * period)))
    pose_every = sample_every * max(1, round(machine.default_sample_rate / TF_RATE_HZ))
    return Session(machine, spec, model_name, stepper, period, sample_every, pose_every, model, world, bodies)


def live_view(session: Session, port: int) -> LiveView:
    """The session's live view on ``port`` (0: any free port); a port in use raises :class:`~.live.LiveError`."""
    frames = [(f"{session.model_name}/{b}", session.model.body(b).id) for b in session.bodies]
    controls = {c.name: c.description for c in session.spec.controls}
    return LiveView(port, session.machine.name, session.model_name, session.machine.signals, controls, session.model,
                    frames, session.world)  # fmt: skip


def metadata(session: Session, source: str) -> dict[str, dict[str, str]]:
    """The log's metadata records: the scenario the session starts from, the session itself, MJCF and versions."""
    scenario = builtin()[session.spec.scenario]
    return {
        "scenario": {k: json.dumps(v) if not isinstance(v, str) else v for k, v in asdict(scenario).items()},
        "drive": {"model": session.model_name, "period_s": repr(session.period), "input": source},
        "mjcf": sha256(session.machine.mjcf_files(None)),
        "versions": versions(),
    }


def run(session: Session, source: Source, source_name: str, out: Path | None, live: LiveView | None) -> Outcome:
    """Drive ``session`` from ``source`` until it finishes (complete) or Ctrl-C / an error stops it (aborted); the
    log is closed either way, with the latency statistics in ``/metrics``. An error is re-raised after that."""
    machine, spec, stepper, period = session.machine, session.spec, session.stepper, session.period
    controls = {c.name: c.description for c in spec.controls}
    log = RunLog(out, machine.name, machine.signals, controls, metadata(session, source_name)) if out else None
    recorder = Recorder(log, live, session.model_name, session.model, session.world)
    to_action = spec.action or dict
    commands = spec.neutral()
    action = to_action(commands)
    drawn = session.bodies

    prepare = getattr(stepper, "prepare", None)

    def take(commands: dict[str, float], action: dict[str, float]) -> tuple[dict[str, float], dict[str, float]]:
        """The commands (and action) the next step takes: the source's at the present simulated time, made ready
        in the stepper where it can."""
        new = source.poll(stepper.time)
        if new is not None:
            commands, action = new, to_action(new)
        if prepare is not None:
            prepare(action)
        return commands, action

    def sample(poses: bool) -> Sample:
        now = stepper.poses() if poses else None
        return Sample(stepper.time, stepper.signals(), dict(commands), {b: now[b] for b in drawn} if now else None)

    # s, tick by tick: the step's latency, the whole work's (the sample read out too), how late the tick woke
    latencies, works, wakes = array.array("d"), array.array("d"), array.array("d")
    status, error, failure = "complete", "", None
    show_every = max(1, round(SHOW_SECONDS / period))
    slowest = behind = 0.0
    previous_interval = sys.getswitchinterval()
    sys.setswitchinterval(min(previous_interval, SWITCH_SHARE * period))  # the loop gets the interpreter back soon
    fewer_timer_slack()
    scheduling = realtime_priority()
    gc.freeze()  # what was built before the clock starts is never traversed again
    gc.disable()  # nor are the ones made meanwhile: a session makes no cyclic garbage (measured), refcounts free it
    began = time.perf_counter()
    k = 0
    try:
        recorder.put(sample(True))
        recorder.settle()  # the first sample published and the log's scene written before the clock starts
        commands, action = take(commands, action)
        began = time.perf_counter()
        start = began + period
        while True:
            target = start + k * period
            sleep_until(target)
            woke = time.perf_counter() - target
            if source.finished(stepper.time):
                break
            stepper.step(action, 1)
            k += 1
            stepped = time.perf_counter() - target
            if k % session.sample_every == 0:
                recorder.put(sample(k % session.pose_every == 0))
                if recorder.error is not None:
                    raise recorder.error
            commands, action = take(commands, action)  # the next tick's, read in this one's slack
            late = time.perf_counter() - target
            latencies.append(stepped)
            works.append(late)
            wakes.append(woke)
            if late > period:  # the next tick's start has passed: the schedule moves (module docstring)
                start, behind = start + late - period, behind + late - period
            slowest = max(slowest, late)
            if k % show_every == 0:
                source.show(stepper.time, commands, f"latency max {1e3 * slowest:.2f} ms")
                slowest = 0.0
            recorder.allow(start + k * period - SPIN_SECONDS - WINDOW_MARGIN)  # the slack, up to the next tick
    except KeyboardInterrupt:
        status, error = "aborted", f"interrupted (Ctrl-C) at t = {stepper.time:.3f} s"
    except (BondbenchError, SimulationError) as err:
        status, error, failure = "aborted", f"at t = {stepper.time:.3f} s: {err}", err
    finally:
        previous_sigint = signal.signal(signal.SIGINT, signal.SIG_IGN)  # the log is closed whatever is pressed now
        sys.setswitchinterval(previous_interval)
        normal_priority()
        gc.enable()
        gc.unfreeze()
        wall = time.perf_counter() - began
        try:
            source.close()
            if status == "complete" and k % session.sample_every:  # the end, unless a step was cut short
                recorder.put(sample(True))
            recorder.close()
        except BondbenchError as err:
            status, error, failure = "aborted", f"at t = {stepper.time:.3f} s: {err}", failure or err
        stepped = np.frombuffer(latencies, dtype=float)
        work = np.frombuffer(works, dtype=float)
        latency = Latency.of(stepped, period, work)
        metrics = {
            "drive": {"machine": machine.name, "model": session.model_name, "status": status, "input": source_name,
                      "duration_s": stepper.time, "wall_s": wall, "behind_s": behind, "period_s": period,
                      "rate_hz": 1.0 / period, "scheduling": scheduling},
            "latency": {**asdict(latency), "budget": BUDGET, "on_target": latency.on_target,
                        "unit": "s (latencies from a tick's start to the end of its step; overruns: ticks whose work "
                                "ended after their deadline)"},
            "work": {**asdict(Latency.of(work, period)),
                     "unit": "s (from a tick's start to the end of its work: the step and reading the sample out)"},
            "wake": {**asdict(Latency.of(np.frombuffer(wakes, dtype=float), period)),
                     "unit": "s (how late each tick woke: the operating system's share of its latency)"},
        }  # fmt: skip
        if error:
            metrics["drive"]["error"] = error
        if live is not None:
            live.publish_metrics(metrics, stepper.time)
        if log is not None:
            log.write_metrics(metrics)
            log.close(DriveError(error) if error else None)
        signal.signal(signal.SIGINT, previous_sigint)
    if failure is not None:
        raise DriveError(f"drive {machine.name} ({session.model_name}) stopped {error}") from None
    return Outcome(status, stepper.time, wall, latency, out, error, metrics, stepped)
