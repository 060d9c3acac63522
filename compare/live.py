"""The live view of a drive session: a Foxglove WebSocket server on localhost (the ``foxglove-sdk`` package)
publishing the channels of the MCAP logs (:mod:`.mcaplog`) with the same schemas and messages: the model's
``/<model>/signals``, ``/inputs`` (the held commands), ``/tf``, ``/scene`` and, at the end, ``/metrics``. So a
machine's shipped Foxglove layout works live as it does on a log. The scene is sent when the session starts,
to every client that subscribes to it, and once a second; message times are simulated time, which the server
also broadcasts as the clients' current time.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence

import foxglove
import mujoco
from foxglove.websocket import Capability, ServerListener

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import Signal

from . import foxglove as messages
from .mcaplog import (
    INPUTS_TOPIC,
    METRICS_SCHEMA,
    METRICS_TOPIC,
    SCENE_TOPIC,
    TF_TOPIC,
    WORLD_FRAME,
    encode_sample,
    inputs_schema,
    scene_entities,
    schema_fields,
    signals_schema,
    signals_topic,
    type_name,
)

HOST = "127.0.0.1"  # the live view is served on this machine only
PORT = 8765  # Foxglove's default WebSocket port
_STAMP_NS = 987_654_321_123_456_789  # a time no session reaches: where the scene's text takes the present time


class LiveError(BondbenchError):
    """The live view cannot be served (e.g. its port is taken)."""


def _channel(context: foxglove.Context, topic: str, schema: dict) -> foxglove.Channel:
    data = json.dumps(schema).encode()
    return foxglove.Channel(topic, schema=foxglove.Schema(name=schema["title"], encoding="jsonschema", data=data),
                            message_encoding="json", context=context)  # fmt: skip


def _sample_channel(context: foxglove.Context, topic: str, name: str, text: str) -> tuple[foxglove.Channel, list[str]]:
    """A channel of CDR samples with the log's ros2msg schema ``text``, and its fields."""
    schema = foxglove.Schema(name=name, encoding="ros2msg", data=text.encode())
    return foxglove.Channel(topic, schema=schema, message_encoding="cdr", context=context), schema_fields(text) or []


def _stamp(t_ns: int) -> str:
    """A Foxglove time as :func:`json.dumps` writes it in the scene's text."""
    return json.dumps(messages.stamp(t_ns))


class _Listener(ServerListener):
    """Marks the scene as wanted when a client subscribes to it."""

    def __init__(self, view: LiveView) -> None:
        self.view = view

    def on_subscribe(self, client, channel) -> None:
        if channel.topic == SCENE_TOPIC:
            self.view.scene_wanted = True


class LiveView:
    """A Foxglove WebSocket server on ``HOST:port`` (0: any free port) for one model (``model_name``) of
    ``machine``; ``frames`` are (frame, MuJoCo body id) of the bodies of ``model`` drawn, ``world`` the ground."""

    def __init__(
        self,
        port: int,
        machine: str,
        model_name: str,
        signals: Sequence[Signal],
        inputs: Mapping[str, str],
        model: mujoco.MjModel,
        frames: Sequence[tuple[str, int]],
        world: mujoco.MjModel | None = None,
    ) -> None:
        self.context = foxglove.Context()
        self.scene_wanted = True
        try:
            self.server = foxglove.start_server(name=f"bondbench drive {machine} ({model_name})", host=HOST, port=port,
                                                capabilities=[Capability.Time], server_listener=_Listener(self),
                                                context=self.context)  # fmt: skip
        except RuntimeError as err:
            if "in use" in str(err):
                raise LiveError(
                    f"live view: port {port} on {HOST} is in use (another drive session or Foxglove "
                    "bridge?); choose another with --port N, or run without it: --no-live"
                ) from None
            raise LiveError(f"live view: cannot serve on {HOST}:{port} ({err})") from None
        self.port = self.server.port
        self._signals, self._signal_fields = _sample_channel(
            self.context, signals_topic(model_name), type_name(machine, "Signals"), signals_schema(machine, signals)
        )
        self._inputs, self._input_fields = _sample_channel(
            self.context, INPUTS_TOPIC, type_name(machine, "Inputs"), inputs_schema(machine, inputs)
        )
        self._tf = _channel(self.context, TF_TOPIC, messages.FRAME_TRANSFORMS_SCHEMA)
        self._scene = _channel(self.context, SCENE_TOPIC, messages.SCENE_UPDATE_SCHEMA)
        self._metrics = _channel(self.context, METRICS_TOPIC, METRICS_SCHEMA)
        # the scene's text, built once, split where its time goes: sent in a few microseconds, not milliseconds
        text = json.dumps(messages.scene_update(scene_entities(model, machine, model_name, frames, _STAMP_NS, 0.0,
                                                               world)))  # fmt: skip
        self._scene_parts = text.split(_stamp(_STAMP_NS))
        self._frames = [(frame, model.body(body).name) for frame, body in frames]

    @property
    def url(self) -> str:
        """The WebSocket address a Foxglove client opens."""
        return f"ws://{HOST}:{self.port}"

    def publish(self, t: float, signals: Mapping[str, float], commands: Mapping[str, float]) -> None:
        """One sample at simulated time ``t`` (s): the signals and the held commands."""
        t_ns = round(t * 1e9)
        if self._signals.has_sinks():  # a client subscribed: encode for it
            self._signals.log(encode_sample(self._signal_fields, {**signals, "t": t}), log_time=t_ns)
        if self._inputs.has_sinks():
            self._inputs.log(encode_sample(self._input_fields, {**commands, "t": t}), log_time=t_ns)
        self.server.broadcast_time(t_ns)

    def publish_poses(self, t: float, poses: Mapping[str, Sequence[float]]) -> None:
        """The bodies' frames at ``t`` (s) on ``/tf`` (poses [x, y, z, qw, qx, qy, qz] by body), and the scene
        when it is due."""
        t_ns = round(t * 1e9)
        if not self._tf.has_sinks() and not self._scene.has_sinks():
            return
        if self.scene_wanted:
            self.scene_wanted = False
            self._scene.log(self.scene_text(t_ns), log_time=t_ns)
        transforms = [messages.frame_transform(t_ns, WORLD_FRAME, frame, poses[body][:3], poses[body][3:])
                      for frame, body in self._frames]  # fmt: skip
        self._tf.log(json.dumps({"transforms": transforms}).encode(), log_time=t_ns)

    def scene_text(self, t_ns: int) -> bytes:
        """The ``/scene`` message at ``t_ns`` (ns): the JSON of the scene's entities stamped with that time."""
        return _stamp(t_ns).join(self._scene_parts).encode()

    def publish_metrics(self, metrics: dict, t: float) -> None:
        """The session's metrics (as written to the log's ``/metrics``)."""
        self._metrics.log(json.dumps(metrics).encode(), log_time=round(t * 1e9))

    def close(self) -> None:
        self.server.stop()
