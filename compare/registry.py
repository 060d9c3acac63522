"""The machine registry: every ``compare/<machine>/`` package that defines ``MACHINE`` (a :class:`Machine`), found
by looking, so that adding a machine edits no generic file. The CLI, scenarios, harness, validate, bench and
report read machines from here only.
"""

from __future__ import annotations

import importlib
import importlib.util
import pkgutil
import tomllib
from functools import cache
from pathlib import Path

import bondbench.compare as package

from .machine import Machine
from .scenarios import Scenario, ScenarioError, TableReader, analytic_tolerances, load_file


@cache
def machines() -> dict[str, Machine]:
    """Every registered machine by name, in name order."""
    found = {}
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda i: i.name):
        if not info.ispkg:
            continue
        machine = getattr(importlib.import_module(f"{package.__name__}.{info.name}"), "MACHINE", None)
        if isinstance(machine, Machine):
            found[machine.name] = machine
    return found


@cache
def _alone(name: str) -> Machine | None:
    """The machine of the package ``compare/<name>/``, imported without the others (None: no such package, or no
    machine in it)."""
    if not name.isidentifier():
        return None
    spec = importlib.util.find_spec(f"{package.__name__}.{name}")
    if spec is None or spec.submodule_search_locations is None:
        return None
    machine = getattr(importlib.import_module(f"{package.__name__}.{name}"), "MACHINE", None)
    return machine if isinstance(machine, Machine) and machine.name == name else None


def get(name: str) -> Machine:
    """The machine called ``name`` (its own package alone is imported when it bears the machine's name); an unknown
    name raises :class:`ScenarioError` listing the known ones."""
    machine = _alone(name)
    if machine is not None:
        return machine
    known = machines()
    if name not in known:
        raise ScenarioError(f"unknown machine {name!r} (registered: {', '.join(known)})")
    return known[name]


def scenario_files() -> list[Path]:
    """Every built-in scenario file, machine by machine."""
    return [path for m in machines().values() for path in m.scenario_files]


def read(path: str | Path) -> list[Scenario]:
    """Every scenario of a TOML file (built-in or a user's), parsed by the machines it names."""
    return load_file(path, machines())


@cache
def builtin() -> dict[str, Scenario]:
    """Every built-in scenario by name, machine by machine."""
    return {s.name: s for path in scenario_files() for s in read(path)}


@cache
def builtin_of(machine: str) -> dict[str, Scenario]:
    """The built-in scenarios of ``machine`` by name, read without importing the other machines."""
    own = get(machine)
    return {s.name: s for path in own.scenario_files for s in load_file(path, {own.name: own})}


def _own(name: str) -> Scenario | None:
    """The built-in scenario ``name`` found among those of the machine its name begins with (``truck_...``: the
    truck's, read with that machine alone), or None."""
    packages = [i.name for i in pkgutil.iter_modules(package.__path__) if i.ispkg and name.startswith(f"{i.name}_")]
    for machine in sorted(packages, key=len, reverse=True):
        if _alone(machine) is not None and name in builtin_of(machine):
            return builtin_of(machine)[name]
    return None


def resolve(name_or_path: str) -> list[Scenario]:
    """A built-in scenario name, or the path of a scenario file (all its scenarios). A name that begins with its
    machine's is looked up among that machine's scenarios first, importing no other machine."""
    own = _own(name_or_path)
    if own is not None:
        return [own]
    known = builtin()
    if name_or_path in known:
        return [known[name_or_path]]
    if name_or_path.endswith(".toml") or Path(name_or_path).exists():
        return read(name_or_path)
    close = [n for n in known if name_or_path in n][:5]
    hint = f"; did you mean {', '.join(close)}?" if close else "; `bondbench scenarios` lists them"
    raise ScenarioError(f"unknown scenario {name_or_path!r}{hint}")


def analytic_tolerance(machine: str, check: str) -> float:
    """Relative tolerance of an analytical check, from ``[analytic.<machine>]`` in the machine's scenario files."""
    for path in get(machine).scenario_files:
        text = path.read_text(encoding="utf-8")
        table = analytic_tolerances(TableReader(str(path), text, machines()), tomllib.loads(text)).get(machine, {})
        if check in table:
            return table[check]
    raise ScenarioError(f"no [analytic.{machine}] tolerance '{check}' in {machine}'s scenario files")


def pick(spec: str | Path) -> Scenario:
    """One scenario: a built-in name, a TOML file holding exactly one scenario, or ``FILE.toml:NAME`` (one named
    scenario of a file holding several).

    Raises
    ------
    ScenarioError: an unknown name, a missing file, or a file with several scenarios and no ``:NAME``.
    """
    text = str(spec)
    head, sep, name = text.rpartition(":")
    if sep and head.endswith(".toml"):
        found = read(head)
        chosen = [s for s in found if s.name == name]
        if not chosen:
            raise ScenarioError(f"{head}: no scenario {name!r} (it holds {', '.join(s.name for s in found)})")
        return chosen[0]
    found = resolve(text)
    if len(found) != 1:
        names = ", ".join(s.name for s in found)
        raise ScenarioError(f"{text} holds {len(found)} scenarios ({names}); pick one as {text}:NAME")
    return found[0]
