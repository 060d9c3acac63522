"""Foxglove ``FrameTransforms`` and ``SceneUpdate`` messages (JSON encoding) built from MuJoCo data.

The schemas follow the JSON schemas Foxglove publishes (``foxglove-sdk/schemas/jsonschema``) for every field
bondbench writes; primitive kinds bondbench never writes (arrows, lines, triangles, texts, models) are typed
as arrays of objects. Quaternions are ``x, y, z, w`` here and ``w, x, y, z`` in MuJoCo; lengths in metres.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

FRAME_TRANSFORMS = "foxglove.FrameTransforms"
SCENE_UPDATE = "foxglove.SceneUpdate"

# MuJoCo's viewer shows geom groups 0-2 by default; Menagerie puts visual geoms in group 2, collision in 3.
VISIBLE_GROUPS = (0, 1, 2)


def _object(title: str, description: str, properties: dict, required: Sequence[str] | None = None) -> dict:
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": list(properties) if required is None else list(required),
    }


def _time(description: str) -> dict:
    return {
        "type": "object",
        "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
        "description": description,
    }


def _duration(description: str) -> dict:
    return {
        "type": "object",
        "title": "duration",
        "properties": {
            "sec": {"type": "integer"},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
        "description": description,
    }


def _vector3(description: str) -> dict:
    props = {k: {"type": "number", "description": f"{k} coordinate length"} for k in "xyz"}
    return _object("foxglove.Vector3", description, props)


def _quaternion(description: str) -> dict:
    props = {k: {"type": "number", "description": f"{k} value"} for k in "xyzw"}
    return _object("foxglove.Quaternion", description, props)


def _pose(description: str) -> dict:
    props = {
        "position": _vector3("Point denoting position in 3D space"),
        "orientation": _quaternion("Quaternion denoting orientation in 3D space"),
    }
    return _object("foxglove.Pose", description, props)


def _color(description: str) -> dict:
    names = {"r": "Red", "g": "Green", "b": "Blue", "a": "Alpha"}
    props = {k: {"type": "number", "description": f"{v} value between 0 and 1"} for k, v in names.items()}
    return _object("foxglove.Color", description, props)


def _primitive(title: str, description: str, what: str, size: str, extra: dict | None = None) -> dict:
    props = {"pose": _pose(f"Position of the center of the {what} and orientation of the {what}")}
    props["size"] = _vector3(size)
    props.update(extra or {})
    props["color"] = _color(f"Color of the {what}")
    return {"type": "array", "items": _object(title, description, props)}


def _untyped(description: str) -> dict:
    return {"type": "array", "items": {"type": "object"}, "description": description}


FRAME_TRANSFORMS_SCHEMA: dict = _object(
    FRAME_TRANSFORMS,
    "An array of FrameTransform messages",
    {
        "transforms": {
            "type": "array",
            "items": _object(
                "foxglove.FrameTransform",
                "A transform between two reference frames in 3D space",
                {
                    "timestamp": _time("Timestamp of transform"),
                    "parent_frame_id": {"type": "string", "description": "Name of the parent frame"},
                    "child_frame_id": {"type": "string", "description": "Name of the child frame"},
                    "translation": _vector3("Translation component of the transform"),
                    "rotation": _quaternion("Rotation component of the transform"),
                },
            ),
            "description": "Array of transforms",
        }
    },
)

_ENTITY = _object(
    "foxglove.SceneEntity",
    "A visual element in a 3D scene. An entity may be composed of multiple primitives which all share the "
    "same frame of reference.",
    {
        "timestamp": _time("Timestamp of the entity"),
        "frame_id": {"type": "string", "description": "Frame of reference"},
        "id": {"type": "string", "description": "Identifier for the entity"},
        "lifetime": _duration("Length of time after which the entity is removed; zero keeps it"),
        "frame_locked": {"type": "boolean", "description": "Whether the entity follows the frame `frame_id`"},
        "metadata": {
            "type": "array",
            "items": _object(
                "foxglove.KeyValuePair",
                "A key with its associated value",
                {"key": {"type": "string"}, "value": {"type": "string"}},
            ),
        },
        "arrows": _untyped("Arrow primitives"),
        "cubes": _primitive(
            "foxglove.CubePrimitive",
            "A primitive representing a cube or rectangular prism",
            "cube",
            "Size of the cube along each axis",
        ),
        "spheres": _primitive(
            "foxglove.SpherePrimitive",
            "A primitive representing a sphere or ellipsoid",
            "sphere",
            "Size (diameter) of the sphere along each axis",
        ),
        "cylinders": _primitive(
            "foxglove.CylinderPrimitive",
            "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
            "cylinder",
            "Size of the cylinder's bounding box",
            {
                "bottom_scale": {"type": "number", "description": "0-1, ratio of the bottom face diameter"},
                "top_scale": {"type": "number", "description": "0-1, ratio of the top face diameter"},
            },
        ),
        "lines": _untyped("Line primitives"),
        "triangles": _untyped("Triangle list primitives"),
        "texts": _untyped("Text primitives"),
        "models": _untyped("Model primitives"),
    },
)

SCENE_UPDATE_SCHEMA: dict = _object(
    SCENE_UPDATE,
    "An update to the entities displayed in a 3D scene",
    {
        "deletions": {
            "type": "array",
            "items": _object(
                "foxglove.SceneEntityDeletion",
                "Command to remove previously published entities",
                {
                    "timestamp": _time("Only matching entities earlier than this timestamp are deleted"),
                    "type": {"oneOf": [{"title": "MATCHING_ID", "const": 0}, {"title": "ALL", "const": 1}]},
                    "id": {"type": "string", "description": "Identifier which must match if `type` is 0"},
                },
            ),
            "description": "Scene entities to delete",
        },
        "entities": {"type": "array", "items": _ENTITY, "description": "Scene entities to add or replace"},
    },
)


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
    for kind in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"):
        entity[kind] = list(primitives.get(kind, []))
    return entity


def body_entity(model: mujoco.MjModel, body: int, t_ns: int, frame_id: str, metadata: dict[str, str]) -> dict:
    """The ``SceneEntity`` drawing every geom of MuJoCo body ``body`` in frame ``frame_id`` (its id too)."""
    primitives: dict[str, list[dict]] = {}
    for geom in body_geoms(model, body):
        for kind, items in geom_primitives(model, geom).items():
            primitives.setdefault(kind, []).extend(items)
    return scene_entity(t_ns, frame_id, frame_id, primitives, metadata)


def scene_update(entities: list[dict]) -> dict:
    """A ``SceneUpdate`` adding or replacing ``entities`` and deleting nothing."""
    return {"deletions": [], "entities": entities}
