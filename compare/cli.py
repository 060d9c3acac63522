"""The ``bondbench`` command: run, validate, bench, scenarios, inspect.

Every user error ends in one line on stderr and exit code 2; a failed validation exits 1; success 0.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from bondbench.mjcf import MJCF_DIR
from bondbench.mjcf.errors import BondbenchError

from .scenarios import CONTROLS, MAX_SAMPLES, RIGS, Scenario, ScenarioError, builtin, resolve


class UsageError(BondbenchError):
    """A command-line argument that is wrong."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors."""

    def error(self, message: str):  # noqa: D401 - argparse's signature
        raise UsageError(f"{self.prog}: {message}")


def _positive(kind: str):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{kind} must be a number, got {text!r}") from None
        if not value > 0 or value == float("inf"):
            raise argparse.ArgumentTypeError(f"{kind} must be a positive finite number, got {text!r}")
        return value

    return parse


def _writable(path: str) -> Path:
    out = Path(path)
    if out.exists() and out.is_dir():
        raise argparse.ArgumentTypeError(f"{path} is a directory, not a file")
    if not out.parent.exists():
        raise argparse.ArgumentTypeError(f"{out.parent} does not exist")
    return out


def _existing(path: str) -> Path:
    """An MJCF file, or the name of a built-in model folder (``loader``, ``compact_loader``)."""
    out = Path(path)
    if out.is_file():
        return out
    builtin_scene = MJCF_DIR / path / "scene.xml"
    if "/" not in path and builtin_scene.is_file():
        return builtin_scene
    raise argparse.ArgumentTypeError(f"{path}: no such file (nor a built-in model folder)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="bondbench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="run one scenario on one or both models and write an MCAP log")
    run.add_argument("machine", choices=["truck", "loader"])
    run.add_argument("--model", choices=["reduced", "fullbody", "both"], default="both")
    run.add_argument("--scenario", help="built-in scenario name or scenario file (overrides the options below)")
    run.add_argument("--speed", type=_positive("speed (km/h)"), default=60.0, help="truck speed, km/h")
    run.add_argument("--control", choices=CONTROLS, default="passive")
    run.add_argument("--rig", choices=RIGS, default="vertical")
    run.add_argument("--bump-height", type=_positive("bump height (m)"), default=0.03)
    run.add_argument("--bump-length", type=_positive("bump length (m)"), default=1.0)
    run.add_argument("--duration", type=_positive("duration (s)"), default=3.0)
    run.add_argument("--sample-rate", type=_positive("sample rate (Hz)"), default=500.0)
    run.add_argument("--out", type=_writable, default=Path("run.mcap"), help="MCAP file to write")
    run.add_argument("--mjcf", type=_existing, help="your own loader MJCF, or a built-in one: compact_loader")

    val = sub.add_parser("validate", help="run the validation suite and write a report")
    val.add_argument("--machine", choices=["truck", "loader"], action="append", help="only this machine (repeatable)")
    val.add_argument("--scenario", action="append", help="only this scenario name or file (repeatable)")
    val.add_argument("--quick", action="store_true", help="one scenario per family")
    val.add_argument("--report", type=Path, default=Path("report"), help="report directory")
    val.add_argument("--mjcf", type=_existing, help="run the loader scenarios on your own loader MJCF")
    val.add_argument("--no-logs", action="store_true", help="do not write the MCAP logs (the report only)")

    bench = sub.add_parser("bench", help="speed and accuracy of the models and integrator settings")
    bench.add_argument("--machine", choices=["truck", "loader"], default="truck")
    bench.add_argument("--repeat", type=int, default=3, help="timed repetitions (the best is kept)")
    bench.add_argument("--mjcf", type=_existing, help="benchmark your own loader MJCF")

    scen = sub.add_parser("scenarios", help="list the built-in scenarios")
    scen.add_argument("--signals", action="store_true", help="also list every signal name with its unit")

    from . import check as check_cmd
    from . import inspect as inspect_cmd

    inspect_cmd.add_parser(sub)
    check_cmd.add_parser(sub)
    return parser


def truck_scenario_from_args(args: argparse.Namespace) -> Scenario:
    """A one-off truck scenario from ``run`` options, with the built-in truck tolerances."""
    template = builtin()["truck_rig_60kmh_passive"]
    from dataclasses import replace

    samples = args.duration * args.sample_rate
    if not 1 <= samples <= MAX_SAMPLES:
        raise UsageError(f"run: --duration {args.duration:g} s at --sample-rate {args.sample_rate:g} Hz gives "
                         f"{samples:.3g} samples; need 1 .. {MAX_SAMPLES:g}")  # fmt: skip
    name = f"truck_{args.rig}_{args.speed:g}kmh_{args.control}".replace(".", "p")
    return replace(
        template,
        name=name,
        description="from the command line",
        duration=args.duration,
        sample_rate=args.sample_rate,
        speed_kmh=args.speed,
        control=args.control,
        rig=args.rig,
        bump_height=args.bump_height,
        bump_length=args.bump_length,
        checked=args.rig == "vertical",
        source="command line",
    )


def cmd_run(args: argparse.Namespace) -> int:
    from .harness import MODELS, run
    from .report import print_outcome

    if args.scenario:
        scenarios = resolve(args.scenario)
        if len(scenarios) != 1:
            raise UsageError(f"--scenario {args.scenario} holds {len(scenarios)} scenarios; name one")
        scenario = scenarios[0]
    elif args.machine == "truck":
        scenario = truck_scenario_from_args(args)
    else:
        raise UsageError("run loader: give --scenario (see `bondbench scenarios`)")
    if scenario.machine != args.machine:
        raise UsageError(f"scenario {scenario.name} is a {scenario.machine} scenario, not {args.machine}")
    models = MODELS if args.model == "both" else (args.model,)
    outcome = run(scenario, models, log=args.out, mjcf=args.mjcf)
    print_outcome(outcome)
    print(f"wrote {args.out}")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from .validate import validate

    machines = args.machine
    if args.mjcf is not None:
        if machines and "truck" in machines:
            raise UsageError("--mjcf swaps the loader's model; drop --machine truck")
        machines = ["loader"]
    return validate(
        machines=machines,
        names=args.scenario,
        quick=args.quick,
        report_dir=args.report,
        mjcf=args.mjcf,
        logs=not args.no_logs,
    )


def cmd_bench(args: argparse.Namespace) -> int:
    from .bench import bench

    if args.repeat < 1:
        raise UsageError(f"--repeat must be >= 1, got {args.repeat}")
    if args.mjcf is not None and args.machine != "loader":
        raise UsageError("--mjcf swaps the loader's model: use it with --machine loader")
    return bench(args.machine, repeat=args.repeat, mjcf=args.mjcf)


def cmd_scenarios(args: argparse.Namespace) -> int:
    from bondbench.mjcf.names import SIGNALS

    for scenario in builtin().values():
        mark = "" if scenario.checked else "  (finding, not checked)"
        print(f"{scenario.name:40s} {scenario.machine:7s} {scenario.duration:5.1f} s  {scenario.description}{mark}")
    if args.signals:
        for machine, signals in SIGNALS.items():
            print(f"\n{machine} signals:")
            for s in signals:
                print(f"  {s.name:16s} {s.unit:4s} {s.description}")
    return 0


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        handler = {"run": cmd_run, "validate": cmd_validate, "bench": cmd_bench, "scenarios": cmd_scenarios}
        if args.command == "inspect":
            from . import inspect as inspect_cmd

            return inspect_cmd.run(args)
        if args.command == "check":
            from . import check as check_cmd

            return check_cmd.run(args)
        return handler[args.command](args)
    except (BondbenchError, ScenarioError) as err:
        print(f"bondbench: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bondbench: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading: not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
