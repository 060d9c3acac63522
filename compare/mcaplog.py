"""Writing one comparison run (both models) to an MCAP file that stays readable even if the process dies.

Channels (log time = simulated time in ns):

* ``/reduced/signals``, ``/fullbody/signals`` (``/<SimResult.model>/signals``): one message per sample,
  ``ros2msg`` schema ``bondbench/msg/<Machine>Signals`` (one ``float64`` field per signal, ``t`` first, the unit
  in each field's comment) and CDR encoding (the 4-byte little-endian encapsulation header, then the fields):
  Foxglove plots ``/fullbody/signals.susp_defl_rl`` from it as it did from JSON. A model that gives only some
  signals gets a schema of those (same name, fields in the machine's order). All samples of a slice are packed
  at once through a numpy structured dtype (:func:`cdr_dtype`), never field by field;
* ``/inputs``: the scenario inputs sampled, the same encoding (``bondbench/msg/<Machine>Inputs``);
* ``/metrics``: one JSON object (per-signal metrics and per-model stats, as the harness gives them), at t = 0;
* ``/tf`` (``foxglove.FrameTransforms``, JSON): per drawn sample, parent ``world``, children ``<model>/<body>``;
* ``/scene`` (``foxglove.SceneUpdate``, JSON): once per model, one frame-locked entity per body from its MJCF.

Metadata records (string values: the harness's ``scenario``, ``parameters``, ``mjcf`` (MJCF sha256) and
``versions``, plus ``log`` with the machine) are written first, so a truncated file keeps them; a ``run``
record with ``status`` complete/aborted is written on close. Signals may be written in consecutive slices as a
model runs (:meth:`RunLog.write_signals`, :meth:`RunLog.write_tf`); :meth:`RunLog.flush` ends the chunk in
progress and hands it to the OS, so a killed writer loses only what came after its last flush.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO

import mujoco
import numpy as np
from mcap.writer import CompressionType, Writer

from bondbench.compare import foxglove
from bondbench.compare.outputs import part_of
from bondbench.compare.provenance import version
from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import Signal
from bondbench.mjcf.results import SimResult

CHUNK_SIZE = 16384  # bytes of uncompressed messages per chunk (a chunk is also ended by every flush)
INPUTS_TOPIC = "/inputs"
METRICS_TOPIC = "/metrics"
TF_TOPIC = "/tf"
SCENE_TOPIC = "/scene"
WORLD_FRAME = "world"
SAMPLE_SCHEMA_PREFIX = "bondbench/msg/"  # ros2msg schemas of the signal and input samples
CDR_HEADER = b"\x00\x01\x00\x00"  # CDR encapsulation: plain CDR, little-endian, no options
_MODEL_NAME = re.compile(r"^[A-Za-z0-9_-]+$")
_FIELD = re.compile(r"^float64\s+([a-z][a-z0-9_]*)$")


class LogError(BondbenchError):
    """An MCAP log that cannot be written or read back, or data that does not fit its schema."""


def signals_topic(model: str) -> str:
    """Channel of a model's signals, e.g. ``/reduced/signals``."""
    return f"/{model}/signals"


def type_name(machine: str, what: str) -> str:
    """The ros2msg type of a machine's samples, e.g. ``bondbench/msg/QuarterCarSignals``."""
    return SAMPLE_SCHEMA_PREFIX + "".join(part.capitalize() for part in machine.split("_")) + what


def sample_schema(title: str, fields: Mapping[str, str]) -> str:
    """ros2msg text of one sample: ``float64 <name>  # <description>`` per field (name -> description with unit)."""
    return "\n".join([f"# {title}", *(f"float64 {name}  # {text}" for name, text in fields.items())]) + "\n"


def schema_fields(text: str) -> list[str] | None:
    """The field names of a :func:`sample_schema` text, in order; None for any other ros2msg (a foreign schema)."""
    names = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        match = _FIELD.match(line)
        if match is None:
            return None
        names.append(match.group(1))
    return names or None


def cdr_dtype(fields: Sequence[str]) -> np.dtype:
    """One CDR sample as a packed numpy record: the encapsulation header, then one little-endian float64 per field
    (all 8-byte aligned from the end of the header, as CDR asks, so there is no padding)."""
    return np.dtype(
        {
            "names": ["_cdr", *fields],
            "formats": ["V4"] + ["<f8"] * len(fields),
            "offsets": [0] + [4 + 8 * i for i in range(len(fields))],
            "itemsize": 4 + 8 * len(fields),
        }
    )


def decode_samples(fields: Sequence[str], payloads: Sequence[bytes]) -> dict[str, np.ndarray] | None:
    """Columns (field -> float array) of CDR ``payloads`` of :func:`cdr_dtype`; None when one does not fit."""
    dtype = cdr_dtype(fields)
    if any(len(p) != dtype.itemsize for p in payloads):
        return None
    records = np.frombuffer(b"".join(payloads), dtype=dtype)
    if records.size and not (records["_cdr"] == np.void(CDR_HEADER)).all():
        return None
    return {name: records[name].astype(float) for name in fields}


def encode_sample(fields: Sequence[str], values: Mapping[str, float]) -> bytes:
    """One CDR sample of :func:`cdr_dtype` (``values`` by field name), e.g. for the live view's single samples."""
    record = np.zeros(1, dtype=cdr_dtype(fields))
    record["_cdr"] = np.void(CDR_HEADER)
    for name in fields:
        record[name] = values[name]
    return record.tobytes()


def signals_schema(machine: str, signals: Sequence[Signal]) -> str:
    """ros2msg text of one signal sample of ``machine`` (``signals`` in order, ``t`` among them), units in comments."""
    title = f"One sample of the {machine} signals (the same for the reduced and full-body model)"
    return sample_schema(title, {s.name: f"{s.description} ({s.unit})" for s in signals})


def inputs_schema(machine: str, inputs: Mapping[str, str]) -> str:
    """ros2msg text of one sample of the scenario inputs of ``machine``, ``t`` first."""
    return sample_schema(f"The scenario inputs of the {machine}, sampled", {"t": "simulated time (s)", **inputs})


METRICS_SCHEMA: dict = {
    "title": "bondbench.Metrics",
    "description": "Per-signal comparison metrics and per-model run statistics of one run",
    "type": "object",
}


def columns(rows: list[dict]) -> dict[str, np.ndarray]:
    """Per-field float arrays from decoded sample messages (a field missing from a row reads NaN)."""
    names = list(dict.fromkeys(k for row in rows for k in row))
    return {k: np.array([row.get(k, math.nan) for row in rows], dtype=float) for k in names}


def _json(value: object) -> object:
    """``value`` with numpy scalars/arrays as Python numbers/lists and non-finite floats as ``None``."""
    if isinstance(value, dict):
        return {str(k): _json(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_json(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def scene_entities(
    model: mujoco.MjModel,
    machine: str,
    model_name: str,
    frames: Sequence[tuple[str, int]],
    t_ns: int,
    offset_y: float = 0.0,
    world: mujoco.MjModel | None = None,
) -> list[dict]:
    """The ``/scene`` entities of one model (``model_name``) of ``machine``: each (frame, MuJoCo body id) of
    ``frames`` drawn in the model's colour, its text label and the terrain of ``world`` shifted by ``offset_y``
    (m; see :meth:`RunLog.write_scene`)."""
    tags = {"model": model_name, "machine": machine}
    rgba = foxglove.MODEL_RGBA.get(model_name)
    entities = [foxglove.body_entity(model, body, t_ns, frame, tags, rgba) for frame, body in frames]
    words = foxglove.MODEL_LABELS.get(model_name, model_name)
    height = 0.5 * float(model.stat.extent)
    entities.append(
        foxglove.label_entity(t_ns, frames[0][0], f"{model_name}/label", words, height, rgba or (1, 1, 1, 1))
    )
    terrain = foxglove.terrain_primitives(world, (0.0, offset_y, 0.0))
    entities.append(foxglove.scene_entity(t_ns, WORLD_FRAME, f"{model_name}/terrain", terrain, tags))
    return entities


class RunLog:
    """An MCAP log of one comparison run of ``machine``, whose ``signals`` and ``inputs`` (name -> description
    with unit) it accepts; use as a context manager.

    ``metadata`` maps record names (``scenario``, ``parameters``, ``mjcf``, ``versions``) to string dicts. The
    file is written as ``<path>.part`` (readable up to its last chunk while it grows) and moved onto ``path``
    when it is closed: on leaving the ``with`` block it is finished and indexed, with an exception too (then
    the ``run`` record says ``aborted`` and names the error). A process killed outright leaves the ``.part``.
    Every chunk the writer ends is handed to the OS at once (the file is flushed after each message).
    """

    def __init__(
        self,
        path: str | Path,
        machine: str,
        signals: Sequence[Signal],
        inputs: Mapping[str, str],
        metadata: dict[str, dict[str, str]],
    ):
        for record, values in metadata.items():
            for key, value in values.items():
                if not isinstance(value, str):
                    raise LogError(f"{path}: metadata {record}.{key} must be a str, got {type(value).__name__}")
        self.path = Path(path)
        if self.path.is_dir():
            raise LogError(f"{self.path}: cannot write MCAP log (it is a directory)")
        self.part = part_of(self.path)
        self.machine = machine
        self._signals, self._inputs = tuple(signals), dict(inputs)
        self._signal_names = {s.name for s in signals}
        self._channels: dict[str, int] = {}
        self._fields: dict[str, tuple[str, ...]] = {}  # sample channel -> its schema's fields
        self._schemas: dict[tuple[str, str], int] = {}  # (name, text) -> schema id
        self._tf: dict[str, _Frames] = {}  # model -> the bodies drawn in the 3D view and the samples seen
        try:
            self._file: IO[bytes] = open(self.part, "wb")
        except OSError as err:
            raise LogError(f"{self.path}: cannot write MCAP log ({err.strerror})") from None
        self._writer = Writer(self._file, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
        self._closed = False
        try:
            self._guarded(lambda: self._start(metadata))
        except LogError:
            self._file.close()
            self.part.unlink(missing_ok=True)
            raise

    def __enter__(self) -> RunLog:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None) -> None:
        self.close(error)

    def close(self, error: BaseException | None = None) -> None:
        """Finish the file (summary, indexes, footer); ``error`` marks the run as aborted. Idempotent."""
        if self._closed:
            return
        if error is None:
            status = {"status": "complete"}
        else:
            reason = "interrupted" if isinstance(error, KeyboardInterrupt) else str(error) or type(error).__name__
            status = {"status": "aborted", "error": reason}
        try:
            self._guarded(lambda: self._writer.add_metadata("run", status))
            self._guarded(self._writer.finish)
        finally:
            self._closed = True
            self._file.close()
            try:
                os.replace(self.part, self.path)  # what was written, whole or cut by a full disk, under its name
            except OSError as err:
                raise LogError(f"{self.path}: cannot move the finished log into place ({err.strerror}); it is "
                               f"{self.part}") from None  # fmt: skip

    def discard(self) -> None:
        """Close without finishing and remove the ``.part`` (a run that failed before anything worth keeping was
        written leaves no file, and whatever lay at ``path`` before is untouched). Idempotent with :meth:`close`."""
        if self._closed:
            return
        self._closed = True
        self._file.close()
        self.part.unlink(missing_ok=True)

    def flush(self) -> None:
        """End the chunk in progress and hand it to the OS: what was written so far survives a kill."""
        self._guarded(self._writer.flush)  # the chunk, and the file (the writer flushes its stream)

    def write_metadata(self, record: str, values: dict[str, str]) -> None:
        """One more metadata record (string values), e.g. what is known only once the models have run."""
        if not all(isinstance(v, str) for v in values.values()):
            raise LogError(f"{self.path}: metadata {record} values must be str")
        self._guarded(lambda: self._writer.add_metadata(record, dict(values)))

    def write_signals(self, result: SimResult) -> None:
        """One message per sample of ``result`` on ``/<result.model>/signals``; a later call with the next slice
        of the same model's samples (the same signals) continues the channel."""
        if not _MODEL_NAME.match(result.model):
            raise LogError(f"{self.path}: model name {result.model!r} is not usable in a channel name")
        unknown = sorted(set(result.signals) - self._signal_names)
        if unknown:
            raise LogError(f"{self.path}: {result.model} signal {unknown[0]!r} is not a {self.machine} signal")
        chosen = [s for s in self._signals if s.name == "t"] + [s for s in self._signals if s.name in result.signals
                                                                 and s.name != "t"]  # fmt: skip
        schema = (type_name(self.machine, "Signals"), signals_schema(self.machine, chosen))
        self._write_samples(signals_topic(result.model), schema, result.t, result.signals, result.model)

    def write_inputs(self, t: np.ndarray, inputs: dict[str, np.ndarray]) -> None:
        """One message per sample time ``t`` (s) on ``/inputs`` with every input's value."""
        unknown = sorted(set(inputs) - set(self._inputs))
        if unknown:
            raise LogError(f"{self.path}: input {unknown[0]!r} is not a {self.machine} input")
        given = {k: v for k, v in self._inputs.items() if k in inputs}
        schema = (type_name(self.machine, "Inputs"), inputs_schema(self.machine, given))
        self._write_samples(INPUTS_TOPIC, schema, t, inputs, "inputs")

    def write_metrics(self, metrics: dict) -> None:
        """The run's metrics as one JSON message on ``/metrics`` at t = 0 (non-finite numbers become null)."""
        try:
            text = json.dumps(_json(metrics))
        except TypeError as err:
            raise LogError(f"{self.path}: metrics are not JSON-serialisable ({err})") from None
        self._guarded(lambda: self._add(self._json_channel(METRICS_TOPIC, METRICS_SCHEMA), 0, text.encode()))

    def write_scene(
        self,
        model: mujoco.MjModel,
        result: SimResult,
        offset_y: float = 0.0,
        stride: int = 1,
        world: mujoco.MjModel | None = None,
    ) -> None:
        """``/scene`` entities for the bodies in ``result.poses`` and their ``/tf`` frames at every ``stride``-th
        sample (the 3D view needs far fewer frames than the plots), with a text label naming the model and the
        ground and bumps under it: :meth:`start_scene` on ``result``'s first sample, then :meth:`write_tf`."""
        self.start_scene(model, result, offset_y, stride, world)
        self.write_tf(result)

    def start_scene(
        self,
        model: mujoco.MjModel,
        result: SimResult,
        offset_y: float = 0.0,
        stride: int = 1,
        world: mujoco.MjModel | None = None,
    ) -> None:
        """The ``/scene`` entities of the bodies in ``result.poses`` (its first slice will do), at its first time.

        Frames are ``<result.model>/<body>`` under ``world``; body poses are shifted by ``offset_y`` (m) in
        world y so that two models of the same machine stand side by side. Each model's bodies are drawn in its
        colour (:data:`.foxglove.MODEL_RGBA`); the terrain entity ``<result.model>/terrain`` draws the world-body
        geoms of ``world`` (the compiled scene: floor, bumps), or flat ground at z = 0 without one. Later
        :meth:`write_tf` calls with the model's consecutive slices log every ``stride``-th sample's frames.
        """
        times = self._times(result.t, result.model)
        bodies: list[tuple[str, int]] = []
        for name in result.poses:
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            if body < 0:
                raise LogError(f"{self.path}: {result.model} pose of body {name!r}, which the MJCF does not have")
            bodies.append((name, body))
        if not bodies or not times:
            return
        frames = [(f"{result.model}/{name}", body) for name, body in bodies]
        entities = scene_entities(model, self.machine, result.model, frames, times[0], offset_y, world)
        scene = self._json_channel(SCENE_TOPIC, foxglove.SCENE_UPDATE_SCHEMA)
        text = json.dumps(foxglove.scene_update(entities)).encode()
        self._guarded(lambda: self._add(scene, times[0], text))
        self._tf[result.model] = _Frames(tuple(name for name, _ in bodies), offset_y, max(1, int(stride)))

    def write_tf(self, result: SimResult) -> None:
        """``/tf`` frames of ``result`` (a model's next slice of samples; every ``stride``-th sample of the whole
        run, counted from its first) for the bodies :meth:`start_scene` drew; nothing before it was called."""
        frames = self._tf.get(result.model)
        if frames is None:
            return
        times = self._times(result.t, result.model)
        poses = []
        for name in frames.bodies:
            p = np.asarray(result.poses.get(name, np.zeros((0, 7))), dtype=float)
            if p.shape != (len(times), 7):
                raise LogError(
                    f"{self.path}: {result.model} poses of {name!r} have shape {p.shape}, expected ({len(times)}, 7)"
                )
            poses.append((f"{result.model}/{name}", p + np.array([0, frames.offset_y, 0, 0, 0, 0, 0])))
        first = (-frames.seen) % frames.stride
        frames.seen += len(times)
        tf = self._json_channel(TF_TOPIC, foxglove.FRAME_TRANSFORMS_SCHEMA)
        picked = times[first :: frames.stride]
        texts = foxglove.frame_transforms_json(
            picked, WORLD_FRAME, [frame for frame, _ in poses], [p[first :: frames.stride] for _, p in poses]
        )

        def add() -> None:
            for t_ns, text in zip(picked, texts, strict=True):
                self._add(tf, t_ns, text)

        self._guarded(add)

    def _start(self, metadata: dict[str, dict[str, str]]) -> None:
        self._writer.start(profile="", library=f"bondbench {version()}")
        self._writer.add_metadata("log", {"machine": self.machine})
        for record, values in metadata.items():
            self._writer.add_metadata(record, dict(values))
        self._writer.flush()
        self._file.flush()

    def _guarded(self, action) -> None:
        if self._closed:
            raise LogError(f"{self.path}: MCAP log is already closed")
        try:
            action()
        except OSError as err:
            raise LogError(f"{self.path}: cannot write MCAP log ({err.strerror})") from None

    def _schema(self, name: str, encoding: str, data: bytes) -> int:
        key = (name, data.decode())
        if key not in self._schemas:
            self._schemas[key] = self._writer.register_schema(name, encoding, data)
        return self._schemas[key]

    def _json_channel(self, topic: str, schema: dict) -> int:
        if topic not in self._channels:
            schema_id = self._schema(schema["title"], "jsonschema", json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(topic, "json", schema_id)
        return self._channels[topic]

    def _sample_channel(self, topic: str, schema: tuple[str, str], what: str) -> tuple[int, tuple[str, ...]]:
        """The channel of ``topic`` (registered with ``schema``, name and ros2msg text, on first use) and its
        fields; a later slice must carry the same fields."""
        fields = tuple(schema_fields(schema[1]) or ())
        if topic not in self._channels:
            schema_id = self._schema(schema[0], "ros2msg", schema[1].encode())
            self._channels[topic] = self._writer.register_channel(topic, "cdr", schema_id)
            self._fields[topic] = fields
        elif self._fields[topic] != fields:
            raise LogError(f"{self.path}: {what} slice has other signals than the ones before it on {topic}")
        return self._channels[topic], fields

    def _add(self, channel: int, t_ns: int, data: bytes) -> None:
        self._writer.add_message(channel, log_time=t_ns, data=data, publish_time=t_ns)
        self._file.flush()  # a chunk the writer just finished goes to the OS now (nothing to do otherwise)

    def _times(self, t: np.ndarray, what: str) -> list[int]:
        t = np.asarray(t, dtype=float)
        if t.ndim != 1 or not np.isfinite(t).all() or (t < 0).any():
            raise LogError(f"{self.path}: {what} time must be a 1-D array of finite times >= 0 s")
        return np.rint(t * 1e9).astype(np.int64).tolist()

    def _write_samples(
        self, topic: str, schema: tuple[str, str], t: np.ndarray, values: Mapping[str, np.ndarray], what: str
    ) -> None:
        times = self._times(t, what)
        channel, fields = self._sample_channel(topic, schema, what)
        records = np.zeros(len(times), dtype=cdr_dtype(fields))
        records["_cdr"] = np.void(CDR_HEADER)
        records["t"] = np.asarray(t, dtype=float)
        for name in fields[1:]:
            arr = np.asarray(values[name], dtype=float)
            if arr.shape != (len(times),):
                raise LogError(f"{self.path}: {what} {name!r} has shape {arr.shape}, expected ({len(times)},)")
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise LogError(f"{self.path}: {what} {name!r} is not finite at t = {records['t'][bad[0]]:.6g} s")
            records[name] = arr
        data, size = records.tobytes(), records.dtype.itemsize

        def add() -> None:
            for i, t_ns in enumerate(times):
                self._add(channel, t_ns, data[i * size : (i + 1) * size])

        self._guarded(add)


@dataclass
class _Frames:
    """A model's bodies drawn in the 3D view, their y offset (m), the ``/tf`` stride and the samples seen so far."""

    bodies: tuple[str, ...]
    offset_y: float
    stride: int
    seen: int = 0
