"""Reading bondbench MCAP logs, truncated ones included, and the ``bondbench inspect`` command.

``bondbench inspect FILE.mcap [--stats] [--diff] [--csv OUT] [--plot SIG[,SIG...] --out FILE.png]`` prints
the channels (schema, message count, rate, time range) and metadata records, then optionally per-signal
statistics, reduced-against-fullbody differences, a CSV export (one file per signals/inputs channel:
``OUT`` = ``dir/run.csv`` writes ``dir/run_reduced.csv``, ``dir/run_fullbody.csv``, ``dir/run_inputs.csv``)
and a PNG overlaying both models. The first line names the run's status (complete; aborted, with why; truncated:
the writer was killed) and the file's state (intact, TRUNCATED, CORRUPT at byte N), and for a run that is not
whole how far each model's signals reach; with ``--stats``, ``--diff``, ``--csv`` or ``--plot`` only their
output follows (and the state line when the file or run is not whole), ``--summary`` adds the rest.
Exit codes: 0 read (possibly damaged, with messages recovered); 1 an MCAP file with no message recoverable;
2 a missing or non-MCAP file, or a bad option.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import struct
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import zstandard
from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import MCAP0_MAGIC as MAGIC

from bondbench.compare.mcaplog import (
    CDR_HEADER,
    INPUTS_TOPIC,
    SAMPLE_SCHEMA_PREFIX,
    columns,
    decode_samples,
    schema_fields,
    signals_topic,
)
from bondbench.compare.metrics import SignalMetrics, compare_signal, resample
from bondbench.compare.scenarios import floor_for
from bondbench.compare.tables import unit_of
from bondbench.mjcf.errors import BondbenchError

REFERENCE, REDUCED = "fullbody", "reduced"


class InspectError(BondbenchError):
    """A log that cannot be opened or is not MCAP, or an inspect option that does not fit the log."""


@dataclass
class ChannelInfo:
    """What one channel holds: schema name, message count, first and last log time (ns)."""

    topic: str
    schema: str
    count: int = 0
    first_ns: int = 0
    last_ns: int = 0

    @property
    def rate_hz(self) -> float:
        """Mean message rate (Hz); NaN with fewer than two distinct times."""
        span = (self.last_ns - self.first_ns) * 1e-9
        return (self.count - 1) / span if self.count > 1 and span > 0 else float("nan")


@dataclass
class LogContents:
    """Everything recovered from a log: channels by topic, metadata records, decoded bondbench samples."""

    path: Path
    channels: dict[str, ChannelInfo] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    rows: dict[str, list[dict]] = field(default_factory=dict)  # JSON objects of bondbench.* JSON channels
    samples: dict[str, tuple[tuple[str, ...], list[bytes]]] = field(default_factory=dict)  # CDR: fields, payloads
    messages: int = 0
    truncated: bool = False
    cut_reason: str = ""
    corrupt_at: list[tuple[int, int]] = field(default_factory=list)  # (bad record's byte, next intact chunk's)
    undecoded: int = 0  # messages on unknown channels or bondbench channels whose payload does not fit the schema

    @property
    def status(self) -> str:
        """The run's status: as its log records it (complete, aborted (why)), or ``truncated`` when that record
        is missing because the writer was killed before it finished (a killed run's ``.part`` file)."""
        run = self.metadata.get("run")
        if not run:
            return "truncated (no run record: the writer was killed, or the file cut, before it finished)"
        return run.get("status", "unknown") + (f" ({run['error']})" if run.get("error") else "")

    def table(self, topic: str) -> dict[str, np.ndarray]:
        """Per-field arrays (``t`` included) of a bondbench sample channel (CDR or JSON); empty if there is none."""
        if topic in self.samples:
            fields, payloads = self.samples[topic]
            return decode_samples(fields, payloads) or {}
        return columns(self.rows.get(topic, []))

    def signals(self, model: str) -> dict[str, np.ndarray]:
        """Signal arrays of ``model`` (``t`` included); empty if the log has none."""
        return self.table(signals_topic(model))

    def last_time(self, model: str) -> float | None:
        """The last simulated time (s) of ``model``'s signals in the log, None when it has none."""
        t = self.signals(model).get("t")
        return float(t.max()) if t is not None and t.size else None

    @property
    def models(self) -> list[str]:
        """Models with a signals channel, e.g. ``["reduced", "fullbody"]``."""
        topics = dict.fromkeys([*self.samples, *self.rows])
        return [t.split("/")[1] for t in topics if t.count("/") == 2 and t.endswith("/signals")]


def read_log(path: str | Path) -> LogContents:
    """Read every record of a log in file order, tolerating damage.

    The file is walked record by record (opcode, length, content). A file that ends inside a record yields
    what precedes the cut (``truncated``); a record that cannot be read (a bad length, CRC or compressed
    payload) is skipped up to the next intact chunk, and what follows is recovered (``corrupt_at``).
    Sample messages with a ``bondbench/msg/*`` ros2msg schema (CDR) or a ``bondbench.*`` JSON schema (the
    metrics; older logs' samples) are decoded; others (``/tf``, ``/scene``) are only counted.
    """
    path = Path(path)
    if path.exists() and not path.is_file():
        raise InspectError(f"{path}: not a regular file")
    try:
        data = path.read_bytes()
    except OSError as err:
        raise InspectError(f"{path}: cannot open ({err.strerror})") from None
    if not data.startswith(MAGIC):
        raise InspectError(f"{path}: not an MCAP file (it does not start with the MCAP magic)")
    log = LogContents(path)
    reader = _Records(log)
    pos = len(MAGIC)
    while pos < len(data):
        end = _record_end(data, pos)
        if end is None or not reader.take(data[pos:end]):
            resume = _next_chunk(data, pos + 1, reader)
            if resume is None:
                log.truncated = True
                log.cut_reason = (f"the file ends inside a record at byte {pos}" if end is None
                                  else f"unreadable record at byte {pos}")  # fmt: skip
                break
            log.corrupt_at.append((pos, resume))
            pos = resume
            continue
        if data[pos] == Opcode.FOOTER:
            if data[end : end + len(MAGIC)] != MAGIC:
                log.truncated, log.cut_reason = True, "the file ends inside its closing magic (every record is whole)"
            return log
        pos = end
    if not log.truncated:
        log.truncated, log.cut_reason = (
            True,
            f"the file ends after byte {pos} with no footer (the writer did not finish)",
        )
    return log


def _record_end(data: bytes, pos: int) -> int | None:
    """End offset of the record starting at ``pos`` (opcode, uint64 length, content), or None when the file
    ends before it does."""
    if len(data) - pos < 9:
        return None
    end = pos + 9 + int.from_bytes(data[pos + 1 : pos + 9], "little")
    return end if end <= len(data) else None


def _next_chunk(data: bytes, start: int, reader: _Records) -> int | None:
    """Offset of the first chunk record at or after ``start`` that reads intact (CRC checked), else None."""
    pos = data.find(bytes([Opcode.CHUNK]), start)
    while pos >= 0:
        end = _record_end(data, pos)
        if end is not None and reader.readable(data[pos:end]):
            return pos
        pos = data.find(bytes([Opcode.CHUNK]), pos + 1)
    return None


class _Records:
    """Decodes top-level records (a chunk's inner records included) into a :class:`LogContents`."""

    def __init__(self, log: LogContents) -> None:
        self.log = log
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.fields: dict[int, tuple[str, ...]] = {}  # ros2msg schema id -> its float64 fields (empty: foreign)

    @staticmethod
    def _parse(record: bytes) -> list:
        """The records in one top-level record (a chunk's inner records); raises when it cannot be read."""
        out = []
        stream = StreamReader(io.BytesIO(record), skip_magic=True, validate_crcs=True, record_size_limit=len(record))
        try:
            for r in stream.records:
                out.append(r)
        except EndOfFile:  # the reader asks for the next record past the end of this one
            if not out:
                raise
        return out

    def readable(self, record: bytes) -> bool:
        try:
            self._parse(record)
        except (McapError, EndOfFile, ValueError, struct.error, zstandard.ZstdError, MemoryError, OverflowError):
            return False
        return True

    def take(self, record: bytes) -> bool:
        """Decode one top-level record; False (nothing taken) when it cannot be read."""
        try:
            records = self._parse(record)
        except (McapError, EndOfFile, ValueError, struct.error, zstandard.ZstdError, MemoryError, OverflowError):
            return False
        for r in records:
            if isinstance(r, Schema):
                self.schemas[r.id] = r
            elif isinstance(r, Channel):
                self.channels[r.id] = r
            elif isinstance(r, Metadata):
                self.log.metadata[r.name] = dict(r.metadata)
            elif isinstance(r, Message):
                self._message(r)
        return True

    def _message(self, msg: Message) -> None:
        log = self.log
        channel = self.channels.get(msg.channel_id)
        if channel is None:
            log.undecoded += 1
            return
        schema = self.schemas.get(channel.schema_id)
        info = log.channels.get(channel.topic)
        if info is None:
            info = log.channels[channel.topic] = ChannelInfo(channel.topic, schema.name if schema else "")
            info.first_ns = info.last_ns = msg.log_time
        info.count += 1
        info.first_ns, info.last_ns = min(info.first_ns, msg.log_time), max(info.last_ns, msg.log_time)
        log.messages += 1
        if schema is None:
            return
        if schema.name.startswith(SAMPLE_SCHEMA_PREFIX) and channel.message_encoding == "cdr":
            fields = self.fields.get(schema.id)
            if fields is None:
                fields = self.fields[schema.id] = tuple(schema_fields(schema.data.decode("utf-8", "replace")) or ())
            kept = log.samples.setdefault(channel.topic, (fields, []))
            fits = fields and kept[0] == fields and len(msg.data) == 4 + 8 * len(fields)
            if fits and msg.data[:4] == CDR_HEADER:
                kept[1].append(msg.data)
            else:
                log.undecoded += 1
        elif schema.name.startswith("bondbench.") and channel.message_encoding == "json":
            row = _sample(msg.data)
            if row is None:
                log.undecoded += 1
            else:
                log.rows.setdefault(channel.topic, []).append(row)


def _sample(data: bytes) -> dict | None:
    """A bondbench sample message (a JSON object); None for anything else (a foreign log reusing the name)."""
    try:
        row = json.loads(data)
    except (ValueError, UnicodeDecodeError):
        return None
    return row if isinstance(row, dict) else None


def stats(values: np.ndarray) -> dict[str, float]:
    """``min``, ``max``, ``mean`` and ``rms`` of the finite samples of ``values``."""
    v = values[np.isfinite(values)]
    if v.size == 0:
        return dict.fromkeys(("min", "max", "mean", "rms"), float("nan"))
    return {"min": v.min(), "max": v.max(), "mean": v.mean(), "rms": float(np.sqrt(np.mean(v**2)))}


def diff(reduced: dict[str, np.ndarray], reference: dict[str, np.ndarray]) -> list[SignalMetrics]:
    """Compare every signal both have, reduced resampled linearly onto the reference times in its range.

    Same metrics as the harness (:func:`.metrics.compare_signal`): NRMSE is RMSE over the reference's range,
    floored at the signal family's nominal range (:func:`.scenarios.floor_for`).
    """
    order = np.argsort(reduced["t"], kind="stable")
    t_red, t_ref = reduced["t"][order], reference["t"]
    inside = (t_ref >= t_red[0]) & (t_ref <= t_red[-1])
    t = t_ref[inside]
    out = []
    for name in reference:
        if name == "t" or name not in reduced or not inside.any():
            continue
        other = resample(t_red, reduced[name][order], t)
        out.append(compare_signal(name, t, reference[name][inside], other, floor_for(name)))
    return out


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``inspect`` on an argparse ``subparsers`` object; sets ``func=run``."""
    p = subparsers.add_parser("inspect", help="summarise, plot or export a bondbench MCAP log")
    p.add_argument("file", type=Path, metavar="FILE.mcap", help="log to read (a truncated one too)")
    p.add_argument("--stats", action="store_true", help="min, max, mean, RMS of every signal of each model")
    p.add_argument("--diff", action="store_true", help="reduced against fullbody: RMSE, NRMSE, worst error")
    p.add_argument("--csv", type=Path, metavar="OUT", help="write OUT's stem + _<model>.csv per channel")
    p.add_argument("--plot", metavar="SIG[,SIG...]", help="overlay both models' signals (needs --out)")
    p.add_argument("--out", type=Path, metavar="FILE.png", help="PNG written by --plot")
    p.add_argument("--summary", action="store_true", help="also print channels and metadata with --stats etc.")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``inspect``; errors are one line on stderr; returns the exit code (see the module docstring)."""
    try:
        if args.plot and args.out is None:
            raise InspectError("--plot needs --out FILE.png")
        log = read_log(args.file)
        tables = args.stats or args.diff or args.csv or args.plot
        if args.summary or not tables:
            print_summary(log)
        elif log.truncated or log.corrupt_at or log.status != "complete":
            print(state_line(log))
        if log.messages == 0:
            print(f"{log.path}: no message could be recovered", file=sys.stderr)
            return 1
        if args.stats:
            print_stats(log)
        if args.diff:
            print_diff(log)
        if args.csv:
            for written in write_csv(log, args.csv):
                print(f"wrote {written}")
        if args.plot:
            plot(log, [s.strip() for s in args.plot.split(",") if s.strip()], args.out)
            print(f"wrote {args.out}")
    except BondbenchError as err:
        print(f"bondbench: error: inspect: {err}", file=sys.stderr)
        return 2
    return 0


def state_line(log: LogContents) -> str:
    """One line: the run's status, the file's state (intact, TRUNCATED, CORRUPT at byte N) and what was read."""
    parts = []
    for bad, resume in log.corrupt_at:
        parts.append(f"CORRUPT at byte {bad} (skipped to the intact chunk at byte {resume})")
    if log.truncated:
        parts.append(f"TRUNCATED ({log.cut_reason})")
    state = "; ".join(parts) or "intact"
    extra = f", {log.undecoded} undecodable" if log.undecoded else ""
    if log.truncated or log.corrupt_at or log.status != "complete":
        ends = [f"{model} to t = {last:.6g} s" for model in log.models if (last := log.last_time(model)) is not None]
        extra += f"; signals {', '.join(ends)}" if ends else "; no signals"
    return f"{log.path}: run {log.status}; file {state}; {log.messages} messages recovered{extra}"


def print_summary(log: LogContents) -> None:
    """The state line, then channels (schema, count, rate, time range) and metadata."""
    print(state_line(log))
    width = max([len(c.topic) for c in log.channels.values()] + [7])
    swidth = max([len(c.schema) for c in log.channels.values()] + [6])
    if log.channels:
        print(f"{'channel':<{width}}  {'schema':<{swidth}}  {'messages':>8}  {'rate Hz':>9}  time range (s)")
    for c in log.channels.values():
        span = f"{c.first_ns * 1e-9:.6g} .. {c.last_ns * 1e-9:.6g}"
        rate = "-" if np.isnan(c.rate_hz) else f"{c.rate_hz:.4g}"
        print(f"{c.topic:<{width}}  {c.schema:<{swidth}}  {c.count:>8}  {rate:>9}  {span}")
    for name, values in log.metadata.items():
        print(f"metadata {name}:")
        for key, value in values.items():
            print(f"  {key}: {value}")


def print_stats(log: LogContents) -> None:
    """Per signal, per model: min, max, mean, RMS."""
    print(f"{'signal':<16} {'model':<9} {'min':>12} {'max':>12} {'mean':>12} {'rms':>12}")
    data = {model: log.signals(model) for model in log.models}
    names = list(dict.fromkeys(n for d in data.values() for n in d if n != "t"))
    for name in names:
        for model, signals in data.items():
            if name in signals:
                values = " ".join(f"{v:>12.5g}" for v in stats(signals[name]).values())
                print(f"{name:<16} {model:<9} {values}")


def print_diff(log: LogContents) -> None:
    """Reduced against fullbody for every shared signal."""
    reduced, reference = log.signals(REDUCED), log.signals(REFERENCE)
    if "t" not in reduced or "t" not in reference:
        raise InspectError(f"{log.path}: --diff needs both {signals_topic(REDUCED)} and {signals_topic(REFERENCE)}")
    print(f"{'signal':<16} {'unit':<4} {'rmse':>11} {'nrmse':>9} {'max |err|':>11} {'at t (s)':>9}")
    for d in diff(reduced, reference):
        unit = unit_of(d.signal, "")
        errors = f"{d.rmse:>11.4g} {d.nrmse:>9.3%} {d.peak_error:>11.4g} {d.worst_t:>9.4g}"
        print(f"{d.signal:<16} {unit:<4} {errors}")


def write_csv(log: LogContents, out: Path) -> list[Path]:
    """One CSV per model signals channel and for ``/inputs``: ``<out stem>_<name>.csv``, ``t`` first."""
    tables = {model: log.signals(model) for model in log.models}
    inputs = log.table(INPUTS_TOPIC)
    if inputs:
        tables["inputs"] = inputs
    written = []
    for name, table in tables.items():
        target = out.with_name(f"{out.stem}_{name}.csv")
        header = ["t"] + [k for k in table if k != "t"]
        try:
            with open(target, "w", newline="") as f:
                writer = csv.writer(f)
                writer.writerow(header)
                writer.writerows(zip(*(table[k].tolist() for k in header), strict=True))
        except OSError as err:
            raise InspectError(f"{target}: cannot write CSV ({err.strerror})") from None
        written.append(target)
    return written


def plot(log: LogContents, names: list[str], out: Path) -> None:
    """One panel per signal in ``names``, every model's trace overlaid, saved as PNG to ``out``."""
    from matplotlib.figure import Figure

    data = {model: log.signals(model) for model in log.models}
    for name in names:
        if not any(name in signals for signals in data.values()):
            known = sorted({n for signals in data.values() for n in signals if n != "t"})
            raise InspectError(f"{log.path}: no signal {name!r} (have: {', '.join(known)})")
    fig = Figure(figsize=(9, 2.6 * len(names)), layout="constrained")
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, names, strict=True):
        for model, signals in data.items():
            if name in signals:
                ax.plot(signals["t"], signals[name], label=model, lw=1.2, ls="--" if model == REDUCED else "-")
        ax.set_ylabel(f"{name} ({unit_of(name, '?')})")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    if log.truncated:
        fig.suptitle(f"{log.path.name} (truncated)")
    try:
        fig.savefig(out, dpi=110)
    except OSError as err:
        raise InspectError(f"{out}: cannot write PNG ({err.strerror})") from None
