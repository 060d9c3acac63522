"""bondbench from Python: pick a scenario, run it on both models, get pandas DataFrames with units, compare, plot,
and read a log back in the same shape.

>>> from bondbench.compare import api
>>> outcome = api.run("truck_rig_60kmh_paper")           # both models, compared
>>> frame = api.to_pandas(outcome)                        # index t (s), columns (model, signal)
>>> frame.attrs["units"]["susp_defl_rl"]
'm'
>>> api.metrics(outcome).loc["susp_defl_rl", "nrmse"]     # a fraction
>>> api.plot(outcome, ["susp_defl_rl", "susp_force_rl"], "overlay.png")
>>> api.read_log("run.mcap")                               # a log written by ``bondbench run``

The DataFrames follow python-control's ``TimeResponseData.to_pandas()``: one row per sample, one column per
signal; here columns are ``(model, signal)`` pairs and ``attrs`` carries the units (SI, the machine's signal list).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import pandas

from .harness import run as _run
from .inspect import read_log as _read_log
from .metrics import resample
from .plots import overlay
from .provenance import version
from .registry import builtin, get, pick
from .results import MODELS, REFERENCE, Outcome
from .scenarios import Scenario, ScenarioError

__version__ = version()  # "not installed" in a source tree that was never installed

__all__ = ["__version__", "scenario", "scenarios", "run", "units", "to_pandas", "metrics", "plot", "read_log"]


def scenarios() -> dict[str, Scenario]:
    """Every built-in scenario by name (what ``bondbench scenarios`` lists)."""
    return dict(builtin())


scenario = pick  # one scenario: a built-in name, a one-scenario file, or FILE.toml:NAME (see registry.pick)


def run(
    which: str | Path | Scenario, models: Sequence[str] = MODELS, log: str | Path | None = None, mjcf=None
) -> Outcome:
    """Run a scenario (a :class:`Scenario` or anything :func:`scenario` accepts) on ``models`` (default both),
    compare them, and write an MCAP log to ``log`` if given. ``mjcf``: a user's MJCF replacing the built-in
    model of a machine that has a contract check."""
    chosen = which if isinstance(which, Scenario) else scenario(which)
    return _run(chosen, tuple(models), log=Path(log) if log is not None else None, mjcf=mjcf)


def units(machine: str) -> dict[str, str]:
    """Signal name -> unit (SI) of ``machine``, ``t`` included."""
    return {s.name: s.unit for s in get(machine).signals}


def to_pandas(outcome: Outcome) -> pandas.DataFrame:
    """Both models' signals: index ``t`` (s), columns ``(model, signal)``, ``attrs["units"]`` signal -> unit."""
    return outcome.to_pandas(units(outcome.scenario.machine))


def metrics(outcome: Outcome) -> pandas.DataFrame:
    """One row per compared signal: RMSE, NRMSE (fraction), peak error and its time, peaks and settling values of
    both models (signal units); ``attrs["units"]`` signal -> unit."""
    return outcome.metrics_frame(units(outcome.scenario.machine))


def plot(outcome: Outcome, signals: Sequence[str], path: str | Path, title: str = "") -> Path:
    """Overlay both models' ``signals`` with the error trace under each, as the report draws them (PNG)."""
    return overlay(outcome, list(signals), Path(path), title)


def read_log(path: str | Path) -> pandas.DataFrame:
    """The signals of a bondbench MCAP log (a truncated one too) in the shape of :func:`to_pandas`: index ``t``
    (s) of the reference model, columns ``(model, signal)``, ``attrs`` with ``units``, ``scenario``, ``machine``.

    Raises
    ------
    bondbench.compare.inspect.InspectError: a missing or non-MCAP file.
    """
    log = _read_log(path)
    machine = log.metadata.get("log", {}).get("machine", "")
    name = log.metadata.get("scenario", {}).get("name", "")
    models = [m for m in MODELS if m in log.models]
    if not models:
        raise ScenarioError(f"{path}: no signals channel to read")
    base = REFERENCE if REFERENCE in models else models[0]
    t = log.signals(base)["t"]
    data = {}
    for model in models:
        cols = log.signals(model)
        same = cols["t"].shape == t.shape and (cols["t"] == t).all()
        for signal, values in cols.items():
            if signal != "t":
                data[(model, signal)] = values if same else resample(cols["t"], values, t)
    frame = pandas.DataFrame(data, index=pandas.Index(t, name="t"))
    frame.columns = pandas.MultiIndex.from_tuples(list(data), names=["model", "signal"])
    known = units(machine) if machine else {}
    present = {"t", *(s for _, s in data)}
    frame.attrs = {
        "units": {k: v for k, v in known.items() if k in present},
        "scenario": json.loads(name) if name.startswith('"') else name,
        "machine": machine,
    }
    return frame
