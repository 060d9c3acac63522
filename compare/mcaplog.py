"""Writing one comparison run (both models) to an MCAP file that stays readable even if the process dies.

Channels (JSON messages, ``jsonschema`` schemas; log time = simulated time in ns):

* ``/reduced/signals``, ``/fullbody/signals`` (``/<SimResult.model>/signals``): one message per sample,
  ``{"t": s, "<signal>": value, ...}``, one schema per machine shared by both; descriptions carry the units;
* ``/inputs``: the scenario inputs sampled, ``{"t": s, "<input>": value, ...}``;
* ``/metrics``: one JSON object (per-signal metrics and per-model stats, as the harness gives them), at t = 0;
* ``/tf`` (``foxglove.FrameTransforms``): per sample, parent ``world``, children ``<model>/<body>``;
* ``/scene`` (``foxglove.SceneUpdate``): once per model, one frame-locked entity per body from its MJCF geoms.

Metadata records (string values: the harness's ``scenario``, ``parameters``, ``mjcf`` (MJCF sha256) and
``versions``, plus ``log`` with the machine) are written first, so a truncated file keeps them; a ``run``
record with ``status`` complete/aborted is written on close. Chunks are small and flushed to the OS as soon
as they are finished, so a killed writer loses at most the chunk in progress.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from importlib import metadata as package_metadata
from pathlib import Path
from types import TracebackType
from typing import IO

import mujoco
import numpy as np
from mcap.writer import CompressionType, Writer

from bondbench.compare import foxglove
from bondbench.compare.outputs import part_of
from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import Signal
from bondbench.mjcf.results import SimResult

CHUNK_SIZE = 4096  # bytes of uncompressed messages per chunk: what a killed writer can lose at most
INPUTS_TOPIC = "/inputs"
METRICS_TOPIC = "/metrics"
TF_TOPIC = "/tf"
SCENE_TOPIC = "/scene"
WORLD_FRAME = "world"
_MODEL_NAME = re.compile(r"^[A-Za-z0-9_-]+$")


class LogError(BondbenchError):
    """An MCAP log that cannot be written or read back, or data that does not fit its schema."""


def signals_topic(model: str) -> str:
    """Channel of a model's signals, e.g. ``/reduced/signals``."""
    return f"/{model}/signals"


def signals_schema(machine: str, signals: Sequence[Signal]) -> dict:
    """JSON schema of one signal sample of ``machine``: every signal a number, described with its unit."""
    props = {s.name: {"type": "number", "description": f"{s.description} ({s.unit})"} for s in signals}
    return {
        "title": f"bondbench.{machine.capitalize()}Signals",
        "description": f"One sample of the {machine} signals (the same for the reduced and full-body model)",
        "type": "object",
        "properties": props,
        "required": ["t"],
        "additionalProperties": False,
    }


def inputs_schema(machine: str, inputs: Mapping[str, str]) -> dict:
    """JSON schema of one sample of the scenario inputs of ``machine``."""
    props = {"t": {"type": "number", "description": "simulated time (s)"}}
    props.update({name: {"type": "number", "description": text} for name, text in inputs.items()})
    return {
        "title": f"bondbench.{machine.capitalize()}Inputs",
        "description": f"The scenario inputs of the {machine}, sampled",
        "type": "object",
        "properties": props,
        "required": ["t"],
        "additionalProperties": False,
    }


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
        self._schemas: dict[str, int] = {}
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
        status = {"status": "complete"} if error is None else {"status": "aborted", "error": str(error)}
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

    def write_signals(self, result: SimResult) -> None:
        """One message per sample of ``result`` on ``/<result.model>/signals``."""
        if not _MODEL_NAME.match(result.model):
            raise LogError(f"{self.path}: model name {result.model!r} is not usable in a channel name")
        unknown = sorted(set(result.signals) - self._signal_names)
        if unknown:
            raise LogError(f"{self.path}: {result.model} signal {unknown[0]!r} is not a {self.machine} signal")
        schema = signals_schema(self.machine, self._signals)
        self._write_samples(signals_topic(result.model), schema, result.t, result.signals, result.model)

    def write_inputs(self, t: np.ndarray, inputs: dict[str, np.ndarray]) -> None:
        """One message per sample time ``t`` (s) on ``/inputs`` with every input's value."""
        unknown = sorted(set(inputs) - set(self._inputs))
        if unknown:
            raise LogError(f"{self.path}: input {unknown[0]!r} is not a {self.machine} input")
        self._write_samples(INPUTS_TOPIC, inputs_schema(self.machine, self._inputs), t, inputs, "inputs")

    def write_metrics(self, metrics: dict) -> None:
        """The run's metrics as one JSON message on ``/metrics`` at t = 0 (non-finite numbers become null)."""
        try:
            text = json.dumps(_json(metrics))
        except TypeError as err:
            raise LogError(f"{self.path}: metrics are not JSON-serialisable ({err})") from None
        self._add(self._channel(METRICS_TOPIC, METRICS_SCHEMA), 0, text)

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
        ground and bumps under it.

        Frames are ``<result.model>/<body>`` under ``world``; body poses are shifted by ``offset_y`` (m) in
        world y so that two models of the same machine stand side by side. Each model's bodies are drawn in its
        colour (:data:`.foxglove.MODEL_RGBA`); the terrain entity ``<result.model>/terrain`` draws the world-body
        geoms of ``world`` (the compiled scene: floor, bumps), or flat ground at z = 0 without one.
        """
        times = self._times(result.t, result.model)
        bodies: list[tuple[str, int, np.ndarray]] = []
        for name, poses in result.poses.items():
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            if body < 0:
                raise LogError(f"{self.path}: {result.model} pose of body {name!r}, which the MJCF does not have")
            poses = np.asarray(poses, dtype=float)
            if poses.shape != (len(times), 7):
                raise LogError(
                    f"{self.path}: {result.model} poses of {name!r} have shape {poses.shape}, "
                    f"expected ({len(times)}, 7)"
                )
            bodies.append((f"{result.model}/{name}", body, poses + np.array([0, offset_y, 0, 0, 0, 0, 0])))
        if not bodies or not times:
            return
        frames = [(frame, body) for frame, body, _ in bodies]
        entities = scene_entities(model, self.machine, result.model, frames, times[0], offset_y, world)
        scene = self._channel(SCENE_TOPIC, foxglove.SCENE_UPDATE_SCHEMA)
        self._add(scene, times[0], json.dumps(foxglove.scene_update(entities)))
        tf = self._channel(TF_TOPIC, foxglove.FRAME_TRANSFORMS_SCHEMA)
        for i, t_ns in list(enumerate(times))[:: max(1, int(stride))]:
            transforms = [
                foxglove.frame_transform(t_ns, WORLD_FRAME, frame, p[i, :3], p[i, 3:]) for frame, _, p in bodies
            ]
            self._add(tf, t_ns, json.dumps({"transforms": transforms}))

    def _start(self, metadata: dict[str, dict[str, str]]) -> None:
        self._writer.start(profile="", library=f"bondbench {package_metadata.version('bondbench')}")
        self._writer.add_metadata("log", {"machine": self.machine})
        for record, values in metadata.items():
            self._writer.add_metadata(record, dict(values))
        self._file.flush()

    def _guarded(self, action) -> None:
        if self._closed:
            raise LogError(f"{self.path}: MCAP log is already closed")
        try:
            action()
        except OSError as err:
            raise LogError(f"{self.path}: cannot write MCAP log ({err.strerror})") from None

    def _channel(self, topic: str, schema: dict) -> int:
        if topic not in self._channels:
            name = schema["title"]
            if name not in self._schemas:
                data = json.dumps(schema).encode()
                self._schemas[name] = self._writer.register_schema(name, "jsonschema", data)
            self._channels[topic] = self._writer.register_channel(topic, "json", self._schemas[name])
        return self._channels[topic]

    def _add(self, channel: int, t_ns: int, text: str) -> None:
        def add() -> None:
            self._writer.add_message(channel, log_time=t_ns, data=text.encode(), publish_time=t_ns)
            self._file.flush()  # a chunk the writer just finished goes to the OS now, not at close

        self._guarded(add)

    def _times(self, t: np.ndarray, what: str) -> list[int]:
        t = np.asarray(t, dtype=float)
        if t.ndim != 1 or not np.isfinite(t).all() or (t < 0).any():
            raise LogError(f"{self.path}: {what} time must be a 1-D array of finite times >= 0 s")
        return [round(x * 1e9) for x in t.tolist()]

    def _write_samples(self, topic: str, schema: dict, t: np.ndarray, values: dict[str, np.ndarray], what: str) -> None:
        times = self._times(t, what)
        cols: dict[str, list[float]] = {"t": np.asarray(t, dtype=float).tolist()}
        for name, value in values.items():
            if name == "t":
                continue
            arr = np.asarray(value, dtype=float)
            if arr.shape != (len(times),):
                raise LogError(f"{self.path}: {what} {name!r} has shape {arr.shape}, expected ({len(times)},)")
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise LogError(f"{self.path}: {what} {name!r} is not finite at t = {cols['t'][bad[0]]:.6g} s")
            cols[name] = arr.tolist()
        channel = self._channel(topic, schema)
        names = list(cols)
        for t_ns, row in zip(times, zip(*cols.values(), strict=True), strict=True):
            self._add(channel, t_ns, json.dumps(dict(zip(names, row, strict=True))))
