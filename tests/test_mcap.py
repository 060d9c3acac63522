"""MCAP logs: signals round-trip exactly, every message fits its schema, the 3D scene matches the MJCF."""

import json
import struct

import jsonschema
import mujoco
import numpy as np
import pytest
from mcap.reader import make_reader

from bondbench.compare import foxglove
from bondbench.compare.inspect import read_log
from bondbench.compare.mcaplog import CHUNK_SIZE, LogError, RunLog
from bondbench.mjcf import model_path
from bondbench.mjcf.files import compile_file
from bondbench.mjcf.names import names_of
from bondbench.mjcf.results import RunStats, SimResult
from bondbench.mjcf.truck.names import INPUTS, SIGNALS

TRUCK_BODIES = ("base", "cab", "cargo", "tyre_fl", "tyre_fr", "tyre_rl", "tyre_rr")


@pytest.fixture(scope="module")
def truck_model() -> mujoco.MjModel:
    return compile_file(model_path("truck", "truck.xml"))


def synthetic(model_name: str, n: int = 300, rate: float = 1000.0, phase: float = 0.0) -> SimResult:
    """Every truck signal a distinct sine with awkward decimals; poses rolling about x by 0.1 sin(t)."""
    t = np.arange(n) / rate
    names = [s for s in names_of(SIGNALS) if s != "t"]
    signals = {s: (i + 1) * 1e-3 * np.sin(7.3 * t + i + phase) + 1 / 3 for i, s in enumerate(names)}
    angle = 0.1 * np.sin(t)
    quat = np.column_stack([np.cos(angle / 2), np.sin(angle / 2), 0 * t, 0 * t])
    poses = {b: np.column_stack([0 * t + i, 0 * t, 1 + 0.01 * t, quat]) for i, b in enumerate(TRUCK_BODIES)}
    return SimResult(model_name, t, signals, RunStats(0.1, n, n, "RK4", 1 / rate), poses)


def write_run(path, truck_model, reduced=None, fullbody=None) -> tuple[SimResult, SimResult]:
    reduced = reduced or synthetic("reduced", phase=0.2)
    fullbody = fullbody or synthetic("fullbody")
    meta = {"scenario": {"name": "bump", "speed_kmh": "60"}, "mjcf": {"truck.xml": "ab" * 32}}
    with RunLog(path, "truck", SIGNALS, INPUTS, meta) as log:
        log.write_inputs(fullbody.t, {"road_fl": 0.03 * fullbody.t, "road_rate_rr": 0 * fullbody.t})
        log.write_signals(reduced)
        log.write_signals(fullbody)
        log.write_scene(truck_model, fullbody)
        log.write_scene(truck_model, reduced, offset_y=6.0)
        log.write_metrics({"nrmse": np.float64(0.004), "undefined": float("nan"), "peaks": np.arange(3)})
    return reduced, fullbody


def messages(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        return [(s, c, m) for s, c, m in reader.iter_messages(log_time_order=False)]


def test_every_signal_round_trips_exactly(tmp_path, truck_model):
    path = tmp_path / "run.mcap"
    reduced, fullbody = write_run(path, truck_model)
    log = read_log(path)
    assert not log.truncated
    for result in (reduced, fullbody):
        back = log.signals(result.model)
        assert set(back) == set(names_of(SIGNALS))
        assert np.array_equal(back["t"], result.t)
        for name, values in result.signals.items():
            assert np.array_equal(back[name], values), name
    assert np.array_equal(read_log(path).signals("fullbody")["susp_defl_rl"], fullbody.signals["susp_defl_rl"])


def cdr_fields(schema_text: str) -> list[str]:
    """The fields of a ros2msg schema of float64 fields, parsed here independently of the writer's reader."""
    out = []
    for line in schema_text.splitlines():
        code = line.split("#")[0].split()
        if code:
            assert code[0] == "float64" and len(code) == 2, line
            out.append(code[1])
    return out


def test_every_message_validates_against_its_channel_schema(tmp_path, truck_model):
    path = tmp_path / "run.mcap"
    write_run(path, truck_model)
    seen: dict[str, int] = {}
    validators = {}
    for schema, channel, message in messages(path):
        if schema.encoding == "ros2msg":  # samples: CDR, a little-endian header then one float64 per field
            assert channel.message_encoding == "cdr" and message.data[:4] == b"\x00\x01\x00\x00"
            fields = cdr_fields(schema.data.decode())
            assert fields[0] == "t" and len(message.data) == 4 + 8 * len(fields)
            assert struct.unpack_from("<d", message.data, 4)[0] * 1e9 == pytest.approx(message.log_time, abs=1)
        else:
            if schema.id not in validators:
                assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
                body = json.loads(schema.data)
                jsonschema.Draft202012Validator.check_schema(body)
                validators[schema.id] = jsonschema.Draft202012Validator(body)
            validators[schema.id].validate(json.loads(message.data))
        seen[f"{channel.topic} {schema.name}"] = seen.get(f"{channel.topic} {schema.name}", 0) + 1
    assert seen == {
        "/inputs bondbench/msg/TruckInputs": 300,
        "/reduced/signals bondbench/msg/TruckSignals": 300,
        "/fullbody/signals bondbench/msg/TruckSignals": 300,
        "/scene foxglove.SceneUpdate": 2,
        "/tf foxglove.FrameTransforms": 600,
        "/metrics bondbench.Metrics": 1,
    }


def test_schema_rejects_what_it_should():
    validator = jsonschema.Draft202012Validator(foxglove.SCENE_UPDATE_SCHEMA)
    entity = foxglove.scene_entity(
        0, "f", "f", {"cylinders": [foxglove.cylinder([0, 0, 0], [1, 0, 0, 0], 1, 2, [1] * 4)]}, {}
    )
    assert validator.is_valid(foxglove.scene_update([entity]))
    del entity["cylinders"][0]["top_scale"]
    assert not validator.is_valid(foxglove.scene_update([entity]))
    tf = jsonschema.Draft202012Validator(foxglove.FRAME_TRANSFORMS_SCHEMA)
    good = foxglove.frame_transform(1_500_000_000, "world", "a", [0, 0, 0], [1, 0, 0, 0])
    assert good["timestamp"] == {"sec": 1, "nsec": 500_000_000}
    assert tf.is_valid({"transforms": [good]})
    assert not tf.is_valid({"transforms": [dict(good, timestamp={"sec": 1.5, "nsec": 0})]})


def test_signal_schema_carries_units_and_is_shared(tmp_path, truck_model):
    path = tmp_path / "run.mcap"
    write_run(path, truck_model)
    schemas = {c.topic: s for s, c, _ in messages(path)}
    assert schemas["/reduced/signals"].id == schemas["/fullbody/signals"].id  # one schema, registered once
    lines = {line.split()[1]: line for line in schemas["/fullbody/signals"].data.decode().splitlines()
             if not line.startswith("#")}  # fmt: skip
    assert list(lines) == names_of(SIGNALS)  # every signal, in the machine's order, t first
    assert lines["susp_defl_rl"].endswith("(m)") and "suspension deflection" in lines["susp_defl_rl"]
    assert lines["susp_force_rl"].endswith("(N)")
    assert cdr_fields(schemas["/inputs"].data.decode()) == ["t", "road_fl", "road_rate_rr"]  # the inputs given


def test_foxglove_message_paths_of_the_layouts_resolve_to_schema_fields(tmp_path, truck_model):
    """The shipped layouts plot ``/<model>/signals.<field>``: each such field is a field of the logged schema."""
    from bondbench.compare.registry import get

    path = tmp_path / "run.mcap"
    write_run(path, truck_model)
    schemas = {c.topic: cdr_fields(s.data.decode()) for s, c, _ in messages(path) if s.encoding == "ros2msg"}
    layout = json.loads(get("truck").foxglove_layout.read_text())
    paths = [p["value"] for k, v in layout["configById"].items() if k.startswith("Plot!") for p in v["paths"]]
    assert paths
    for value in paths:
        topic, field = value.split(".", 1)
        assert field in schemas[topic], value


def test_log_time_is_simulated_time_and_metadata_is_kept(tmp_path, truck_model):
    path = tmp_path / "run.mcap"
    _, fullbody = write_run(path, truck_model)
    times = [m.log_time for _, c, m in messages(path) if c.topic == "/fullbody/signals"]
    assert times == [round(t * 1e9) for t in fullbody.t]
    log = read_log(path)
    assert log.metadata["scenario"] == {"name": "bump", "speed_kmh": "60"}
    assert log.metadata["log"] == {"machine": "truck"}
    assert log.metadata["run"] == {"status": "complete"}
    metrics = log.rows["/metrics"][0]
    assert metrics == {"nrmse": 0.004, "undefined": None, "peaks": [0, 1, 2]}


def test_tf_converts_quaternion_order_and_offsets_the_reduced_model(tmp_path, truck_model):
    path = tmp_path / "run.mcap"
    reduced, fullbody = write_run(path, truck_model)
    tfs = [json.loads(m.data)["transforms"] for _, c, m in messages(path) if c.topic == "/tf"]
    by_frame = {}
    for transforms in tfs:
        for tr in transforms:
            by_frame.setdefault(tr["child_frame_id"], []).append(tr)
    assert set(by_frame) == {f"{m}/{b}" for m in ("reduced", "fullbody") for b in TRUCK_BODIES}
    i = 123
    full, red = by_frame["fullbody/cab"][i], by_frame["reduced/cab"][i]
    q = fullbody.poses["cab"][i, 3:]
    assert full["parent_frame_id"] == "world"
    assert full["rotation"] == {"x": q[1], "y": q[2], "z": q[3], "w": q[0]}
    assert full["rotation"]["x"] > 0 and full["rotation"]["w"] > 0.99
    assert red["translation"]["y"] - full["translation"]["y"] == pytest.approx(6.0)
    assert red["translation"]["x"] == full["translation"]["x"] == 1.0
    assert full["timestamp"] == foxglove.stamp(round(fullbody.t[i] * 1e9))


def test_scene_entities_follow_the_mjcf_geoms(tmp_path, truck_model):
    path = tmp_path / "run.mcap"
    write_run(path, truck_model)
    scenes = [json.loads(m.data) for _, c, m in messages(path) if c.topic == "/scene"]
    entities = {e["id"]: e for scene in scenes for e in scene["entities"]}
    extra = {f"{m}/{what}" for m in ("reduced", "fullbody") for what in ("label", "terrain")}  # test_foxglove_scene
    assert set(entities) - extra == {f"{m}/{b}" for m in ("reduced", "fullbody") for b in TRUCK_BODIES}
    base = entities["fullbody/base"]
    assert base["frame_id"] == "fullbody/base" and base["frame_locked"] is True
    rail = truck_model.geom("base_rail_l")
    sizes = sorted(tuple(c["size"].values()) for c in base["cubes"])
    assert len(base["cubes"]) == 4 and tuple(2 * rail.size) in sizes  # box half-sizes doubled
    tyre = entities["fullbody/tyre_rl"]
    assert len(tyre["cylinders"]) == 1  # the visual geom only; the collision twin (group 3) is skipped
    cyl = tyre["cylinders"][0]
    assert cyl["size"] == {"x": 1.2, "y": 1.2, "z": 0.5}
    assert cyl["bottom_scale"] == cyl["top_scale"] == 1.0
    o = cyl["pose"]["orientation"]
    axis = np.zeros(3)
    mujoco.mju_rotVecQuat(axis, np.array([0.0, 0.0, 1.0]), np.array([o["w"], o["x"], o["y"], o["z"]]))
    assert np.allclose(axis, [0, 1, 0])  # zaxis="0 1 0": the wheel axle along y


def test_capsule_sphere_ellipsoid_mesh_and_plane_primitives():
    xml = """
    <mujoco><asset><mesh name="m" vertex="0 0 0 2 0 0 0 4 0 2 4 0 0 0 6 2 0 6 0 4 6 2 4 6"/></asset>
      <worldbody><body name="b">
        <geom name="cap" type="capsule" size="0.1 0.5" pos="1 0 0" zaxis="1 0 0" rgba="1 0 0 1"/>
        <geom name="sph" type="sphere" size="0.3"/>
        <geom name="ell" type="ellipsoid" size="0.1 0.2 0.3"/>
        <geom name="msh" type="mesh" mesh="m"/>
        <geom name="pln" type="plane" size="1 1 1"/>
      </body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    cap = foxglove.geom_primitives(model, model.geom("cap").id)
    assert cap["cylinders"][0]["size"] == {"x": 0.2, "y": 0.2, "z": 1.0}
    ends = sorted(s["pose"]["position"]["x"] for s in cap["spheres"])
    assert ends == pytest.approx([0.5, 1.5])  # +-half-length along the capsule axis (world x here)
    assert cap["spheres"][0]["size"] == {"x": 0.2, "y": 0.2, "z": 0.2}
    assert cap["cylinders"][0]["color"] == {"r": 1.0, "g": 0.0, "b": 0.0, "a": 1.0}
    sph = foxglove.geom_primitives(model, model.geom("sph").id)
    assert sph["spheres"][0]["size"] == pytest.approx({"x": 0.6, "y": 0.6, "z": 0.6})
    ell = foxglove.geom_primitives(model, model.geom("ell").id)
    assert ell["spheres"][0]["size"] == pytest.approx({"x": 0.2, "y": 0.4, "z": 0.6})
    box = foxglove.geom_primitives(model, model.geom("msh").id)["cubes"][0]  # a 2 x 4 x 6 cuboid mesh
    o, size = box["pose"]["orientation"], np.array(list(box["size"].values()))
    world = np.zeros(3)
    mujoco.mju_rotVecQuat(world, size, np.array([o["w"], o["x"], o["y"], o["z"]]))
    assert np.abs(world) == pytest.approx([2, 4, 6])  # whichever inertial frame MuJoCo gave the mesh
    assert list(box["pose"]["position"].values()) == pytest.approx([1, 2, 3])  # the cuboid's centre
    assert foxglove.geom_primitives(model, model.geom("pln").id) == {}


def test_a_log_being_written_is_readable_up_to_the_last_chunk(tmp_path):
    path = tmp_path / "live.mcap"
    log = RunLog(path, "truck", SIGNALS, INPUTS, {})
    result = synthetic("fullbody", n=2000)
    log.write_signals(result)
    assert not path.exists() and log.part == tmp_path / "live.mcap.part"  # moved into place when whole
    live = read_log(log.part)  # the writer is still open: no summary, no footer yet
    size = 4 + 8 * len(names_of(SIGNALS))  # one CDR sample of every truck signal
    assert live.truncated
    assert 2000 - CHUNK_SIZE // size - 1 <= live.messages < 2000
    log.close()
    assert read_log(path).messages == 2000 and not read_log(path).truncated and not log.part.exists()


def test_aborted_run_still_leaves_a_complete_file(tmp_path):
    path = tmp_path / "aborted.mcap"
    with pytest.raises(RuntimeError, match="model blew up"), RunLog(path, "truck", SIGNALS, INPUTS, {}) as log:
        log.write_signals(synthetic("reduced", n=50))
        raise RuntimeError("model blew up")
    log = read_log(path)
    assert not log.truncated and log.messages == 50
    assert log.metadata["run"] == {"status": "aborted", "error": "model blew up"}


@pytest.mark.parametrize("where", ["missing_dir/run.mcap", "."])
def test_unwritable_path_is_one_line_error_naming_it(tmp_path, where):
    path = tmp_path / where
    with pytest.raises(LogError) as err:
        RunLog(path, "truck", SIGNALS, INPUTS, {})
    assert str(path) in str(err.value) and "\n" not in str(err.value)


def test_bad_data_is_refused_with_the_name_and_time(tmp_path, truck_model):
    with RunLog(tmp_path / "bad.mcap", "truck", SIGNALS, INPUTS, {}) as log:
        result = synthetic("reduced", n=10)
        result.signals["susp_defl_rl"] = result.signals["susp_defl_rl"].copy()
        result.signals["susp_defl_rl"][4] = np.nan
        with pytest.raises(LogError, match=r"'susp_defl_rl' is not finite at t = 0.004 s"):
            log.write_signals(result)
        with pytest.raises(LogError, match="'boom_angle' is not a truck signal"):
            log.write_signals(SimResult("reduced", result.t, {"boom_angle": result.t}, result.stats))
        with pytest.raises(LogError, match="input 'steer' is not a truck input"):
            log.write_inputs(result.t, {"steer": result.t})
        with pytest.raises(LogError, match="body 'bucket'"):
            log.write_scene(
                truck_model, SimResult("reduced", result.t, {}, result.stats, {"bucket": np.zeros((10, 7))})
            )
        with pytest.raises(LogError, match="metrics are not JSON-serialisable"):
            log.write_metrics({"model": object()})
    with pytest.raises(LogError, match="metadata scenario.speed must be a str"):
        RunLog(tmp_path / "y.mcap", "truck", SIGNALS, INPUTS, {"scenario": {"speed": 60}})


def test_frame_transforms_text_is_the_json_of_frame_transform():
    """The templated /tf text parses to exactly what :func:`foxglove.frame_transform` builds, awkward values too."""
    rng = np.random.default_rng(3)
    poses = [rng.normal(size=(4, 7)) * 10.0 ** rng.integers(-9, 9, size=(4, 7)) for _ in range(2)]
    times = [0, 999_999_999, 1_500_000_000, 12_345_678_901]
    texts = foxglove.frame_transforms_json(times, "world", ["fullbody/base", 'odd "%d" name'], poses)
    for i, (t_ns, text) in enumerate(zip(times, texts, strict=True)):
        expected = [foxglove.frame_transform(t_ns, "world", f, p[i, :3], p[i, 3:])
                    for f, p in zip(["fullbody/base", 'odd "%d" name'], poses, strict=True)]  # fmt: skip
        assert json.loads(text) == {"transforms": expected}
    assert jsonschema.Draft202012Validator(foxglove.FRAME_TRANSFORMS_SCHEMA).is_valid(json.loads(texts[2]))
