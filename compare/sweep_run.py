"""Running a sweep: chunks of variants in this process, in worker processes or on Dask; results per variant.

Every variant is compared as ``validate`` compares (:func:`.comparison.compare`, the plausibility bands) and
gives one row per signal, built column by column a chunk at a time (:mod:`.sweep_table`). A chunk's rows are
written to ``OUT/variants/`` (one Arrow file) as it finishes, each variant's under its ``key``: a hash of the
variant's inputs (base scenario, varied values, models, fast path) and the code version, so a rerun skips
variants already done and recomputes those whose inputs or code changed. ``OUT/results.parquet`` and
``OUT/results.csv`` hold the table of every variant of the sweep.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

from bondbench.mjcf.errors import BondbenchError

from .comparison import compare
from .plausibility import findings
from .provenance import version
from .registry import get
from .results import Outcome
from .sweep import MAX_VARIANTS, Sweep, Variant, load, scenario_of
from .sweep_mjcf import Address, SweepError, edited_scene
from .sweep_table import METRICS, WALL_COLUMNS, Block, columns, gather, peaks, store, stored_keys, table, write_results

if TYPE_CHECKING:
    import pyarrow

RUNNERS = ("dask", "processes", "local")
SCHEDULER_TIMEOUT_S = 10.0  # s: a --scheduler that does not answer within this is an error
CHUNK_MAX = 128  # variants per task at most (the batched kernel and rollout run a whole chunk in one call)


@cache
def code_version() -> str:
    """bondbench's version and a hash of its source and model files: a changed file reruns every variant."""
    root = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for path in sorted(_sources(root)):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return f"{version()}+{digest.hexdigest()[:12]}"


def _sources(root: Path) -> Iterator[Path]:
    """The .py, .xml and .toml files under ``root``, outside ``__pycache__`` and ``.venv`` (never walked)."""
    for folder, subfolders, files in os.walk(root):
        subfolders[:] = [d for d in subfolders if d not in ("__pycache__", ".venv")]
        yield from (Path(folder, f) for f in files if os.path.splitext(f)[1] in (".py", ".xml", ".toml"))


_KEY_PARTS: dict[int, tuple[Sweep, str, str]] = {}  # id(sweep) -> (sweep, JSON before and after the values)


def variant_key(sweep: Sweep, variant: Variant) -> str:
    """Hash of everything a variant's rows depend on (not its index, the other variants or the runner): the
    SHA-256 of the JSON list [base scenario, varied values, quantities, models, fast, code version]; all but the
    values are written once per sweep."""
    parts = _KEY_PARTS.get(id(sweep))
    if parts is None or parts[0] is not sweep:
        quantities = [(q.label, str(q.target), q.relative, q.base) for q in sweep.quantities]
        head = json.dumps([repr(asdict(sweep.base))], default=str)[:-1]
        tail = json.dumps([quantities, sweep.models, sweep.fast, code_version()], default=str)[1:]
        parts = _KEY_PARTS[id(sweep)] = (sweep, head, tail)
    values = json.dumps(sorted(variant.values.items()), default=str)
    return hashlib.sha256(f"{parts[1]}, {values}, {parts[2]}".encode()).hexdigest()[:24]


@dataclass(frozen=True)
class Chunk:
    """What one task needs (picklable): the sweep, its variants, where edited scenes and logs go."""

    sweep: Sweep
    variants: tuple[Variant, ...]
    scratch: str
    threads: int | None = None
    logs: str | None = None


def _timed(call: Callable[[], tuple]) -> tuple:
    start = time.perf_counter()
    result, counts = call()
    return result, counts, time.perf_counter() - start


def run_chunk(chunk: Chunk) -> pyarrow.Table:
    """Run every variant of ``chunk`` on the sweep's models; their rows, failures included, as one Arrow table
    (:mod:`.sweep_table`), variant by variant in the chunk's order."""
    sweep = chunk.sweep
    machine = get(sweep.base.machine)
    rows: dict[int, Block] = {}
    ready: list[tuple[Variant, object, Path | None]] = []
    for variant in chunk.variants:
        try:
            scenario, edits = scenario_of(sweep, variant)
            mjcf = edited_scene(sweep.scene, edits, Path(chunk.scratch)) if edits else None
            ready.append((variant, scenario, mjcf))
        except BondbenchError as err:
            rows[variant.index] = _failed(sweep, variant, err)
    results: dict[int, dict[str, tuple]] = {v.index: {} for v, _, _ in ready}
    drawn = chunk.logs is not None  # poses are for a log's 3D view: no row reads them
    failed: dict[int, BondbenchError] = {}
    for model in sweep.models:
        fast = (machine.batch_reduced if model == "reduced" else machine.rollout_full) if sweep.fast else None
        if fast is not None:
            items = [(s, m) for _, s, m in ready]
            threads = chunk.threads if model == "reduced" else (chunk.threads or 2)
            start = time.perf_counter()
            outs = fast(items, threads, poses=drawn)
            share = (time.perf_counter() - start) / max(1, len(items))
            for (variant, _, _), out in zip(ready, outs, strict=True):
                if isinstance(out, BondbenchError):
                    failed.setdefault(variant.index, out)
                else:
                    results[variant.index][model] = (*out, share)
            continue
        for variant, scenario, mjcf in ready:
            try:
                results[variant.index][model] = _timed(
                    lambda s=scenario, m=mjcf, name=model: machine.simulate(s, name, m, None, poses=drawn)
                )
            except BondbenchError as err:
                failed.setdefault(variant.index, err)
    for variant, scenario, mjcf in ready:
        if variant.index in failed:
            rows[variant.index] = _failed(sweep, variant, failed[variant.index])
            continue
        try:
            rows[variant.index] = _rows(sweep, variant, scenario, mjcf, results[variant.index], chunk.logs)
        except BondbenchError as err:
            rows[variant.index] = _failed(sweep, variant, err)
    return table([rows[v.index] for v in chunk.variants], _columns(sweep))


def _columns(sweep: Sweep) -> list[str]:
    return columns([q.label for q in sweep.quantities], sweep.models)


def _base_row(sweep: Sweep, variant: Variant) -> dict:
    return {"variant": variant.index, "key": variant_key(sweep, variant), **variant.values}


def _failed(sweep: Sweep, variant: Variant, err: BondbenchError) -> Block:
    reason = " ".join(str(err).split())
    return Block(1, _base_row(sweep, variant) | {"status": "failed", "reason": reason, "signal": ""})


def _rows(sweep: Sweep, variant: Variant, scenario, mjcf, done: dict[str, tuple], logs: str | None) -> Block:
    """One row per signal: NRMSE and peaks (both models), the check where the scenario has one, wall times."""
    machine = get(scenario.machine)
    results = {name: r for name, (r, _, _) in done.items()}
    common = set.intersection(*(set(r.signals) for r in results.values()))
    signals = [s for s in machine.signal_names if s != "t" and s in common]
    each: dict[str, list | object] = {"signal": signals}
    for name, result in results.items():  # a signal that is not finite fails the variant, before any check
        each[f"peak_{name}"] = peaks(result, signals, f"scenario {scenario.name}")
    flags = [line for result in results.values() for line in findings(result, machine.plausibility)]
    outcome = Outcome(scenario, results, counts={n: c for n, (_, c, _) in done.items()}, mjcf=mjcf, flags=flags)
    if outcome.compared:
        compare(outcome)
    if logs is not None:
        from .harness import write_log

        write_log(outcome, Path(logs) / f"{variant_key(sweep, variant)}.mcap")
    shared = _base_row(sweep, variant) | {"status": "ok", "reason": "; ".join(flags)}
    shared |= {f"wall_{n}_s": done[n][2] if n in done else math.nan for n in ("reduced", "fullbody")}
    if not (outcome.metrics or outcome.checks):
        return Block(len(signals), shared | dict.fromkeys(METRICS, math.nan) | {"passed": None}, each)
    metrics = {m.signal: m for m in outcome.metrics}
    checks = {c.signal: c for c in outcome.checks}
    for field in METRICS[:-1]:
        each[field] = [getattr(metrics[s], field) if s in metrics else math.nan for s in signals]
    each["tolerance"] = [checks[s].tolerance if s in checks else math.nan for s in signals]
    each["passed"] = [(checks[s].passed and not flags) if s in checks else None for s in signals]
    return Block(len(signals), shared, each)


# --- the store: one Arrow file per chunk --------------------------------------------------------------------
def _store(out: Path) -> Path:
    return out / "variants"


def done_keys(out: Path) -> set[str]:
    """Keys of the variants already written to ``out``."""
    return stored_keys(_store(out))


def prepare_folder(out: Path) -> None:
    """``out`` must be new, empty or a sweep's own folder (it holds ``sweep.json``): never someone's files."""
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not (out / "sweep.json").is_file())):
        raise SweepError(f"--out {out}: exists and is not a sweep folder (no sweep.json); choose a new folder")
    _store(out).mkdir(parents=True, exist_ok=True)


# --- runners ----------------------------------------------------------------------------------------------------
def _chunks(sweep: Sweep, todo: list[Variant], workers: int, scratch: Path, threads: int | None, logs: Path | None):
    """Chunks of about ``len(todo) / (4 workers)`` variants (at most :data:`CHUNK_MAX`), one edited scene's
    variants in one chunk where they fit (else split in equal parts): a scene's models are built (and cached)
    once by one worker instead of by every worker that gets some of its variants."""
    mjcf = [q.label for q in sweep.quantities if isinstance(q.target, Address)]
    scenes: dict[tuple, list[Variant]] = {}
    for v in sorted(todo, key=lambda v: tuple(v.values[label] for label in mjcf)):
        scenes.setdefault(tuple(v.values[label] for label in mjcf), []).append(v)
    size = max(1, min(CHUNK_MAX, math.ceil(len(todo) / max(1, 4 * workers))))
    pieces = []
    for group in scenes.values():
        parts = math.ceil(len(group) / size)
        pieces += [group[len(group) * k // parts : len(group) * (k + 1) // parts] for k in range(parts)]
    chunk: list[Variant] = []
    for piece in pieces:
        if chunk and len(chunk) + len(piece) > size:
            yield Chunk(sweep, tuple(chunk), str(scratch), threads, str(logs) if logs else None)
            chunk = []
        chunk += piece
    if chunk:
        yield Chunk(sweep, tuple(chunk), str(scratch), threads, str(logs) if logs else None)


def _local(chunks: list[Chunk], workers: int, scheduler: str | None) -> Iterator[list]:
    for chunk in chunks:
        yield run_chunk(chunk)


def _processes(chunks: list[Chunk], workers: int, scheduler: str | None) -> Iterator[list]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("forkserver")) as pool:
        for future in as_completed([pool.submit(run_chunk, c) for c in chunks]):
            yield future.result()


def connect(scheduler: str | None, workers: int):
    """A Dask client: on the running cluster at ``scheduler`` (within :data:`SCHEDULER_TIMEOUT_S`), or on a new
    local cluster of ``workers`` single-threaded worker processes. Returns (client, cluster or None)."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        return _client(scheduler, SCHEDULER_TIMEOUT_S), None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def _client(scheduler: str, timeout: float):
    """A Dask client on ``scheduler``, or a :class:`SweepError` within ``timeout`` (s): Dask's own timeout covers
    the connection but not a peer that accepts it and never answers the handshake, so the client is made on a
    daemon thread and abandoned at the deadline."""
    import threading

    from distributed import Client

    done: list = []

    def attempt() -> None:
        try:
            done.append(Client(scheduler, timeout=timeout))
        except Exception as err:  # noqa: BLE001 - whatever Dask raised becomes the one-line reason below
            done.append(err)

    thread = threading.Thread(target=attempt, name="bondbench-dask-connect", daemon=True)
    thread.start()
    thread.join(timeout + 1.0)  # Dask's timeout first; one second more for it to report its own reason
    result = done[0] if done else TimeoutError("the connection was taken but the handshake never came")
    if isinstance(result, Exception):
        reason = " ".join(str(result).split())[:160] or type(result).__name__
        raise SweepError(f"--scheduler {scheduler}: no Dask scheduler answered within {timeout:g} s ({reason})")
    return result


def _dask(chunks: list[Chunk], workers: int, scheduler: str | None) -> Iterator[list]:
    from distributed import as_completed

    client, cluster = connect(scheduler, workers)
    try:
        futures = client.map(run_chunk, chunks, pure=False)
        for future in as_completed(futures):
            yield future.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


RUN: dict[str, Callable[[list[Chunk], int, str | None], Iterator[list]]] = {
    "local": _local,
    "processes": _processes,
    "dask": _dask,
}


def run_sweep(
    sweep: Sweep,
    out: Path,
    runner: str = "dask",
    workers: int | None = None,
    scheduler: str | None = None,
    yes: bool = False,
    logs: bool = False,
    plots: bool = True,
    progress: bool = False,
):
    """Run the variants of ``sweep`` not yet in ``out`` and return the whole table (a pandas DataFrame).

    Parameters
    ----------
    runner : ``dask`` (default: a local cluster of ``workers`` processes, or ``scheduler``'s cluster),
        ``processes`` (worker processes here) or ``local`` (this process).
    workers : worker processes (default: the CPUs of this machine). yes : allow more than
        :data:`MAX_VARIANTS` variants. logs : one MCAP file per variant in ``out/logs``. plots : summary PNGs.

    Raises
    ------
    SweepError : too many variants without ``yes``, an unknown runner, a folder that is not a sweep's, a
        scheduler that does not answer.
    """
    if runner not in RUN:
        raise SweepError(f"runner {runner!r}: must be one of {', '.join(RUNNERS)}")
    if scheduler is not None and runner != "dask":
        raise SweepError("--scheduler runs the sweep on a Dask cluster: use it with --runner dask")
    n = len(sweep.variants)
    if n > MAX_VARIANTS and not yes:
        raise SweepError(f"{sweep.path}: {n} variants is more than {MAX_VARIANTS}; pass --yes to run them all")
    workers = max(1, workers or os.cpu_count() or 1)
    out = Path(out)
    prepare_folder(out)
    (out / "sweep.json").write_text(json.dumps({"file": sweep.path, "variants": n, "code": code_version()}))
    keys = {v.index: variant_key(sweep, v) for v in sweep.variants}
    have = done_keys(out)
    todo, seen = [], set(have)
    for v in sweep.variants:  # variants of equal values share one key: one of them runs, all get its rows
        if keys[v.index] not in seen:
            seen.add(keys[v.index])
            todo.append(v)
    log_dir = out / "logs" if logs else None
    if log_dir:
        log_dir.mkdir(exist_ok=True)
    threads = 1 if runner != "local" else None
    chunks = list(_chunks(sweep, todo, workers, out / "mjcf", threads, log_dir))
    start, finished, last = time.perf_counter(), 0, 0.0
    fresh = []  # this run's chunks, as stored
    if todo:
        for rows in RUN[runner](chunks, workers, scheduler):
            finished += store(_store(out), rows)
            fresh.append(rows)
            now = time.perf_counter() - start
            if progress and (now - last > 1.0 or finished == len(todo)):
                left = now / finished * (len(todo) - finished)
                print(f"sweep: {finished}/{len(todo)} variants ({n - len(todo)} done before), {now:.1f} s, about "
                      f"{left:.0f} s left", file=sys.stderr, flush=True)  # fmt: skip
                last = now
    rows = gather(fresh, _store(out), [(v.index, keys[v.index]) for v in sweep.variants], _columns(sweep))
    write_results(rows, out)
    table = rows.to_pandas()
    if plots:
        from .sweep_plots import summary_plots

        summary_plots(table, sweep, out / "plots")
    table.attrs["ran"], table.attrs["skipped"] = len(todo), n - len(todo)
    return table


def comparable(table, columns: Sequence[str] = WALL_COLUMNS):
    """``table`` without its wall-time columns, sorted by variant and signal: what equal paths must agree on."""
    return table.drop(columns=[c for c in columns if c in table], errors="ignore").sort_values(
        ["variant", "signal"], kind="stable", ignore_index=True
    )


def run(path: str | Path, out: str | Path, **options):
    """Run the sweep file ``path`` into folder ``out`` and return its tidy table (a pandas DataFrame);
    ``options`` are :func:`run_sweep`'s (runner, workers, scheduler, yes, logs, plots, progress)."""
    return run_sweep(load(path), Path(out), **options)
