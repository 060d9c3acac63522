"""The sweep's table, built column by column: a chunk's rows as one Arrow table, stored and written by Arrow.

A chunk's variants give :class:`Block` s (one variant's rows: values shared by its rows, and one value a row);
:func:`table` turns them into one :class:`pyarrow.Table` with the columns of :func:`columns`. Each chunk's table
is stored as one Arrow IPC file in ``OUT/variants/`` as it arrives (:func:`store`); :func:`gather` reads back
the rows of the variants asked for, this run's and a previous run's alike, in the sweep's order, and
:func:`write_results` writes ``results.parquet`` and ``results.csv`` with Arrow's own writers (missing values
are empty cells; every number is written with the fewest digits that read back to the same double).
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow as pa

from bondbench.mjcf.results import SimResult

from .plausibility import require_finite

METRICS = ("nrmse", "rmse", "peak_error", "worst_t", "tolerance")
WALL_COLUMNS = ("wall_reduced_s", "wall_fullbody_s")  # differ from run to run; every other column is exact
TEXT = ("key", "status", "reason", "signal")


@dataclass
class Block:
    """One variant's ``rows`` rows: ``shared`` holds the columns with one value for all of them, ``each`` the
    columns with one value a row (sequences of ``rows`` values); a column in neither is missing (empty)."""

    rows: int
    shared: dict[str, object]
    each: dict[str, Sequence] = field(default_factory=dict)


def columns(labels: Sequence[str], models: Sequence[str]) -> list[str]:
    """Every column a sweep's table may hold, in order: variant, key, the varied values (``labels``), status,
    reason, signal, each model's peak, the metrics, passed and the wall times (s)."""
    peaks = [f"peak_{m}" for m in models]
    return ["variant", "key", *labels, "status", "reason", "signal", *peaks, *METRICS, "passed", *WALL_COLUMNS]


def _type(name: str) -> pa.DataType:
    if name == "variant":
        return pa.int64()
    if name == "passed":
        return pa.bool_()
    return pa.string() if name in TEXT else pa.float64()


def _column(blocks: Sequence[Block], name: str, kind: pa.DataType) -> pa.Array:
    if pa.types.is_floating(kind) or pa.types.is_integer(kind):
        dtype = np.int64 if pa.types.is_integer(kind) else np.float64
        parts = [
            np.asarray(b.each[name], dtype) if name in b.each else np.full(b.rows, b.shared.get(name, np.nan), dtype)
            for b in blocks
        ]
        return pa.array(np.concatenate(parts), kind, from_pandas=True)  # NaN -> missing
    values: list = []
    for b in blocks:
        values += b.each[name] if name in b.each else [b.shared.get(name)] * b.rows
    return pa.array(values, kind)


def table(blocks: Sequence[Block], names: Sequence[str]) -> pa.Table:
    """The rows of ``blocks`` as one table: the columns of ``names`` that some block holds, in that order."""
    present = [n for n in names if any(n in b.shared or n in b.each for b in blocks)]
    return pa.table({n: _column(blocks, n, _type(n)) for n in present})


def peaks(result: SimResult, signals: Sequence[str], who: str) -> np.ndarray:
    """The sample of largest magnitude of each of ``signals`` of ``result`` (the first where several share it);
    a sample that is not finite in any of its signals raises :func:`.plausibility.require_finite`'s error."""
    stack = np.array(list(result.signals.values()), dtype=float)  # (signals, samples): one reduction for all
    if not np.isfinite(stack.sum()):  # NaN or inf somewhere (or a sum that overflowed: require_finite decides)
        require_finite(result, who)
    hi, lo = stack.max(axis=1), stack.min(axis=1)
    peak = np.where(np.abs(hi) > np.abs(lo), hi, lo)  # one sign holds the largest magnitude: it is the peak
    for i in np.flatnonzero(np.abs(hi) == np.abs(lo)):  # +-p both (or zeros of both signs): the first of them
        peak[i] = stack[i, np.abs(stack[i]).argmax()]
    row = {name: i for i, name in enumerate(result.signals)}
    return peak[[row[s] for s in signals]]


# --- the store: one Arrow IPC file per chunk -------------------------------------------------------------------
def store(folder: Path, rows: pa.Table) -> int:
    """Write a chunk's ``rows`` to ``folder`` (one file, named by a hash of its variants' keys, replaced whole);
    returns how many variants they hold."""
    keys = sorted(set(rows.column("key").to_pylist()))
    path = folder / f"{hashlib.sha256(' '.join(keys).encode()).hexdigest()[:24]}.arrow"
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    with pa.OSFile(str(tmp), "wb") as sink, pa.ipc.new_file(sink, rows.schema) as writer:
        writer.write_table(rows)
    os.replace(tmp, path)
    return len(keys)


def _stored(folder: Path) -> Iterable[pa.Table]:
    for path in sorted(folder.glob("*.arrow")) if folder.is_dir() else ():
        with pa.OSFile(str(path), "rb") as source:
            yield pa.ipc.open_file(source).read_all()


def stored_keys(folder: Path) -> set[str]:
    """Keys of the variants stored in ``folder``."""
    return {key for rows in _stored(folder) for key in rows.column("key").unique().to_pylist()}


def gather(fresh: Sequence[pa.Table], folder: Path, variants: Sequence[tuple[int, str]], names: Sequence[str]):
    """The rows of ``variants`` ((index, key) each, in order): each variant's rows, in their own order, as stored
    under its key (taken from this run's chunks ``fresh`` first, then from the store ``folder``) with its own index
    as ``variant``; the columns of ``names`` that some row holds."""
    import pyarrow.compute as pc

    order = list(dict.fromkeys(key for _, key in variants))  # each key once, in the order first asked
    wanted, claimed, parts = set(order), set(), []

    def take(rows: pa.Table) -> None:
        held = set(rows.column("key").unique().to_pylist())
        new = (held & wanted) - claimed
        if new:
            parts.append(rows if new == held else rows.filter(pc.is_in(rows.column("key"), pa.array(sorted(new)))))
            claimed.update(new)

    for rows in fresh:
        take(rows)
    for rows in _stored(folder) if claimed != wanted else ():
        take(rows)
        if claimed == wanted:
            break
    if not parts:
        return pa.table({n: pa.array([], _type(n)) for n in names[:2]})
    whole = pa.concat_tables(parts, promote_options="default")
    whole = whole.select([n for n in names if n in whole.column_names])
    place = pc.index_in(whole.column("key"), value_set=pa.array(order)).to_numpy(zero_copy_only=False)
    by_key = np.lexsort((np.arange(len(place)), place))  # by key as first asked, each key's rows in their order
    count = np.bincount(place, minlength=len(order))
    first = np.concatenate(([0], np.cumsum(count)[:-1]))
    slot = {key: i for i, key in enumerate(order)}
    asked = np.array([slot[key] for _, key in variants])
    n = count[asked]
    rows = np.repeat(first[asked] - np.concatenate(([0], np.cumsum(n)[:-1])), n) + np.arange(n.sum())
    index = pa.array(np.repeat(np.array([i for i, _ in variants], np.int64), n))
    return whole.take(by_key[rows]).set_column(whole.column_names.index("variant"), "variant", index)


def write_results(rows: pa.Table, out: Path) -> None:
    """``out/results.parquet`` and ``out/results.csv`` (missing values: empty cells) of ``rows``."""
    import pyarrow.csv
    import pyarrow.parquet

    pyarrow.parquet.write_table(rows, out / "results.parquet")
    pyarrow.csv.write_csv(rows, out / "results.csv", pyarrow.csv.WriteOptions(quoting_style="needed"))
