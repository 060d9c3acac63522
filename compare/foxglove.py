"""Foxglove ``FrameTransforms`` and ``SceneUpdate`` messages (JSON encoding) built from MuJoCo data.

The schemas are the JSON schemas Foxglove publishes (``foxglove-sdk/schemas/jsonschema``), vendored unchanged in
``foxglove_schemas/`` with the commit they came from; nothing here copies them by hand. Each model is drawn in
its own colour (:data:`MODEL_RGBA`, the plots' colours) with a text label, over the ground and bumps.
Quaternions are ``x, y, z, w`` here and ``w, x, y, z`` in MuJoCo; lengths in metres.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np

FRAME_TRANSFORMS = "foxglove.FrameTransforms"
SCENE_UPDATE = "foxglove.SceneUpdate"

SCHEMA_DIR = Path(__file__).resolve().parent / "foxglove_schemas"
PRIMITIVES = ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models")
# Each model's colour in the 3D view: the plots' colours (matplotlib tab:blue, tab:orange).
MODEL_RGBA = {"fullbody": (0.12, 0.47, 0.71, 1.0), "reduced": (1.0, 0.50, 0.05, 0.85)}
MODEL_LABELS = {"fullbody": "full (MuJoCo)", "reduced": "reduced (bond graph)"}
GROUND_RGBA = (0.55, 0.52, 0.48, 1.0)
TERRAIN_RGBA = (0.45, 0.35, 0.25, 1.0)
GROUND_SIZE = 200.0  # m: the side of the ground square drawn for a plane (Foxglove has no infinite plane)
GROUND_THICKNESS = 0.02  # m: the ground is a thin cube whose top face is the plane

# MuJoCo's viewer shows geom groups 0-2 by default; Menagerie puts visual geoms in group 2, collision in 3.
VISIBLE_GROUPS = (0, 1, 2)


def _official(name: str) -> dict:
    """The JSON schema Foxglove publishes for ``foxglove.<name>``, vendored in ``foxglove_schemas/`` (see its
    README for the source and version)."""
    return json.loads((SCHEMA_DIR / f"{name}.json").read_text(encoding="utf-8"))


FRAME_TRANSFORMS_SCHEMA: dict = _official("FrameTransforms")
SCENE_UPDATE_SCHEMA: dict = _official("SceneUpdate")


def stamp(t_ns: int) -> dict:
    """Foxglove time ``{"sec", "nsec"}`` from nanoseconds."""
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def vector3(v: Sequence[float]) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def quaternion(q_wxyz: Sequence[float]) -> dict:
    """Foxglove quaternion (x, y, z, w) from a MuJoCo one (w, x, y, z)."""
    return {"x": float(q_wxyz[1]), "y": float(q_wxyz[2]), "z": float(q_wxyz[3]), "w": float(q_wxyz[0])}


def pose(pos: Sequence[float], q_wxyz: Sequence[float]) -> dict:
    return {"position": vector3(pos), "orientation": quaternion(q_wxyz)}


def color(rgba: Sequence[float]) -> dict:
    return {"r": float(rgba[0]), "g": float(rgba[1]), "b": float(rgba[2]), "a": float(rgba[3])}


def frame_transform(t_ns: int, parent: str, child: str, pos: Sequence[float], q_wxyz: Sequence[float]) -> dict:
    """One ``foxglove.FrameTransform``: the child frame's origin ``pos`` (m) and orientation in the parent."""
    return {
        "timestamp": stamp(t_ns),
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": vector3(pos),
        "rotation": quaternion(q_wxyz),
    }


def frame_transforms_json(
    times_ns: Sequence[int], parent: str, frames: Sequence[str], poses: Sequence[np.ndarray]
) -> list[bytes]:
    """One ``foxglove.FrameTransforms`` JSON message per time ``times_ns[i]``: a transform of each of ``frames``
    from row ``i`` of its ``poses`` array ((n, 7): x, y, z (m), qw, qx, qy, qz), the same objects as
    :func:`frame_transform` builds, formatted from one template per frame (the 3D view logs thousands)."""
    quoted = [json.dumps(f).replace("%", "%%") for f in frames]
    templates = [
        '{"timestamp":{"sec":%d,"nsec":%d},"parent_frame_id":' + json.dumps(parent).replace("%", "%%")
        + ',"child_frame_id":' + name + ',"translation":{"x":%r,"y":%r,"z":%r},'
        '"rotation":{"x":%r,"y":%r,"z":%r,"w":%r}}'
        for name in quoted
    ]  # fmt: skip
    rows = [np.asarray(p, dtype=float).tolist() for p in poses]  # Python floats: repr is JSON's number text
    out = []
    for i, t_ns in enumerate(times_ns):
        sec, nsec = divmod(int(t_ns), 1_000_000_000)
        parts = []
        for template, row in zip(templates, rows, strict=True):
            x, y, z, qw, qx, qy, qz = row[i]
            parts.append(template % (sec, nsec, x, y, z, qx, qy, qz, qw))
        out.append(('{"transforms":[' + ",".join(parts) + "]}").encode())
    return out


def cube(pos: Sequence[float], q_wxyz: Sequence[float], size: Sequence[float], rgba: Sequence[float]) -> dict:
    """A ``CubePrimitive``; ``size`` is the full edge length along each axis (m)."""
    return {"pose": pose(pos, q_wxyz), "size": vector3(size), "color": color(rgba)}


def sphere(pos: Sequence[float], q_wxyz: Sequence[float], size: Sequence[float], rgba: Sequence[float]) -> dict:
    """A ``SpherePrimitive``; ``size`` is the diameter along each axis (m)."""
    return {"pose": pose(pos, q_wxyz), "size": vector3(size), "color": color(rgba)}


def cylinder(
    pos: Sequence[float], q_wxyz: Sequence[float], radius: float, length: float, rgba: Sequence[float]
) -> dict:
    """A straight ``CylinderPrimitive`` of ``radius`` and full ``length`` (m) along its local z axis."""
    size = (2 * radius, 2 * radius, length)
    return {
        "pose": pose(pos, q_wxyz),
        "size": vector3(size),
        "bottom_scale": 1.0,
        "top_scale": 1.0,
        "color": color(rgba),
    }


def geom_primitives(model: mujoco.MjModel, geom: int) -> dict[str, list[dict]]:
    """Foxglove primitives drawing MuJoCo geom ``geom`` in its body's frame, keyed by primitive kind.

    MuJoCo sizes are half-sizes: box half-extents; sphere radius; ellipsoid radii; cylinder and capsule radius
    and half-length along the geom z axis. A capsule becomes a cylinder plus two end spheres; a mesh its
    bounding box; planes, height fields and SDFs are not drawn (empty dict).
    """
    pos, quat, size = model.geom_pos[geom], model.geom_quat[geom], model.geom_size[geom]
    mat = model.geom_matid[geom]
    rgba = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[geom]
    kind = mujoco.mjtGeom(model.geom_type[geom])
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return {"cubes": [cube(pos, quat, 2 * size, rgba)]}
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return {"spheres": [sphere(pos, quat, [2 * size[0]] * 3, rgba)]}
    if kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        return {"spheres": [sphere(pos, quat, 2 * size, rgba)]}
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return {"cylinders": [cylinder(pos, quat, size[0], 2 * size[1], rgba)]}
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ends = []
        for sign in (1.0, -1.0):
            offset = np.zeros(3)
            mujoco.mju_rotVecQuat(offset, np.array([0.0, 0.0, sign * size[1]]), quat)
            ends.append(sphere(pos + offset, quat, [2 * size[0]] * 3, rgba))
        return {"cylinders": [cylinder(pos, quat, size[0], 2 * size[1], rgba)], "spheres": ends}
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        centre = np.zeros(3)
        mujoco.mju_rotVecQuat(centre, model.geom_aabb[geom, :3].copy(), quat)
        return {"cubes": [cube(pos + centre, quat, 2 * model.geom_aabb[geom, 3:], rgba)]}
    return {}


def body_geoms(model: mujoco.MjModel, body: int) -> list[int]:
    """Geoms drawn for ``body``: those in the visible groups 0-2, or all of its geoms if it has none there."""
    own = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body]
    visible = [g for g in own if model.geom_group[g] in VISIBLE_GROUPS]
    return visible or own


def scene_entity(
    t_ns: int, frame_id: str, entity_id: str, primitives: dict[str, list[dict]], metadata: dict[str, str]
) -> dict:
    """A frame-locked, permanent ``SceneEntity`` of ``primitives`` (keyed like :func:`geom_primitives`)."""
    entity = {
        "timestamp": stamp(t_ns),
        "frame_id": frame_id,
        "id": entity_id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": True,
        "metadata": [{"key": k, "value": v} for k, v in metadata.items()],
    }
    for kind in PRIMITIVES:
        entity[kind] = list(primitives.get(kind, []))
    return entity


def body_entity(
    model: mujoco.MjModel,
    body: int,
    t_ns: int,
    frame_id: str,
    metadata: dict[str, str],
    rgba: Sequence[float] | None = None,
) -> dict:
    """The ``SceneEntity`` drawing every geom of MuJoCo body ``body`` in frame ``frame_id`` (its id too), in the
    MJCF's colours or all in ``rgba``."""
    primitives: dict[str, list[dict]] = {}
    for geom in body_geoms(model, body):
        for kind, items in geom_primitives(model, geom).items():
            primitives.setdefault(kind, []).extend(items)
    if rgba is not None:
        for items in primitives.values():
            for item in items:
                item["color"] = color(rgba)
    return scene_entity(t_ns, frame_id, frame_id, primitives, metadata)


def text(pos: Sequence[float], words: str, rgba: Sequence[float], font_size: float = 14.0) -> dict:
    """A billboard ``TextPrimitive`` at ``pos`` (m), ``font_size`` in screen pixels (scale-invariant)."""
    return {
        "pose": pose(pos, (1.0, 0.0, 0.0, 0.0)),
        "billboard": True,
        "font_size": float(font_size),
        "scale_invariant": True,
        "color": color(rgba),
        "text": words,
    }


def label_entity(t_ns: int, frame_id: str, entity_id: str, words: str, height: float, rgba: Sequence[float]) -> dict:
    """A text label ``height`` m above the origin of ``frame_id``, following that frame."""
    return scene_entity(t_ns, frame_id, entity_id, {"texts": [text((0.0, 0.0, height), words, rgba)]}, {})


def terrain_primitives(world: mujoco.MjModel | None, offset: Sequence[float] = (0.0, 0.0, 0.0)) -> dict:
    """The ground and bumps: every geom of the world body of ``world`` (a plane as a :data:`GROUND_SIZE` square
    whose top is the plane), shifted by ``offset`` (m); without a model, flat ground at z = 0."""
    shift = np.asarray(offset, dtype=float)
    ground = lambda pos, quat: cube(  # noqa: E731 - the thin cube under a plane at pos
        pos + shift - np.array([0.0, 0.0, GROUND_THICKNESS / 2]),
        quat,
        (GROUND_SIZE, GROUND_SIZE, GROUND_THICKNESS),
        GROUND_RGBA,
    )
    if world is None:
        return {"cubes": [ground(np.zeros(3), (1.0, 0.0, 0.0, 0.0))]}
    out: dict[str, list[dict]] = {}
    for geom in range(world.ngeom):
        if world.geom_bodyid[geom] != 0:
            continue
        if world.geom_type[geom] == mujoco.mjtGeom.mjGEOM_PLANE:
            out.setdefault("cubes", []).append(ground(world.geom_pos[geom], world.geom_quat[geom]))
            continue
        for kind, items in geom_primitives(world, geom).items():
            for item in items:
                p = item["pose"]["position"]
                p.update(vector3(np.array([p["x"], p["y"], p["z"]]) + shift))
                item["color"] = color(TERRAIN_RGBA)
            out.setdefault(kind, []).extend(items)
    return out


def scene_update(entities: list[dict]) -> dict:
    """A ``SceneUpdate`` adding or replacing ``entities`` and deleting nothing."""
    return {"deletions": [], "entities": entities}
