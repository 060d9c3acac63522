"""The validation suite: every built-in scenario on both models, analytical checks, one report, exit 0/1.

The plots are drawn in :data:`PLOT_WORKERS` worker processes while the models run: each machine's paper figures
and comfort plot as soon as its last scenario has run, each scenario's overlay (on request) as soon as it has.
"""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path

from bondbench.mjcf.errors import BondbenchError

from .bench import measure
from .formatting import pct
from .harness import run
from .outputs import ReportLock
from .registry import builtin, get, machines, resolve
from .report import Drawn, by_machine, draw_machine, draw_overlay, write_report
from .results import Check, Outcome
from .scenarios import Scenario
from .tables import worst_per_scenario

FRONTIER_REPEAT = 3  # interleaved warm repeats of each frontier point (``bondbench bench`` takes --repeat)
PLOT_WORKERS = 2  # processes drawing the report's plots beside the one running the models


class ReportError(BondbenchError):
    """The report directory cannot be written."""


def select(machine_names: Sequence[str] | None, names: Sequence[str] | None, quick: bool) -> list[Scenario]:
    """The scenarios a validate call runs, in registry order."""
    if names:
        chosen = [s for name in names for s in resolve(name)]
    else:
        chosen = list(builtin().values())
        if quick:
            chosen = [s for s in chosen if s.name in get(s.machine).quick]
    if machine_names:
        chosen = [s for s in chosen if s.machine in machine_names]
    return chosen


def mjcf_for(scenario: Scenario, mjcf: Path | None) -> Path | None:
    """The user's MJCF for machines whose model can be swapped (they have a contract check), else None."""
    return mjcf if get(scenario.machine).check is not None else None


def _status(outcome: Outcome) -> str:
    if outcome.flags:
        return f"IMPLAUSIBLE {outcome.flags[0]}" + (
            f" (+{len(outcome.flags) - 1} more)" if len(outcome.flags) > 1 else ""
        )
    if outcome.checks:
        worst = max(outcome.checks, key=lambda c: c.nrmse / c.tolerance)
        return f"{'ok  ' if outcome.passed else 'FAIL'} worst {worst.signal} {pct(worst.nrmse)}"
    worst_m = max(outcome.metrics, key=lambda m: m.nrmse)
    return f"finding: worst {worst_m.signal} {pct(worst_m.nrmse)}"


def validate(
    machine_names: Sequence[str] | None = None,
    names: Sequence[str] | None = None,
    quick: bool = False,
    report_dir: Path = Path("report"),
    mjcf: Path | None = None,
    logs: bool = True,
    reduced: str | None = None,
    overlays: bool = False,
    frontier: bool = False,
    jobs: int = 1,
) -> int:
    """Run the suite, write ``report_dir/report.md`` with plots and MCAP logs; 0 if everything passed.

    ``reduced`` names the reduced variant of the machines that have it (None: each machine's default);
    ``overlays`` adds one overlay plot per scenario (the paper's figures are always drawn);
    ``frontier`` adds each machine's speed/accuracy frontier (``bondbench bench`` on its bench scenario);
    ``jobs`` scenarios run at once in as many processes (1: one after the other, the timings undisturbed)."""
    if jobs < 1:
        raise BondbenchError(f"--jobs must be >= 1, got {jobs}")
    scenarios = select(machine_names, names, quick)
    if not scenarios:
        raise BondbenchError("no scenario matches the given --machine/--scenario")
    if reduced is not None and not any(reduced in get(s.machine).variants for s in scenarios):
        raise BondbenchError(f"no chosen machine has a reduced variant {reduced!r}")
    log_dir, plots = report_dir / "logs", report_dir / "plots"
    try:
        if logs:
            log_dir.mkdir(parents=True, exist_ok=True)
        plots.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ReportError(f"{report_dir}: cannot create the report directory ({err.strerror})") from None
    with ReportLock(report_dir):
        return _run_suite(scenarios, report_dir, log_dir if logs else None, mjcf, reduced, overlays, frontier, jobs)


def _run_suite(
    scenarios: Sequence[Scenario],
    report_dir: Path,
    log_dir: Path | None,
    mjcf: Path | None,
    reduced: str | None,
    overlays: bool,
    frontier: bool,
    jobs: int,
) -> int:
    """Run ``scenarios`` (plots drawn beside them in worker processes), write the report, print the summary; 0 if
    every check passed."""
    pool = ProcessPoolExecutor(max_workers=PLOT_WORKERS, initializer=_quiet_worker)
    try:
        return _run_and_report(scenarios, report_dir, log_dir, mjcf, reduced, overlays, frontier, pool, jobs)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run_one(scenario: Scenario, log_dir: Path | None, mjcf: Path | None, reduced: str | None) -> tuple[Outcome, float]:
    """One scenario of the suite (here or in a runner process) and its wall time (s)."""
    t0 = time.perf_counter()
    log = log_dir / f"{scenario.name}.mcap" if log_dir else None
    variant = reduced if reduced in get(scenario.machine).variants else None
    outcome = run(scenario, log=log, mjcf=mjcf_for(scenario, mjcf), reduced=variant)
    return outcome, time.perf_counter() - t0


def _runs(
    scenarios: Sequence[Scenario], log_dir: Path | None, mjcf: Path | None, reduced: str | None, jobs: int
) -> Iterator[tuple[Outcome, float]]:
    """Each scenario's outcome and wall time, in order: one after the other here (``jobs`` 1), or ``jobs`` at once in
    runner processes (each scenario's two models still timed in one process, interleaved)."""
    if jobs == 1:
        yield from (run_one(s, log_dir, mjcf, reduced) for s in scenarios)
        return
    with ProcessPoolExecutor(max_workers=jobs, initializer=_quiet_worker) as runners:
        futures = [runners.submit(run_one, s, log_dir, mjcf, reduced) for s in scenarios]
        try:
            yield from (f.result() for f in futures)
        finally:
            for f in futures:
                f.cancel()


def _quiet_worker() -> None:
    """A plot worker leaves Ctrl-C to the main process (which ends it), so an interrupt prints no worker traceback."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_and_report(
    scenarios: Sequence[Scenario],
    report_dir: Path,
    log_dir: Path | None,
    mjcf: Path | None,
    reduced: str | None,
    overlays: bool,
    frontier: bool,
    pool: ProcessPoolExecutor,
    jobs: int,
) -> int:
    outcomes: list[Outcome] = []
    pictures: dict[str, Future[Path]] = {}
    drawings: dict[str, Future[Drawn]] = {}
    last = {s.machine: i for i, s in enumerate(scenarios)}  # where each machine's scenarios end
    started = time.perf_counter()
    # no suite-wide warm-up: the harness runs each scenario's models once untimed before timing them (a
    # machine's first scenario does not compile what a later one needs, e.g. the loader's bump kernels)
    for i, (scenario, (outcome, seconds)) in enumerate(zip(scenarios, _runs(scenarios, log_dir, mjcf, reduced, jobs),
                                                           strict=True)):  # fmt: skip
        outcomes.append(outcome)
        if overlays and outcome.compared:
            pictures[scenario.name] = pool.submit(draw_overlay, outcome, report_dir)
        if last[scenario.machine] == i:
            group = [o for o in outcomes if o.scenario.machine == scenario.machine]
            drawings[scenario.machine] = pool.submit(draw_machine, scenario.machine, group, report_dir)
        print(f"[{i + 1}/{len(scenarios)}] {scenario.name:36s} {_status(outcome)}  ({seconds:.1f} s)", flush=True)
    groups = by_machine(outcomes)
    analytic: list[tuple[Check, str]] = [
        item for name in machines() if name in groups for item in get(name).analytic([o.scenario for o in groups[name]])
    ]
    all_checks = [c for o in outcomes for c in o.checks] + [c for c, _ in analytic]
    failed = [c for c in all_checks if not c.passed]
    wall = time.perf_counter() - started
    frontiers = []
    for name in groups if frontier else ():
        print(f"measuring the {name}'s speed/accuracy frontier ...", flush=True)
        machine = get(name)
        variant = reduced if reduced in machine.variants else None
        scenario = builtin()[machine.bench.scenario]
        own = mjcf if machine.check else None
        frontiers.append(measure(machine, scenario, FRONTIER_REPEAT, own, reduced=variant))
    print(f"writing {report_dir / 'report.md'} and its plots ...", flush=True)
    drawn = {name: future.result() for name, future in drawings.items()}
    overlay_files = {name: future.result() for name, future in pictures.items()}
    write_report(report_dir, outcomes, analytic, wall, drawn, overlay_files, frontiers, jobs)
    print()
    print(worst_per_scenario(outcomes))
    for c, _ in analytic:
        verdict = f"<= {pct(c.tolerance)}: ok" if c.passed else f"> {pct(c.tolerance)}: FAIL"
        print(f"{c.scenario}: {pct(c.nrmse)} {verdict}")
    print(f"\n{len(all_checks) - len(failed)} of {len(all_checks)} checks passed; report: {report_dir / 'report.md'}")
    for c in failed:
        print(
            f"FAIL {c.scenario} {c.signal}: NRMSE {pct(c.nrmse)} > {pct(c.tolerance)}, worst miss "
            f"{c.peak_error:.3g} at t = {c.worst_t:.3f} s",
            file=sys.stderr,
        )
    implausible = [o for o in outcomes if o.flags]
    for o in implausible:
        for line in o.flags:
            print(f"IMPLAUSIBLE {o.scenario.name} {line}", file=sys.stderr)
    return 1 if failed or implausible else 0
