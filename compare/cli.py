"""The ``bondbench`` command: run, validate, bench, scenarios, inspect, check, drive.

Every user error ends in one line on stderr and exit code 2; a failed validation or check exits 1; success 0.
Machine names and each machine's own ``run`` options come from the registry.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path

import mujoco

from bondbench.mjcf import MJCF_DIR
from bondbench.mjcf.errors import BondbenchError

from .formatting import pct
from .harness import run
from .outputs import check_output, check_report_folder, write_text
from .provenance import version
from .registry import builtin, get, machines, pick, resolve
from .results import MODELS
from .tables import print_outcome


class UsageError(BondbenchError):
    """A command-line argument that is wrong."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors."""

    def error(self, message: str):  # noqa: D401 - argparse's signature
        where = self.prog.removeprefix("bondbench").strip()  # main() prints the "bondbench: error:" prefix
        raise UsageError(f"{where}: {message}" if where else message)


def _existing(path: str) -> Path:
    """An MJCF file, or the name of a built-in model folder (``loader``, ``compact_loader``)."""
    out = Path(path)
    if out.is_file():
        return out
    builtin_scene = MJCF_DIR / path / "scene.xml"
    if "/" not in path and builtin_scene.is_file():
        return builtin_scene
    raise argparse.ArgumentTypeError(f"{path}: no such file (nor a built-in model folder)")


def _port(text: str) -> int:
    """A TCP port number, 0 (any free port) to 65535."""
    try:
        port = int(text)
    except ValueError:
        port = -1
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{text}: not a port number (0..65535)")
    return port


class _Version(argparse.Action):
    """``--version``: bondbench's version, looked up only when asked for."""

    def __init__(self, option_strings: list[str], dest: str, **kwargs) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, help="show the version and exit")

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        print(f"bondbench {version()}")
        parser.exit()


def _swappable() -> list[str]:
    """Machines whose model a user's MJCF may replace (they have a contract check)."""
    return [name for name, m in machines().items() if m.check is not None]


def _variants() -> list[str]:
    """Every reduced-model variant some machine has (``--reduced``), in registry order."""
    return list(dict.fromkeys(v for m in machines().values() for v in m.variants))


def _add_sweep(sub) -> None:
    """The ``sweep`` command and its options."""
    sweep_p = sub.add_parser("sweep", help="run a sweep file: many variants of one scenario, a tidy results table")
    sweep_p.add_argument("file", type=Path, help="sweep TOML file (format: README, Sweeps)")
    sweep_p.add_argument("--out", type=Path, default=Path("sweep"), help="results folder (default sweep)")
    sweep_p.add_argument("--runner", choices=["dask", "processes", "local"], default="dask",
                         help="dask (default: a local cluster, or --scheduler's), processes, or local")  # fmt: skip
    sweep_p.add_argument("--workers", type=int, help="worker processes (default: this machine's CPUs)")
    sweep_p.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    sweep_p.add_argument("--yes", action="store_true", help="run more than 1000 variants")
    sweep_p.add_argument("--logs", action="store_true", help="write one MCAP log per variant (OUT/logs)")
    sweep_p.add_argument("--no-plots", action="store_true", help="skip the summary plots")


def build_parser(only: str | None = None, command: str | None = None) -> argparse.ArgumentParser:
    """The ``bondbench`` parser; ``only`` (a machine name): just ``run ONLY``, the one machine imported (a
    ``run`` loads neither the other machines' models nor what the other commands need); ``command="sweep"``: just
    ``sweep``, no machine imported."""
    parser = _Parser(prog="bondbench", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action=_Version)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    if command == "sweep":
        _add_sweep(sub)
        return parser

    run_p = sub.add_parser("run", help="run one scenario on one or both models and write an MCAP log")
    machine_sub = run_p.add_subparsers(dest="machine", required=True, parser_class=_Parser, metavar="MACHINE")
    for name, machine in ({only: get(only)} if only else machines()).items():
        one = machine_sub.add_parser(name, help=machine.description)
        one.add_argument("--model", choices=["reduced", "fullbody", "both"], default="both", help="default both")
        one.add_argument(
            "--scenario",
            metavar="NAME|FILE.toml[:NAME]",
            help="built-in scenario name, a scenario file with one scenario, or FILE.toml:NAME for one of several "
            "(overrides the options below)",
        )
        machine.add_run_arguments(one)
        if machine.variants:
            one.add_argument("--reduced", choices=machine.variants, default=machine.default_variant,
                             help=f"reduced model variant (default {machine.default_variant})")  # fmt: skip
        one.add_argument("--out", type=Path, default=Path("run.mcap"), help="MCAP file to write (default run.mcap)")
        one.add_argument("--force", action="store_true", help="write --out over an existing file that is not a log")
        if machine.check is not None:
            one.add_argument("--mjcf", type=_existing, help=f"your own {name} MJCF, or a built-in model folder")
    if only:
        return parser

    names = list(machines())
    val = sub.add_parser("validate", help="run the validation suite and write a report")
    val.add_argument("--machine", choices=names, action="append", help="only this machine (repeatable)")
    val.add_argument("--scenario", action="append", help="only this scenario name or file (repeatable)")
    val.add_argument("--quick", action="store_true", help="one scenario per family")
    val.add_argument("--report", type=Path, default=Path("report"), help="report directory")
    val.add_argument("--mjcf", type=_existing, help=f"run the {'/'.join(_swappable())} scenarios on your own MJCF")
    val.add_argument("--no-logs", action="store_true", help="do not write the MCAP logs (the report only)")
    val.add_argument("--force", action="store_true", help="write into a --report folder that holds other files")
    val.add_argument("--overlays", action=argparse.BooleanOptionalAction, default=False,
                     help="draw one overlay plot per scenario (default: not drawn; --no-overlays, the default, "
                     "leaves them out)")  # fmt: skip
    val.add_argument("--frontier", action="store_true", help="add each machine's speed/accuracy frontier (bench)")
    val.add_argument("--jobs", type=int, default=1, help="scenarios run at once, each in its own process (default 1: "
                     "one at a time; more is faster on more cores but times each model beside the others)")  # fmt: skip
    if _variants():
        val.add_argument("--reduced", choices=_variants(), help="reduced model variant of the machines that have it "
                         "(default: each machine's own)")  # fmt: skip

    from . import bench as bench_cmd  # noqa: PLC0415 - `run` (the parser above) loads neither bench nor inspect
    from . import inspect as inspect_cmd  # noqa: PLC0415

    bench_cmd.add_parser(sub, _existing, _variants())

    scen = sub.add_parser("scenarios", help="list the built-in scenarios")
    scen.add_argument("--signals", action="store_true", help="also list every signal name with its unit")

    comfort_p = sub.add_parser("comfort", help="ISO 2631-1 ride comfort of both models: a_w, VDV, a_v and checks")
    with_comfort = [n for n, m in machines().items() if m.comfort]
    comfort_p.add_argument("--machine", choices=with_comfort, action="append", help="only this machine (repeatable)")
    comfort_p.add_argument("--scenario", action="append", help="scenario name or file (default: the comfort runs)")
    comfort_p.add_argument("--out", type=Path, default=Path("comfort"), help="directory of comfort.md and its plot")

    inspect_cmd.add_parser(sub)
    ren = sub.add_parser("render", help="offscreen video of both models of a run (MUJOCO_GL=egl when headless)")
    ren.add_argument("source", metavar="LOG_OR_SCENARIO", help="an MCAP log, a scenario name or FILE.toml[:NAME]")
    ren.add_argument("--out", type=Path, required=True, metavar="FILE.mp4|gif", help="video to write")
    ren.add_argument("--force", action="store_true", help="write --out over an existing file")
    ren.add_argument("--fps", type=float, default=20.0, help="frames per second of the video (default 20)")
    ren.add_argument("--size", default="480x270", metavar="WxH", help="frame size in pixels (default 480x270)")
    ren.add_argument("--seconds", type=float, help="render only the first SECONDS s of the run (default: all)")
    ren.add_argument("--mjcf", type=_existing, help="the scenario on your own MJCF (a scenario source only)")
    _add_sweep(sub)

    drivable = [n for n, m in machines().items() if m.drive is not None]
    drive_p = sub.add_parser("drive", help="drive one model in real time from the keyboard or a script, recorded to "
                             "MCAP and shown live in Foxglove")  # fmt: skip
    drive_p.add_argument("machine", choices=drivable, metavar="MACHINE", help=f"one of {', '.join(drivable)}")
    drive_p.add_argument("--model", choices=list(MODELS), default="reduced", help="default reduced")
    drive_p.add_argument("--input", default="keyboard", metavar="keyboard|FILE",
                         help="the keyboard (default) or a JSON-lines script (README: Drive it live)")  # fmt: skip
    drive_p.add_argument("--out", type=Path, default=Path("drive.mcap"), help="MCAP file to write (default drive.mcap)")
    drive_p.add_argument("--port", type=_port, default=8765, help="live view's WebSocket port (default 8765; 0: any)")
    drive_p.add_argument("--no-live", action="store_true", help="no live view (the log only)")
    drive_p.add_argument("--force", action="store_true", help="write --out over an existing file that is not a log")

    check = sub.add_parser("check", help="check an MJCF against a machine's contract (mjcf/<machine>/README.md)")
    check.add_argument("file", type=Path, help="scene MJCF (includes the machine; has the floor)")
    check.add_argument("--machine", choices=_swappable(), help="whose contract (default: the only one there is)")
    return parser


def cmd_run(args: argparse.Namespace) -> int:
    machine = get(args.machine)
    if args.scenario:
        scenario = pick(args.scenario)  # a name, a one-scenario file, or FILE.toml:NAME
    else:
        scenario = machine.scenario_from_args(args)
        if scenario is None:
            raise UsageError(f"run {machine.name}: give --scenario (see `bondbench scenarios`)")
    if scenario.machine != machine.name:
        raise UsageError(f"scenario {scenario.name} is a {scenario.machine} scenario, not {machine.name}")
    mjcf = getattr(args, "mjcf", None)
    inputs = [*machine.mjcf_files(mjcf), *([Path(scenario.source)] if Path(scenario.source).is_file() else [])]
    check_output(args.out, inputs, args.force)
    models = MODELS if args.model == "both" else (args.model,)
    outcome = run(scenario, models, log=args.out, mjcf=mjcf, reduced=getattr(args, "reduced", None))
    print_outcome(outcome)
    print(f"wrote {args.out}")
    return 0 if outcome.passed else 1


def cmd_validate(args: argparse.Namespace) -> int:
    from .validate import validate  # noqa: PLC0415 - plotting is imported only by the commands that draw

    chosen = args.machine
    if args.mjcf is not None:
        fixed = [m for m in chosen or [] if m not in _swappable()]
        if fixed:
            raise UsageError(f"--mjcf swaps the model of {', '.join(_swappable())}; drop --machine {fixed[0]}")
        chosen = chosen or _swappable()
    check_report_folder(args.report, args.force)
    return validate(
        machine_names=chosen,
        names=args.scenario,
        quick=args.quick,
        report_dir=args.report,
        mjcf=args.mjcf,
        logs=not args.no_logs,
        reduced=getattr(args, "reduced", None),
        overlays=args.overlays,
        jobs=args.jobs,
        frontier=args.frontier,
    )


def cmd_bench(args: argparse.Namespace) -> int:
    if args.drive:
        from .drive_bench import bench  # noqa: PLC0415 - the live server's package loads for this bench only

        return bench(args)
    chosen = args.machine or list(machines())
    if args.mjcf is not None and (len(chosen) != 1 or chosen[0] not in _swappable()):
        raise UsageError(f"--mjcf swaps one machine's model: use it with --machine ({', '.join(_swappable())})")
    from . import bench as bench_cmd  # noqa: PLC0415 - imported by the command that needs it

    return bench_cmd.run(args)


def cmd_inspect(args: argparse.Namespace) -> int:
    from . import inspect as inspect_cmd  # noqa: PLC0415 - imported by the command that needs it

    return inspect_cmd.run(args)


def cmd_scenarios(args: argparse.Namespace) -> int:
    for scenario in builtin().values():
        mark = "" if scenario.checked else "  (finding, not checked)"
        print(f"{scenario.name:40s} {scenario.machine:7s} {scenario.duration:5.1f} s  {scenario.description}{mark}")
    if args.signals:
        for name, machine in machines().items():
            print(f"\n{name} signals:")
            for s in machine.signals:
                print(f"  {s.name:16s} {s.unit:4s} {s.description}")
    return 0


def cmd_comfort(args: argparse.Namespace) -> int:
    """Both models on each scenario, then the comfort table, plot and notes per machine (stdout and
    ``--out/comfort.md``); exit 1 when a comfort check (a scenario's comfort tolerance) fails."""
    from .comfort import check_scenario, is_comfort, section  # noqa: PLC0415 - it draws: plotting imported here

    chosen = args.machine or [n for n, m in machines().items() if m.comfort]
    if args.scenario:
        scenarios = [s for name in args.scenario for s in resolve(name)]
    else:
        scenarios = [s for s in builtin().values() if s.machine in chosen and get(s.machine).comfort.selected(s)]
    for s in scenarios:
        if get(s.machine).comfort is None or s.machine not in chosen:
            raise UsageError(f"comfort: scenario {s.name} is a {s.machine} scenario; comfort runs {', '.join(chosen)}")
        check_scenario(s, get(s.machine).comfort)
    outcomes = []
    for i, s in enumerate(scenarios, start=1):
        outcomes.append(run(s))
        print(f"[{i}/{len(scenarios)}] {s.name}", flush=True)
    try:
        (args.out / "plots").mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UsageError(f"{args.out}: cannot write the comfort report ({err.strerror})") from None
    lines = []
    for name in chosen:
        group = [o for o in outcomes if o.scenario.machine == name]
        lines += section(group, get(name).comfort, args.out / "plots", args.out, name)
    write_text(args.out / "comfort.md", "\n".join(lines))
    print("\n".join(lines))
    failed = [c for o in outcomes for c in o.checks if is_comfort(c) and not c.passed]
    for c in failed:
        print(f"FAIL {c.scenario} {c.signal}: {pct(c.nrmse)} > {pct(c.tolerance)}", file=sys.stderr)
    return 1 if failed else 0


def cmd_check(args: argparse.Namespace) -> int:
    """Print every problem (stdout, one a line) and a summary (stderr): exit 0 when none, 1 when some.

    A missing or unreadable file raises :class:`~bondbench.mjcf.errors.ModelFileError` (exit 2).
    """
    swappable = _swappable()
    if args.machine is None and len(swappable) != 1:
        raise UsageError(f"check: name the machine with --machine ({', '.join(swappable)})")
    name = args.machine or swappable[0]
    problems = get(name).check(args.file)
    for line in problems:
        print(line)
    if problems:
        count = f"{len(problems)} problem{'s' if len(problems) > 1 else ''}"
        print(f"bondbench: error: {args.file}: {count} against the {name} contract", file=sys.stderr)
        return 1
    print(f"{args.file}: follows the {name} contract")
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    from . import render  # noqa: PLC0415 - mujoco's renderer is imported only by the command that needs it

    try:
        width, height = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        raise UsageError(f"render: --size {args.size}: give WIDTHxHEIGHT in pixels, e.g. 480x270") from None
    if not (16 <= width <= 3840 and 16 <= height <= 2160) or args.fps <= 0 or (args.seconds or 1) <= 0:
        raise UsageError("render: need 16..3840 x 16..2160 pixels, --fps > 0 and --seconds > 0")
    source = Path(args.source.rsplit(":", 1)[0]) if not args.source.endswith(".mcap") else Path(args.source)
    check_output(args.out, [source] if source.is_file() else [], args.force)
    if args.source.endswith(".mcap"):
        track = render.from_log(Path(args.source))
    else:
        track = render.from_scenario(pick(args.source), args.mjcf)
    count = render.render(track, args.out, fps=args.fps, size=(width, height), seconds=args.seconds)
    print(f"wrote {args.out} ({count} frames, {count / args.fps:.1f} s at {args.fps:g} fps)")
    return 0


def cmd_drive(args: argparse.Namespace) -> int:
    """A real-time session; exit 0 when it ran to its end, 130 when Ctrl-C stopped it (the log closed either way)."""
    from . import drive, drive_input  # noqa: PLC0415 - the live server's package loads for this command only

    machine = get(args.machine)
    script = None if args.input == "keyboard" else Path(args.input)
    check_output(args.out, [*machine.mjcf_files(None), *([script] if script else [])], args.force)
    source = drive_input.Script(script, machine.drive()) if script else None
    session = drive.prepare(machine, args.model)
    view = None
    if not args.no_live:
        view = drive.live_view(session, args.port)
        print(f"live view: {view.url} (Foxglove: Open connection > Foxglove WebSocket)", flush=True)
    print(f"driving the {args.model} {machine.name} at {1 / session.period:g} Hz from "
          f"{script or 'the keyboard'}; recording {args.out}", flush=True)  # fmt: skip
    try:
        source = source or drive_input.Keyboard(session.spec)
        outcome = drive.run(session, source, str(script or "keyboard"), args.out, view)
    finally:
        if view is not None:
            view.close()
    print(outcome.latency.text())
    print(f"wrote {args.out} ({outcome.status}{': ' + outcome.error if outcome.error else ''}; "
          f"{outcome.duration:.2f} s simulated in {outcome.wall:.2f} s)")  # fmt: skip
    return 130 if outcome.status == "aborted" else 0


def cmd_sweep(args: argparse.Namespace) -> int:
    """Run a sweep; exit 0 when every variant ran and passed its checks, 1 when one failed or missed one."""
    from .sweep import load
    from .sweep_run import run_sweep  # Dask, pandas and pyarrow load only for this command

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"sweep: --workers must be >= 1, got {args.workers}")
    table = run_sweep(load(args.file), args.out, runner=args.runner, workers=args.workers, scheduler=args.scheduler,
                      yes=args.yes, logs=args.logs, plots=not args.no_plots, progress=True)  # fmt: skip
    per_variant = table.groupby("variant")
    failed = int((per_variant["status"].first() == "failed").sum())
    missed = int(table["passed"].eq(False).groupby(table["variant"]).any().sum()) if "passed" in table else 0
    print(f"{per_variant.ngroups} variants ({table.attrs['skipped']} done before): {failed} failed, {missed} outside "
          f"a tolerance; wrote {args.out / 'results.parquet'} and {args.out / 'results.csv'}")  # fmt: skip
    return 1 if failed or missed else 0


COMMANDS = {
    "run": cmd_run,
    "validate": cmd_validate,
    "bench": cmd_bench,
    "scenarios": cmd_scenarios,
    "check": cmd_check,
    "comfort": cmd_comfort,
    "inspect": cmd_inspect,
    "render": cmd_render,
    "sweep": cmd_sweep,
    "drive": cmd_drive,
}


@contextlib.contextmanager
def captured_warnings() -> Iterator[list[str]]:
    """Collect MuJoCo's and Python's (numpy's) warnings instead of letting them print on stderr, so that an error
    stays one line; yields the list they are appended to, as one-line texts."""
    notes: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda text: notes.append("MuJoCo: " + " ".join(text.split())))
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield notes
            notes += [" ".join(f"{w.category.__name__}: {w.message}".split()) for w in caught]
    finally:
        mujoco.set_mju_user_warning(previous)


def _folded(message: str, notes: list[str]) -> str:
    """``message`` with the distinct warnings seen before it, on one line."""
    seen = list(dict.fromkeys(notes))
    return message + (f" (warnings before it: {'; '.join(seen)})" if seen else "")


def main(argv: list[str] | None = None) -> int:
    with captured_warnings() as notes:
        status = _main(argv, notes)
    if notes and status == 0:
        for note in dict.fromkeys(notes):
            print(f"note: {note}")
    return status


def _parser_for(argv: list[str]) -> argparse.ArgumentParser:
    """For ``run MACHINE ...`` of a machine that :func:`~.registry.get` finds alone, a parser of that one command
    (the other machines are never imported); else the whole parser."""
    if len(argv) >= 2 and argv[0] == "run" and not argv[1].startswith("-"):
        try:
            return build_parser(only=get(argv[1]).name)
        except BondbenchError:  # not a machine: the whole parser names the choices
            pass
    if argv[:1] == ["sweep"]:  # the sweep file names its machine: the sweep imports that one alone
        return build_parser(command="sweep")
    return build_parser()


def _main(argv: list[str] | None, notes: list[str]) -> int:
    try:
        args = _parser_for(sys.argv[1:] if argv is None else argv).parse_args(argv)
        return COMMANDS[args.command](args)
    except BondbenchError as err:
        text = str(err).removeprefix("bondbench: ").removeprefix("error: ")
        print(f"bondbench: error: {_folded(text, notes)}", file=sys.stderr)
        notes.clear()
        return 2
    except KeyboardInterrupt:
        print("bondbench: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading: not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
