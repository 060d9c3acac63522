"""The truck's fast sweep paths: many (scenario, mjcf) variants of one model at once, each equal bit for bit to
its own :func:`.runs.simulate` (tests/test_sweep_truck.py).

Reduced: every variant of a group (one duration, sample rate and control mode) in one ``simulate_batch`` call,
parallel over variants, each with its own discrete controllers (their reference is the variant's own static
deflection). Full: vertical-rig variants on more than one thread through ``fullbody.truck.rollout`` (the
controllers between rollout chunks of one control period, threads over variants); on one thread (the process and
Dask runners' workers), and the drive-over (tyre contact: the constraint solver's warm start carries over between
steps), variant by variant on the driver, whose stepping loop is compiled (``fullbody.truck.loop``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from bondbench.mjcf.errors import BondbenchError
from bondbench.reduced.bondgraph.batch import simulate_batch
from bondbench.reduced.truck.model import DT

from ..scenarios import Scenario
from .runs import full_truck, inputs, reduced_truck, simulate

Item = tuple[Scenario, Path | None]


def _groups(items: Sequence[Item]) -> dict[tuple, list[int]]:
    groups: dict[tuple, list[int]] = {}
    for i, (scenario, _) in enumerate(items):
        o = scenario.options
        groups.setdefault((scenario.duration, scenario.sample_rate, o.control, o.rig), []).append(i)
    return groups


def batch_reduced(items: Sequence[Item], threads: int | None = None, poses: bool = True) -> list:
    """The reduced truck on many variants, one compiled call per group; (SimResult, with poses if ``poses``,
    counts) or the error each."""
    out: list = [None] * len(items)
    for (duration, rate, control, _), index in _groups(items).items():
        ready = {}
        for i in index:
            scenario, mjcf = items[i]
            try:
                truck = reduced_truck(mjcf)
                ready[i] = (truck, truck.system_inputs(inputs(scenario, mjcf)), truck.controller(control))
            except BondbenchError as err:
                out[i] = err
        ok = list(ready)
        if not ok:
            continue
        trucks = [ready[i][0] for i in ok]
        runs = simulate_batch([t.system for t in trucks], [t.x_eq for t in trucks], [ready[i][1] for i in ok],
                              duration, DT, rate, [ready[i][2] for i in ok], threads=threads)  # fmt: skip
        for i, truck, tr in zip(ok, trucks, runs, strict=True):
            out[i] = tr if isinstance(tr, BondbenchError) else (truck.result(tr, DT, poses), truck.counts())
    return out


def rollout_full(items: Sequence[Item], threads: int = 2, poses: bool = False) -> list:
    """The full truck on many variants (vertical rig on ``threads`` > 1: closed-loop rollout over threads; the
    drive-over, or one thread: the driver, whose loop is compiled, one by one); (SimResult without poses whatever
    ``poses`` asks, counts) or the error each."""
    from bondbench.fullbody.truck.rollout import simulate_many  # noqa: PLC0415 - `run --model reduced` loads no full model

    out: list = [None] * len(items)
    for (duration, rate, control, rig), index in _groups(items).items():
        if rig != "vertical" or threads <= 1:  # one thread: the driver's compiled loop is the faster path
            for i in index:
                try:
                    out[i] = simulate(items[i][0], "fullbody", items[i][1], None, poses=False)
                except BondbenchError as err:
                    out[i] = err
            continue
        ready = {}
        for i in index:
            scenario, mjcf = items[i]
            try:
                ready[i] = (full_truck("vertical", None, mjcf), inputs(scenario, mjcf))
            except BondbenchError as err:
                out[i] = err
        ok = list(ready)
        results = simulate_many([ready[i][0] for i in ok], [ready[i][1] for i in ok], duration, control, rate,
                                threads=threads)  # fmt: skip
        for i, result in zip(ok, results, strict=True):
            out[i] = result if isinstance(result, BondbenchError) else (result, ready[i][0].counts())
    return out
