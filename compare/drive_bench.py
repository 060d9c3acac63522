"""``bondbench bench --drive``: the real-time targets of ``bondbench drive``, measured.

For each machine that can be driven and each model, one session paced to the wall clock at the model's drive
rate (:mod:`.drive`; log and live view on, as a user's session has them) for ``--duration`` s (default
:data:`SECONDS`), every command held at a quarter of its range from neutral; its step latency against the
targets (p99 under 20% of the period, no overrun). Then the cost of one ``dm_env`` step of each of the
machine's tasks on the reduced model (median of :data:`STEPS` steps, several interleaved repeats; the target
for its Python overhead is < 50 us: the whole step, integration included, is an upper bound of it). The load
average is printed before and after: on a busy machine the figures say more about the others than about us.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from .drive import BUDGET, Outcome, live_view, prepare, run
from .drive_input import Script
from .registry import get, machines

SECONDS = 60.0  # s of each paced session
STEPS = 2000  # env steps per timed repeat
REPEATS = 5  # interleaved repeats of the env step timing
ENV_TARGET = 50e-6  # s: Python overhead of one reduced env step


def _load() -> str:
    return "load average " + ", ".join(f"{v:.2f}" for v in os.getloadavg())


def session(machine_name: str, model: str, seconds: float, folder: Path) -> Outcome:
    """One paced session of ``seconds`` s with every command held at a quarter of its range from neutral."""
    machine = get(machine_name)
    spec = machine.drive()
    held = {c.name: c.neutral + 0.25 * (c.high - c.neutral) for c in spec.controls if not c.toggle}
    script = folder / f"{machine_name}_{model}.jsonl"
    script.write_text(json.dumps({"t": 0.0, **held}) + "\n" + json.dumps({"t": seconds}) + "\n", encoding="utf-8")
    prepared = prepare(machine, model)
    view = live_view(prepared, 0)
    try:
        outcome = run(prepared, Script(script, spec), str(script), folder / f"{machine_name}_{model}.mcap", view)
    finally:
        view.close()
    return outcome


def env_step_costs(machine_name: str) -> dict[str, np.ndarray]:
    """Seconds per ``env.step`` of each task of the machine on the reduced model, one median per repeat."""
    from .suite import load, tasks  # noqa: PLC0415 - dm_control loads only for this bench

    envs = {name: load(machine_name, name, "reduced") for name in tasks().get(machine_name, {})}
    costs: dict[str, list[float]] = {name: [] for name in envs}
    for _ in range(REPEATS):
        for name, env in envs.items():
            spec = env.action_spec()
            action = np.zeros(spec.shape) if not hasattr(spec, "minimum") else 0.5 * (spec.minimum + spec.maximum)
            env.reset()
            times = np.empty(STEPS)
            for i in range(STEPS):
                start = time.perf_counter()
                if env.step(action).last():
                    env.reset()
                times[i] = time.perf_counter() - start
            costs[name].append(float(np.median(times)))
    return {name: np.array(c) for name, c in costs.items()}


def bench(args: argparse.Namespace) -> int:
    """Print the sessions' latency and the env step costs of the chosen (or every drivable) machine; exit 0."""
    chosen = [m for m in (args.machine or machines()) if get(m).drive is not None]
    seconds = args.duration or SECONDS
    print(f"bench --drive: {seconds:g} s paced sessions; {_load()}")
    with tempfile.TemporaryDirectory(prefix="bondbench-drive-bench-") as tmp:
        for name in chosen:
            for model in ("reduced", "fullbody"):
                outcome = session(name, model, seconds, Path(tmp))
                latency, wake, work = outcome.latency, outcome.metrics["wake"], outcome.metrics["work"]
                verdict = "on target" if latency.on_target else f"OFF target (p99 < {100 * BUDGET:.0f}%, no overrun)"
                print(f"{name} {model} at {1 / latency.period:g} Hz: {latency.text()} - {verdict}", flush=True)
                print(f"  of which waking up late: median {1e3 * wake['median']:.3f} ms, p99 {1e3 * wake['p99']:.3f} "
                      f"ms, max {1e3 * wake['max']:.3f} ms; {wake['overruns']} of the overruns woke more than a period "
                      f"late (the system's wake-up: the recorder stops short of each tick); "
                      f"{outcome.metrics['drive']['behind_s']:.2f} s behind the wall clock at the end",
                      flush=True)  # fmt: skip
                print(f"  with the sample read out after the step: p99 {1e3 * work['p99']:.3f} ms, max "
                      f"{1e3 * work['max']:.3f} ms; scheduling: {outcome.metrics['drive']['scheduling']}",
                      flush=True)  # fmt: skip
            for task, costs in env_step_costs(name).items():
                mark = "under" if np.median(costs) < ENV_TARGET else "OVER"
                print(f"{name}/{task} reduced env.step: {1e6 * np.median(costs):.1f} us (median of {REPEATS} repeats, "
                      f"{1e6 * costs.min():.1f}..{1e6 * costs.max():.1f}), {mark} the {1e6 * ENV_TARGET:g} us target "
                      f"for its Python overhead (integration included)", flush=True)  # fmt: skip
    print(f"after: {_load()}")
    return 0
