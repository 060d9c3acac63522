"""Scenarios as data: built-in TOML files in ``compare/data/`` and scenario files users write.

A scenario fixes the duration, output sample rate, the inputs both models receive, and the signals compared
with their tolerances. The same :class:`Scenario` object feeds both models (see :mod:`.harness`).

File format (TOML, read with the standard library)::

    [[scenario]]
    name = "truck_bump_60_pid"     # unique, [a-z0-9_]
    machine = "truck"              # "truck" or "loader"
    description = "..."
    duration = 3.0                 # s
    sample_rate = 500.0            # Hz, output samples of both models (default 500 truck, 100 loader)
    # truck only
    speed_kmh = 60.0
    control = "pid"                # passive | p | pid | paper
    rig = "vertical"               # vertical (road under each tyre) | drive (contact drive-over)
    bump_height = 0.03             # m
    bump_length = 1.0              # m
    checked = true                 # false: the comparison is a finding (reported), not a pass/fail check
    notes = "..."                  # what the reduced model leaves out here and what that costs (in the report)
    [scenario.tolerances]          # signal = max NRMSE (fraction); absent -> the file's [tolerances]
    base_heave = 0.01

Several ``[[scenario]]`` tables may share a ``[tolerances]`` table at the top of the file, and a truck
``[[sweep]]`` table with ``speeds_kmh = [...]`` and ``controls = [...]`` expands into one scenario per pair.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import SIGNALS, WHEELS

DATA_DIR = Path(__file__).resolve().parent / "data"
CONTROLS = ("passive", "p", "pid", "paper")
RIGS = ("vertical", "drive")
MACHINES = ("truck", "loader")
DEFAULT_RATE = {"truck": 500.0, "loader": 100.0}  # Hz: divides both truck timesteps / the loaders' 2.5 ms
MAX_SAMPLES = 2_000_000  # duration x sample rate of one run (memory of the sampled trajectories)

Inputs = Callable[[np.ndarray], dict[str, np.ndarray]]


class ScenarioError(BondbenchError):
    """A scenario file or name that is wrong: names the file, the key and the line."""


@dataclass(frozen=True)
class Tolerance:
    """Largest accepted NRMSE (fraction of the reference's range, range floored at :attr:`floor`)."""

    signal: str
    nrmse: float

    @property
    def floor(self) -> float:
        """The signal family's nominal range floor (SI units)."""
        return floor_for(self.signal)


# Nominal range floors (SI units) by signal family, so near-zero signals do not fail on noise.
FLOORS: dict[str, float] = {
    "heave": 1e-3,
    "roll": 1e-3,
    "pitch": 1e-3,
    "yaw": 1e-2,
    "defl": 1e-3,
    "force": 1e3,
    "load": 1e3,
    "x": 0.1,
    "y": 0.1,
    "z": 0.1,
    "angle": 1e-2,
    "artic": 1e-2,
    "len": 1e-2,
}


def floor_for(signal: str) -> float:
    """Nominal range floor of ``signal``, from its family: the last part of its name that is one (``_rl`` etc.
    skipped), e.g. ``susp_defl_rl`` -> defl, ``load_z`` -> z."""
    for part in reversed(signal.split("_")):
        if part in FLOORS:
            return FLOORS[part]
    raise ScenarioError(f"signal {signal!r} belongs to no family with a nominal floor ({', '.join(FLOORS)})")


@dataclass(frozen=True)
class Scenario:
    """One scenario of one machine: what both models receive and what is compared."""

    name: str
    machine: str
    description: str
    duration: float
    sample_rate: float
    tolerances: tuple[Tolerance, ...]
    source: str
    checked: bool = True
    notes: str = ""
    speed_kmh: float = 0.0
    control: str = "passive"
    rig: str = "vertical"
    bump_height: float = 0.03
    bump_length: float = 1.0
    loader: dict = field(default_factory=dict)

    @property
    def speed(self) -> float:
        """Truck speed (m/s)."""
        return self.speed_kmh / 3.6

    def truck_inputs(self, wheel_x: dict[str, float]) -> Inputs:
        """Road displacement and rate under each tyre: the half-sine bump of seed 002 (eqs. 25-26).

        ``wheel_x`` is each wheel's longitudinal position (m) from the MJCF; the bump reaches the front
        wheels at t = 0 and wheel w at t0_w = (x_front - x_w) / V (the rear ones at A/V).
        """
        height, length, speed = self.bump_height, self.bump_length, self.speed
        x_front = max(wheel_x.values())
        delays = {w: (x_front - wheel_x[w]) / speed for w in WHEELS}

        def inputs(t: np.ndarray) -> dict[str, np.ndarray]:
            t = np.asarray(t, dtype=float)
            out: dict[str, np.ndarray] = {}
            for w in WHEELS:
                phase = np.pi * speed * (t - delays[w]) / length
                on = (phase >= 0.0) & (phase <= np.pi)
                out[f"road_{w}"] = np.where(on, height * np.sin(phase), 0.0)
                out[f"road_rate_{w}"] = np.where(on, height * np.pi * speed / length * np.cos(phase), 0.0)
            return out

        return inputs


def _line_of(text: str, key: str, after: int = 0) -> int:
    """1-based line of the first ``key =`` at or after line ``after`` (0 when not found)."""
    pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
    for number, line in enumerate(text.splitlines(), start=1):
        if number >= after and pattern.match(line):
            return number
    return 0


class _Reader:
    """Checks one scenario table and turns it into a :class:`Scenario`, with file/key/line in errors."""

    TRUCK_KEYS = {"speed_kmh", "control", "rig", "bump_height", "bump_length"}
    COMMON_KEYS = {"name", "machine", "description", "duration", "sample_rate", "tolerances", "checked", "notes"}
    LOADER_KEYS = {"steer", "speed", "lift_lever", "tilt_lever", "unload_time", "bumps", "payload"}

    def __init__(self, path: str, text: str):
        self.path, self.text = path, text

    def fail(self, key: str, message: str, after: int = 0) -> ScenarioError:
        line = _line_of(self.text, key, after)
        where = f"{self.path}:{line}" if line else self.path
        return ScenarioError(f"{where}: key '{key}': {message}")

    def number(self, table: dict, key: str, after: int, low: float, default: float | None = None) -> float:
        if key not in table:
            if default is None:
                raise self.fail(key, "is required", after) from None
            return default
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f"must be a number, got {value!r}", after)
        if not np.isfinite(value) or value <= low:
            raise self.fail(key, f"must be a finite number > {low:g}, got {value!r}", after)
        return float(value)

    def choice(self, table: dict, key: str, after: int, options: tuple[str, ...], default: str) -> str:
        value = table.get(key, default)
        if value not in options:
            raise self.fail(key, f"must be one of {', '.join(options)}, got {value!r}", after)
        return value

    def string(self, table: dict, key: str, after: int) -> str:
        value = table.get(key, "")
        if not isinstance(value, str):
            raise self.fail(key, f"must be a string, got {value!r}", after)
        return " ".join(value.split())

    def flag(self, table: dict, key: str, after: int, default: bool) -> bool:
        value = table.get(key, default)
        if not isinstance(value, bool):
            raise self.fail(key, f"must be true or false, got {value!r}", after)
        return value

    def tolerances(self, machine: str, table: dict, after: int) -> tuple[Tolerance, ...]:
        known = {s.name for s in SIGNALS[machine]} - {"t"}
        out = []
        for signal, value in table.items():
            if signal not in known:
                raise self.fail(signal, f"unknown {machine} signal (see `bondbench scenarios --signals`)", after)
            if isinstance(value, bool) or not isinstance(value, int | float) or not 0 < value < 10:
                raise self.fail(signal, f"tolerance must be a fraction in (0, 10), got {value!r}", after)
            out.append(Tolerance(signal, float(value)))
        return tuple(out)

    def scenario(self, table: dict, defaults: dict, after: int) -> Scenario:
        machine = self.choice(table, "machine", after, MACHINES, "truck")
        allowed = self.COMMON_KEYS | (self.TRUCK_KEYS if machine == "truck" else self.LOADER_KEYS)
        for key in table:
            if key not in allowed:
                raise self.fail(
                    key,
                    f"unknown key for a {machine} scenario (allowed: {', '.join(sorted(allowed))})",
                    after,
                )
        name = table.get("name")
        if not isinstance(name, str) or not re.fullmatch(r"[a-z0-9_]+", name):
            raise self.fail("name", f"must be a string of [a-z0-9_], got {name!r}", after)
        own = table.get("tolerances", {})
        if not isinstance(own, dict):
            raise self.fail("tolerances", "must be a table of signal = NRMSE", after)
        tol_table = dict(defaults.get(machine, {}))
        tol_table.update(own)
        common = dict(
            name=name,
            machine=machine,
            description=str(table.get("description", "")),
            duration=self.number(table, "duration", after, 0.0),
            sample_rate=self.number(table, "sample_rate", after, 0.0, DEFAULT_RATE[machine]),
            tolerances=self.tolerances(machine, tol_table, after),
            source=self.path,
            checked=self.flag(table, "checked", after, True),
            notes=self.string(table, "notes", after),
        )
        if common["checked"] and not common["tolerances"]:
            raise self.fail("name", f"scenario {name!r} is checked but has no tolerances (add "
                            "[scenario.tolerances] or set checked = false)", after)  # fmt: skip
        samples = common["duration"] * common["sample_rate"]
        if samples < 1:
            raise self.fail("duration", f"must be at least one sample period (1/{common['sample_rate']:g} s)", after)
        if samples > MAX_SAMPLES:
            raise self.fail("duration", f"x sample_rate is {samples:.3g} samples, more than {MAX_SAMPLES:g}", after)
        if machine == "truck":
            return Scenario(
                **common,
                speed_kmh=self.number(table, "speed_kmh", after, 0.0),
                control=self.choice(table, "control", after, CONTROLS, "passive"),
                rig=self.choice(table, "rig", after, RIGS, "vertical"),
                bump_height=self.number(table, "bump_height", after, 0.0, 0.03),
                bump_length=self.number(table, "bump_length", after, 0.0, 1.0),
            )
        return Scenario(**common, loader={k: table[k] for k in self.LOADER_KEYS if k in table})


def load_file(path: str | Path) -> list[Scenario]:
    """Read every scenario of a TOML file; any problem raises :class:`ScenarioError` with file, key, line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ScenarioError(f"{path}: cannot read scenario file ({err.strerror})") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{path}: not valid TOML: {err}") from None
    reader = _Reader(str(path), text)
    for key in doc:
        if key not in ("scenario", "sweep", "tolerances", "analytic"):
            raise reader.fail(key, "unknown top-level key (allowed: scenario, sweep, tolerances, analytic)")
    for machine, table in doc.get("analytic", {}).items():
        if machine not in MACHINES or not isinstance(table, dict):
            raise reader.fail(machine, "analytic tolerances are tables per machine ([analytic.truck])")
        for check, value in table.items():
            if not _is_number(value) or not 0 < value < 1:
                raise reader.fail(check, f"an analytic tolerance is a fraction in (0, 1), got {value!r}")
    defaults = doc.get("tolerances", {})
    if not isinstance(defaults, dict):
        raise reader.fail("tolerances", "must be a table of machine tables ([tolerances.truck], ...)")
    for machine, table in defaults.items():
        if machine not in MACHINES:
            raise reader.fail(machine, f"tolerances are grouped by machine ({', '.join(MACHINES)})")
        if not isinstance(table, dict):
            raise reader.fail(machine, f"must be a table of signal = NRMSE ([tolerances.{machine}])")
    scenarios: list[Scenario] = []
    lines = [line.strip() for line in text.splitlines()]
    for kind in ("scenario", "sweep"):
        tables = doc.get(kind, [])
        if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
            raise reader.fail(kind, f"must be tables written [[{kind}]]")
        starts = [i + 1 for i, line in enumerate(lines) if line == f"[[{kind}]]"]
        for index, table in enumerate(tables):
            after = starts[index] if index < len(starts) else 0
            if kind == "scenario":
                scenarios.append(reader.scenario(table, defaults, after))
            else:
                scenarios.extend(_expand_sweep(reader, table, defaults, after))
    names = [s.name for s in scenarios]
    for name in names:
        if names.count(name) > 1:
            raise reader.fail("name", f"scenario name {name!r} is used twice")
    return scenarios


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _expand_sweep(reader: _Reader, table: dict, defaults: dict, after: int) -> list[Scenario]:
    """A truck sweep: one scenario per (speed, control), named ``<name>_<speed>_<control>``."""
    speeds = table.get("speeds_kmh")
    controls = table.get("controls", ["passive"])
    if not isinstance(speeds, list) or not speeds or not all(_is_number(v) for v in speeds):
        raise reader.fail("speeds_kmh", "a sweep needs a non-empty list of speeds (km/h, numbers)", after)
    if not isinstance(controls, list) or not controls:
        raise reader.fail("controls", "must be a non-empty list of controller names", after)
    base = {k: v for k, v in table.items() if k not in ("speeds_kmh", "controls")}
    out = []
    for speed in speeds:
        for control in controls:
            entry = dict(base, speed_kmh=speed, control=control)
            entry["name"] = f"{base.get('name', 'sweep')}_{speed:g}kmh_{control}".replace(".", "p")
            out.append(reader.scenario(entry, defaults, after))
    return out


def analytic_tolerance(machine: str, check: str) -> float:
    """Relative tolerance of an analytical check, from ``[analytic.<machine>]`` in ``compare/data/<machine>.toml``."""
    path = DATA_DIR / f"{machine}.toml"
    load_file(path)  # validates the file
    table = tomllib.loads(path.read_text(encoding="utf-8")).get("analytic", {}).get(machine, {})
    if check not in table:
        raise ScenarioError(f"{path}: no [analytic.{machine}] tolerance '{check}'")
    return float(table[check])


def builtin() -> dict[str, Scenario]:
    """Every built-in scenario by name, from ``compare/data/*.toml``."""
    out: dict[str, Scenario] = {}
    for path in sorted(DATA_DIR.glob("*.toml")):
        for scenario in load_file(path):
            out[scenario.name] = scenario
    return out


def resolve(name_or_path: str) -> list[Scenario]:
    """A built-in scenario name, or the path of a scenario file (all its scenarios)."""
    known = builtin()
    if name_or_path in known:
        return [known[name_or_path]]
    if name_or_path.endswith(".toml") or Path(name_or_path).exists():
        return load_file(name_or_path)
    close = [n for n in known if name_or_path in n][:5]
    hint = f"; did you mean {', '.join(close)}?" if close else "; `bondbench scenarios` lists them"
    raise ScenarioError(f"unknown scenario {name_or_path!r}{hint}")
