"""Operator input for ``bondbench drive``: a scripted JSON-lines file or the keyboard of the terminal.

Script: one JSON object a line, ``{"t": 1.0, "steer": 0.2, "speed": 1.5}``: from simulated time ``t`` (s, not
decreasing from line to line) the named commands take these values and are held until a later line changes them
(commands a line leaves out keep their value; before the first line every command is at its neutral value).
The session ends at the last line's time. Blank lines are skipped. A value outside a control's range is refused
(the line is named), as is an unknown command, a missing or decreasing ``t``, or a line that is no JSON object.

Keyboard: the terminal in cbreak mode (keys arrive one by one, unechoed; Ctrl-C still interrupts); each key of
the machine's key map lowers or raises one command by its step, or toggles it; the neutral key (space) sets every
command back to neutral; ``q`` ends the session. The key map is printed when the session starts and a status line
shows the time and the commands.
"""

from __future__ import annotations

import json
import math
import os
import select
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, TextIO

from bondbench.mjcf.errors import BondbenchError

from .drive_spec import Control, DriveSpec


class DriveInputError(BondbenchError):
    """An input file or an input device that cannot drive the session; the message names the file and line."""


class Source(Protocol):
    """Where the commands come from: ``poll(t)`` gives the held commands when they changed (else None);
    ``finished(t)`` ends the session; ``show`` draws a status line; ``close`` restores what it changed."""

    def poll(self, t: float) -> dict[str, float] | None: ...

    def finished(self, t: float) -> bool: ...

    def show(self, t: float, commands: dict[str, float], note: str) -> None: ...

    def close(self) -> None: ...


@dataclass(frozen=True)
class Line:
    """One command set of a script: from ``t`` (s) the commands ``values`` hold (the file's line ``number``)."""

    number: int
    t: float
    values: dict[str, float]


def _number(value: object) -> float | None:
    """A finite JSON number as a float (None for anything else; booleans are no numbers)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def parse_script(path: Path, controls: tuple[Control, ...]) -> list[Line]:
    """The command sets of a JSON-lines script (module docstring); a bad line raises :class:`DriveInputError`
    naming the file and line."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as err:
        raise DriveInputError(f"{path}: cannot read the input file ({err.strerror})") from None
    except UnicodeDecodeError:
        raise DriveInputError(f"{path}: is not a UTF-8 text file of JSON lines") from None
    by_name = {c.name: c for c in controls}
    lines: list[Line] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip():
            continue
        where = f"{path}:{number}"
        try:
            item = json.loads(raw)
        except json.JSONDecodeError as err:
            raise DriveInputError(f"{where}: not JSON ({err.msg} at column {err.colno})") from None
        if not isinstance(item, dict):
            raise DriveInputError(f'{where}: expected an object such as {{"t": 1.0, "{controls[0].name}": 0.2}}')
        t = _number(item.get("t"))
        if t is None or t < 0:
            raise DriveInputError(f'{where}: needs "t", the time in s (a number >= 0)')
        if lines and t < lines[-1].t:
            raise DriveInputError(f"{where}: t = {t:g} s is before the previous line's {lines[-1].t:g} s")
        values = {}
        for name, value in item.items():
            if name == "t":
                continue
            control = by_name.get(name)
            if control is None:
                raise DriveInputError(f"{where}: unknown command {name!r} (commands: {', '.join(by_name)})")
            number_value = _number(value)
            if number_value is None:
                raise DriveInputError(f"{where}: {name} must be a finite number, got {json.dumps(value)}")
            if not control.low <= number_value <= control.high:
                raise DriveInputError(f"{where}: {name} = {number_value:g} {control.unit} is outside its range "
                                      f"[{control.low:g}, {control.high:g}]")  # fmt: skip
            values[name] = number_value
        lines.append(Line(number, t, values))
    if not lines:
        raise DriveInputError(f'{path}: holds no command lines (JSON lines such as {{"t": 0, ...}})')
    return lines


class Script:
    """A scripted session (module docstring): the commands of the last line whose time has come."""

    def __init__(self, path: Path, spec: DriveSpec) -> None:
        self.path = Path(path)
        self.lines = parse_script(self.path, spec.controls)
        self.end = self.lines[-1].t
        self._held = spec.neutral()
        self._next = 0

    def poll(self, t: float) -> dict[str, float] | None:
        changed = False
        while self._next < len(self.lines) and self.lines[self._next].t <= t + 1e-12:
            self._held.update(self.lines[self._next].values)
            self._next += 1
            changed = True
        return dict(self._held) if changed else None

    def finished(self, t: float) -> bool:
        return t >= self.end - 1e-12

    def show(self, t: float, commands: dict[str, float], note: str) -> None:
        """A script runs headless: nothing is drawn."""

    def close(self) -> None:
        """Nothing to restore."""


def key_map(spec: DriveSpec) -> list[str]:
    """The key map as lines of text (what each key does, with the command's range and step)."""
    lines = []
    for c in spec.controls:
        if c.toggle:
            lines.append(f"  {c.keys[1]:>5}      {c.name}: toggle 0/1 ({c.description})")
        else:
            lines.append(f"  {c.keys[0]} / {c.keys[1]}    {c.name}: -/+ {c.step:g} {c.unit} in "
                         f"[{c.low:g}, {c.high:g}] ({c.description})")  # fmt: skip
    lines.append(f"  {'space' if spec.neutral_key == ' ' else spec.neutral_key:>5}      every command to neutral")
    lines.append(f"  {'q':>5}      end the session (Ctrl-C aborts it)")
    return lines


class Keyboard:
    """Commands from the terminal's keys (module docstring); ``stream`` must be a terminal."""

    def __init__(self, spec: DriveSpec, stream: TextIO = sys.stdin, out: TextIO = sys.stdout) -> None:
        import termios  # noqa: PLC0415 - POSIX terminals only; scripted sessions need neither
        import tty  # noqa: PLC0415

        if not stream.isatty():
            raise DriveInputError("keyboard input needs a terminal (stdin is not one); give --input FILE.jsonl for "
                                  "a scripted session")  # fmt: skip
        self.spec, self.out = spec, out
        self.fd = stream.fileno()
        self._termios = termios
        self._saved = termios.tcgetattr(self.fd)
        tty.setcbreak(self.fd)
        self._held = spec.neutral()
        self._keys: dict[str, tuple[Control, float]] = {}
        for c in spec.controls:
            if c.toggle:
                self._keys[c.keys[1]] = (c, math.nan)
            else:
                self._keys[c.keys[0]], self._keys[c.keys[1]] = (c, -c.step), (c, c.step)
        self._quit = False
        print("\n".join(["keys:", *key_map(spec)]), file=out, flush=True)

    def poll(self, t: float) -> dict[str, float] | None:
        if not select.select([self.fd], [], [], 0)[0]:
            return None
        changed = False
        for key in os.read(self.fd, 64).decode(errors="replace"):
            if key in self.spec.quit_keys:
                self._quit = True
            elif key == self.spec.neutral_key:
                self._held = self.spec.neutral()
                changed = True
            elif key in self._keys:
                control, step = self._keys[key]
                value = self._held[control.name]
                new = (control.high if value < 0.5 * (control.low + control.high) else control.low) if math.isnan(
                    step) else control.clip(value + step)  # fmt: skip
                self._held[control.name] = new
                changed = True
        return dict(self._held) if changed else None

    def finished(self, t: float) -> bool:
        return self._quit

    def show(self, t: float, commands: dict[str, float], note: str) -> None:
        values = "  ".join(f"{name} {value:+.3g}" for name, value in commands.items())
        self.out.write(f"\r\x1b[K t {t:7.2f} s  {values}  {note}")
        self.out.flush()

    def close(self) -> None:
        """The terminal back as it was."""
        self._termios.tcsetattr(self.fd, self._termios.TCSADRAIN, self._saved)
        self.out.write("\n")
        self.out.flush()
