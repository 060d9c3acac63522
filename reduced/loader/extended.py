"""The ``extended`` reduced loader: seed 000's bond graph with what the loader scenarios excite and seed 000 leaves out.

Against the ``paper`` variant (:mod:`.graph`, seed 000 as published) it adds, every number from the same MJCF:

* **pose-dependent mass properties**: mass, centre of mass and roll/pitch inertia of the whole machine follow the
  articulation, the linkage pose and the held payload (rear group fixed in the rear frame; front frame, front
  wheels, implement and payload turned about the articulation hinge; the implement's and payload's centres from
  the planar linkage). The chassis junctions carry the velocities of that moving centre of mass; each I sits
  behind an MTF of modulus sqrt(I0 / I(t)), so the effective inertia is I(t) with constant I elements.
* **articulation about the hinge**: chassis axes are the rear frame's; the front wheel anchors turn by alpha
  about the articulation pin (not each half by alpha/2 about the centre of mass), and the lever arms are taken
  from the moving centre of mass (MTFs modulated by the inputs ``lever_x_<w>``, ``lever_y_<w>``). The oscillating
  axle's line is the rear frame's x axis.
* **surge**: a fore-aft degree of freedom of the chassis, restrained at ground level (a point the centre of
  mass's height below it) by the machine's fore-aft compliance: the drive line's damping at the contacts
  (``drive_damping``) in series with the tyres' longitudinal spring-damper where the MJCF has one (joints
  ``tyre_long_<w>``, see :func:`longitudinal_joints`). The machine's path acceleration enters as a d'Alembert
  force on the surge, so its pitch moment arises at the ground, where the tyres react it.
* **the drive line's lag on the path**: the path's speed follows the commanded one through M dv/dt = c (v_cmd - v)
  (c the drive damping above, M the machine's mass), and the surge restraint takes the velocity relative to the
  commanded motion, so the drive's force still acts at the ground (:meth:`ExtendedLoader._travel_speed`).
* **the rear frame's pose from the wheel centres' heights**: heave, roll, pitch and the axle's roll follow from
  the four hub heights through the articulation hinge and the axle pivot, as the full model's joints make them
  (:meth:`ExtendedLoader._hub_pose`), not from the integrals of the chassis rates (no pose once the levers move).
* the centre of mass moving in the frame as the implement moves: its rate (smooth part) enters every tyre's and
  the surge restraint's relative velocity, the implement's and payload's accelerations relative to the frame
  enter as d'Alembert moments about the centre of mass.

Neglected: products of inertia, the velocity jump the MTF-scaled inertias give at the payload's release (the
machine is nearly at rest there), lateral tyre compliance and lateral tyre forces (no lateral degree of freedom),
the flank's fore-aft force on a bump (the path does not slow there), the wheels' spin inertia in the drive lag
(about 2 % of the mass).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numba import njit

from bondbench.mjcf import model_path
from bondbench.mjcf.files import compile_file
from bondbench.mjcf.names import WHEELS

from ..bondgraph import BondGraph
from ..vehicle import tyre
from .graph import AXLE_DAMPING, AXLE_LAW
from .linkage import POSE
from .loads import gradient
from .model import RIGID_CONTACT, ReducedLoader
from .operator import Kinematics
from .params import LoaderParams, _inertia_about, _Parts, _subtree
from .steering import path, road

LONG_JOINT = "tyre_long_{wheel}"  # the full model's longitudinal tyre joints (slide, stiffness/damping)
AXES = ("v", "u", "wx", "wy")  # chassis junctions: heave, surge, roll, pitch
POINTS = ("implement", "payload")


def longitudinal_joints(m: mujoco.MjModel) -> dict[str, tuple[float, float]]:
    """Per wheel: (stiffness N/m, damping N s/m) of its longitudinal tyre joint ``tyre_long_<w>``; empty when the
    MJCF has none (then the drive line alone restrains the surge). The one place that names these joints."""
    out = {}
    for w in WHEELS:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, LONG_JOINT.format(wheel=w))
        if j >= 0:
            out[w] = (float(m.jnt_stiffness[j]), float(m.dof_damping[m.jnt_dofadr[j]]))
    return out


def drive_damping(m: mujoco.MjModel) -> float:
    """Fore-aft damping (N s/m) at the contacts of the velocity-servo drives: a drive of gain kv on a fixed
    tendon sum_j a_j q_j of wheel spins resists a common hub velocity v (each wheel rolling at v/R_j) with
    kv (sum_j a_j / R_j)^2, R_j the wheel's tyre sphere radius. Summed over the drives."""
    total = 0.0
    for i in range(m.nu):
        if m.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_TENDON or not m.actuator_biasprm[i][2] < 0:
            continue
        t = m.actuator_trnid[i][0]
        a, n = m.tendon_adr[t], m.tendon_num[t]
        lever = 0.0
        for k in range(a, a + n):
            body = m.jnt_bodyid[m.wrap_objid[k]]
            sphere = mujoco.mjtGeom.mjGEOM_SPHERE
            spheres = [g for g in range(m.ngeom) if m.geom_bodyid[g] == body and m.geom_type[g] == sphere
                       and m.geom_contype[g]]  # fmt: skip
            lever += m.wrap_prm[k] / float(m.geom_size[spheres[0]][0]) if spheres else 0.0
        total += -m.actuator_biasprm[i][2] * m.actuator_gear[i][0] ** 2 * lever**2
    return total


@dataclass(frozen=True)
class Group:
    """A rigid group of bodies at qpos0: mass (kg), centre of mass from the machine's (m, rear-frame axes) and
    inertia about its own centre of mass (kg m^2, 3x3)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class MassModel:
    """What the extended variant reads beyond :class:`LoaderParams`: the rear and front fixed groups, the
    implement's and payload's own inertias, the articulation pin (x, y from the centre of mass), the surge
    restraint and the tyre's fore-aft spring (None: not in the MJCF)."""

    rear: Group
    front: Group
    implement_inertia: np.ndarray
    payload_inertia: np.ndarray
    pin: tuple[float, float]
    drive_damping: float
    long_stiffness: float | None
    long_damping: float
    rear_frame_com: tuple[float, float, float]  # the rear frame body's centre of mass from its origin (m)

    @classmethod
    def from_mjcf(cls, path: str | Path | None = None) -> MassModel:
        """Compile ``path`` (default: the built-in scene) and read the groups at qpos0."""
        path = Path(path) if path is not None else model_path("loader", "scene.xml")
        m = compile_file(path)
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        parts = _Parts.of(m)
        com = m.body_mass[parts.everything] @ d.xipos[parts.everything] / m.body_mass[parts.everything].sum()
        front_all = set(_subtree(m, m.body("front_frame").id))
        moving = set(parts.boom) | set(parts.bucket) | {parts.payload}
        rear = [b for b in parts.everything if b not in front_all and b not in moving]
        front = [b for b in front_all if b not in moving]

        def group(bodies: list[int]) -> Group:
            mass = float(m.body_mass[bodies].sum())
            centre = m.body_mass[bodies] @ d.xipos[bodies] / mass
            return Group(mass, centre - com, _inertia_about(m, d, bodies, centre))

        implement = group(parts.boom + parts.bucket)
        joints = longitudinal_joints(m)
        pin = d.site("artic_pin").xpos - com
        return cls(
            rear=group(rear),
            front=group(front),
            implement_inertia=implement.inertia,
            payload_inertia=group([parts.payload]).inertia,
            pin=(float(pin[0]), float(pin[1])),
            drive_damping=drive_damping(m),
            long_stiffness=sum(k for k, _ in joints.values()) if joints else None,
            long_damping=sum(c for _, c in joints.values()),
            rear_frame_com=tuple(float(v) for v in d.xipos[m.body("rear_frame").id] - d.xpos[m.body("rear_frame").id]),
        )


def build_extended_graph(p: LoaderParams, mm: MassModel, home: dict[str, float]) -> BondGraph:
    """The extended variant's bond graph; ``home`` gives the mass properties at the home pose (the constant
    I elements: ``mass``, ``jx``, ``jy``)."""
    g = BondGraph("reduced loader (extended)")
    inertias = {"v": home["mass"], "u": home["mass"], "wx": home["jx"], "wy": home["jy"]}
    scale = {"v": "scale_mass", "u": "scale_mass", "wx": "scale_jx", "wy": "scale_jy"}
    for axis in AXES:
        g.one(f"chassis.{axis}")
        g.one(f"core.{axis}")
        g.bond(f"core.{axis}", g.i(f"chassis.I_{axis}", inertias[axis]))
        mtf = g.mtf(f"chassis.scale_{axis}", "k", signals={"k": scale[axis]})
        g.bond(f"core.{axis}", mtf)
        g.bond(mtf, f"chassis.{axis}")
    g.sensor("chassis.heave", "chassis.v")
    g.sensor("chassis.surge", "chassis.u")
    g.sensor("chassis.roll", "chassis.wx")
    g.sensor("chassis.pitch", "chassis.wy")
    g.bond("chassis.v", g.se("weight", "weight"))
    g.bond(g.se("surge_force", "surge_force"), "chassis.u")
    for axis, moment in (("wx", "roll_moment"), ("wy", "pitch_moment")):
        g.bond(g.se(moment, moment), f"chassis.{axis}")

    a = p.axle
    g.one("axle.w")
    g.bond("axle.w", g.i("axle.J", a.inertia))
    g.bond("axle.w", g.zero("axle.rel0"))
    g.bond("chassis.wx", g.tf("axle.from_wx", -1.0))
    g.bond("axle.from_wx", "axle.rel0")
    g.bond("axle.rel0", g.one("axle.rel"))
    g.bond("axle.rel", g.c("axle.k", law=AXLE_LAW, params={"k": a.stiffness, "kl": a.limit_stiffness, "lim": a.limit}))
    g.sensor("axle.angle", "axle.rel")
    damping = {"c": a.damping, "cl": a.limit_damping, "lim": a.limit}
    g.bond("axle.rel", g.r("axle.c", law=AXLE_DAMPING, params=damping, signals={"th": "axle.angle"}))

    for w in WHEELS:
        add = g.zero(f"sum_{w}")
        g.bond("chassis.v", add)
        for axis, modulus in (("wx", "y"), ("wy", "-x")):
            lever = g.mtf(f"lever_{axis}_{w}", modulus, signals={"x": f"lever_x_{w}", "y": f"lever_y_{w}"})
            g.bond(f"chassis.{axis}", lever)
            g.bond(lever, add)
        if w[0] == "r":
            side = g.tf(f"axle.arm_{w}", a.half_track if w[1] == "l" else -a.half_track)
            g.bond("axle.rel", side)
            g.bond(side, add)
        g.bond(add, g.one(f"p_{w}"))
        g.add(f"tyre_{w}", tyre(p.tyre_stiffness, p.tyre_damping, road_rate=f"road_rate_{w}"))
        g.bond(f"tyre_{w}.hub", f"p_{w}")

    # surge restraint at ground level: the ground point's fore-aft velocity u - h wy, less the frame's own
    # drift from the centre of mass (Sf ``frame_drift``), into the drive damper (and the tyres' spring in series)
    ground = g.zero("surge.ground")
    g.bond("chassis.u", ground)
    lever = g.mtf("surge.lever", "-h", signals={"h": "com_height"})
    g.bond("chassis.wy", lever)
    g.bond(lever, ground)
    g.bond(g.sf("frame_drift", "frame_drift"), ground)
    g.bond(ground, g.one("surge.rel"))
    series = g.zero("surge.series")
    g.bond("surge.rel", series)
    g.bond(series, g.one("surge.drive"))
    g.bond("surge.drive", g.r("surge.drive_c", mm.drive_damping))
    if mm.long_stiffness is not None:
        g.bond(series, g.one("surge.tyre"))
        g.bond("surge.tyre", g.c("surge.tyre_k", mm.long_stiffness))
        if mm.long_damping:
            g.bond("surge.tyre", g.r("surge.tyre_c", mm.long_damping))
    g.output("surge.force", "surge.series", "effort")
    return g


def _tilt(roll: np.ndarray, pitch: np.ndarray, point: tuple[float, float, float]) -> np.ndarray:
    """Height (m) of a frame ``point`` (x, y, z from the frame's origin) above the origin once the frame is
    Ry(pitch) Rx(roll)."""
    x, y, z = point
    return -np.sin(pitch) * x + np.cos(pitch) * (np.sin(roll) * y + np.cos(roll) * z)


@njit(cache=True)
def _lag(u: np.ndarray, tau: np.ndarray, h: float, v0: float) -> np.ndarray:  # pragma: no cover - compiled
    """First-order lag tau dv/dt = u - v from v = ``v0`` (NaN: u[0]), trapezoidal on a grid of step ``h`` s."""
    v = np.empty_like(u)
    v[0] = u[0] if math.isnan(v0) else v0
    for k in range(1, len(u)):
        a = 0.5 * h / tau[k]
        v[k] = (v[k - 1] * (1.0 - a) + a * (u[k - 1] + u[k])) / (1.0 + a)
    return v


def _rot_z(angle: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) about z by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((len(angle), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1], out[:, 2, 2] = c, -s, s, c, 1.0
    return out


class ExtendedLoader(ReducedLoader):
    """The ``extended`` variant: pose-dependent mass properties, articulation about the hinge, a surge
    restrained at ground level (see the module's docstring). Same inputs and signals as seed 000's."""

    VARIANT = "extended"
    REAR_TURN = 0.0  # chassis axes are the rear frame's

    def __init__(self, params: LoaderParams, bumps=(), mass_model: MassModel | None = None) -> None:
        self.mass_model = mass_model or MassModel.from_mjcf(params.path)
        zero = np.zeros(1)
        self._home = {k: float(v[0]) for k, v in self._mass_properties(params, zero, *self._rest(params)).items()
                      if k in ("mass", "jx", "jy")}  # fmt: skip
        origin = np.array(params.rear_frame_origin)  # the axle pivot, the rear frame's origin (m, world, qpos0)
        com = np.array(params.com)
        geometry = {w: (ax + com[0] - origin[0], ay + com[1] - origin[1], params.wheel_z[w] - origin[2])
                    for w, (ax, ay) in params.anchors.items()}  # fmt: skip
        geometry["pin"] = (self.mass_model.pin[0] + com[0] - origin[0], self.mass_model.pin[1] + com[1] - origin[1])
        self._hub_geometry = geometry
        super().__init__(params, bumps)
        self._hub_rest = tuple(float(v[0]) for v in self._hub_pose(np.zeros(1), dict.fromkeys(WHEELS, 0.0)))

    @classmethod
    def from_mjcf(cls, path=None, bumps=()) -> ExtendedLoader:
        params = LoaderParams.from_mjcf(path)
        return cls(params, bumps, MassModel.from_mjcf(params.path))

    def _graph(self):
        return build_extended_graph(self.params, self.mass_model, self._home)

    @staticmethod
    def _rest(p: LoaderParams) -> tuple[np.ndarray, np.ndarray]:
        """The home pose's linkage rows (POSE then RATES) and the payload held, one sample."""
        lk = p.linkage
        link = lk.solve_with_rates(np.array([lk.lift_length0]), np.array([lk.tilt_length0]), 1e-4)
        return link, np.ones(1, bool)

    def _mass_properties(self, p: LoaderParams, artic: np.ndarray, link: np.ndarray, held: np.ndarray) -> dict:
        """On the grid: total ``mass`` (kg), centre of mass ``com`` (n, 3; m from the home centre of mass,
        rear-frame axes), ``jx`` (about the centre of mass, less the axle's) and ``jy`` (kg m^2), the points
        ``implement`` and ``payload`` (n, 3) and the payload's mass held (kg)."""
        mm, n = self.mass_model, len(artic)
        rot = _rot_z(artic)
        pin = np.array([mm.pin[0], mm.pin[1], 0.0])
        front = np.array(p.front_origin)

        def turned(local: np.ndarray) -> np.ndarray:  # front-frame point (from the home CoM at alpha = 0)
            return pin + np.einsum("nij,nj->ni", rot, local - pin)

        ix, iz = link[POSE.index("implement_x")], link[POSE.index("implement_z")]
        lx, lz = link[POSE.index("load_x")], link[POSE.index("load_z")]
        implement = turned(np.column_stack([front[0] + ix, np.full(n, front[1]), front[2] + iz]))
        payload = turned(np.column_stack([front[0] + lx, np.full(n, front[1]), front[2] + lz]))
        front_com = turned(np.broadcast_to(mm.front.com, (n, 3)))
        m_i = p.linkage.boom_mass + p.linkage.bucket_mass
        m_p = p.payload_mass * held.astype(float)
        masses = [np.full(n, mm.rear.mass), np.full(n, mm.front.mass), np.full(n, m_i), m_p]
        points = [np.broadcast_to(mm.rear.com, (n, 3)), front_com, implement, payload]
        # roll and pitch inertia of each part about its own centre: (R I R^T)_xx and _yy
        rear = mm.rear.inertia
        own = [(np.full(n, rear[0, 0]), np.full(n, rear[1, 1]))] + [
            (
                np.einsum("ni,ij,nj->n", rot[:, 0], inertia, rot[:, 0]),
                np.einsum("ni,ij,nj->n", rot[:, 1], inertia, rot[:, 1]),
            )
            for inertia in (mm.front.inertia, mm.implement_inertia, mm.payload_inertia)
        ]
        mass = sum(masses)
        com = sum(mk[:, None] * r for mk, r in zip(masses, points, strict=True)) / mass[:, None]
        jx, jy = np.zeros(n), np.zeros(n)
        present = [1.0, 1.0, 1.0, held.astype(float)]  # the payload's own inertia only while it is held
        for mk, r, (ixx, iyy), on in zip(masses, points, own, present, strict=True):
            d = r - com
            jx += ixx * on + mk * (d[:, 1] ** 2 + d[:, 2] ** 2)
            jy += iyy * on + mk * (d[:, 0] ** 2 + d[:, 2] ** 2)
        jx -= p.axle.inertia
        return {"mass": mass, "com": com, "jx": jx, "jy": jy, "implement": implement, "payload": payload, "m_p": m_p}

    def _home_inputs(self) -> dict[str, float]:
        lk = self.params.linkage
        zero = np.zeros(1)
        cmd = Kinematics(zero, np.array([lk.lift_length0]), np.array([lk.tilt_length0]), np.ones(1, bool))
        link, _, _ = self._linkage(cmd.lift_length, cmd.tilt_length, cmd.held)
        grid: dict = {}
        values = self._extended_inputs(cmd, link, zero, zero, {w: zero for w in WHEELS}, 1.0, grid)
        self._com_home = grid["com"][0].copy()  # the centre of mass at equilibrium, payload held as loaded
        return {k: float(v[0]) for k, v in values.items()}

    def _travel_speed(self, commanded: np.ndarray, cmd: Kinematics, h: float, grid: dict) -> np.ndarray:
        """The path's speed (m/s) as the velocity-servo drives give it: the machine's mass M (payload while held)
        follows the ``commanded`` speed through the drive line's damping c at the contacts (:func:`drive_damping`),
        M dv/dt = c (v_cmd - v), a lag of M / c (0.35 s loaded in the built-in MJCF; the wheels' spin inertia,
        about 2 % of M, neglected). The surge restraint then takes the velocity relative to the commanded one
        (``frame_drift``), so the drive's force still acts at the ground and the surge carries what the lag leaves."""
        grid["commanded_speed"] = commanded
        c = self.mass_model.drive_damping
        if not c > 0:
            return commanded
        tau = np.broadcast_to((self._home["mass"] - self.params.payload_mass * (~cmd.held)) / c, commanded.shape).copy()
        commanded = np.ascontiguousarray(commanded, float)
        # a step interface's stretch starts where the last one's values were: the speed (each pass's, on bumps),
        # and each pass's path and road (grid["passes"] keeps them)
        start = grid.get("start") or {}
        passes = start.get("passes") or ({}, {})
        speed = _lag(commanded, tau, h, start.get("first_speed", start.get("speed", math.nan)))
        if len(self.profiles.x):  # on bumps: the flanks' fore-aft force slows the path (two fixed-point passes)
            grid["first_speed"], grid["passes"] = speed, []
            for before in passes:
                track = path(self.params, speed, cmd.artic, h, before.get("path"))
                flank, height = self._flank_force(track, speed, h, before.get("road"))
                if "flank" in before:  # its first sample's slope is one-sided here, central in the last stretch
                    flank[0] = before["flank"]
                speed = _lag(commanded + flank / c, tau, h, before.get("speed", math.nan))
                grid["flank"] = flank
                grid["passes"].append({"track": track, "height": height, "speed": speed, "flank": flank})
        return speed

    def _flank_force(self, track, speed: np.ndarray, h: float, before: dict | None = None) -> tuple[np.ndarray, dict]:
        """Fore-aft force (N, forward +) of the bump flanks on the machine along ``track``: each tyre's static load
        times the slope of its effective road along the travel, against the travel (the horizontal part of the
        resting sphere's normal force); with the effective roads (m) it takes. ``before``: the roads one sample
        before (see :func:`.steering.road`)."""
        height, rate = road(self.profiles, track, h, self.params.tyre_radius, RIGID_CONTACT, before)
        moving = np.abs(speed) > 0.05
        per_speed = np.divide(1.0, speed, out=np.zeros_like(speed), where=moving)
        static = self.static()
        return -sum(static[f"tyre_load_{w}"] * rate[w] * per_speed for w in WHEELS), height

    def _grid_inputs(self, cmd, link, track, speed, rate, h, grid) -> dict[str, np.ndarray]:
        return self._extended_inputs(cmd, link, track.yaw, speed, rate, h, grid)

    def _extended_inputs(self, cmd, link, yaw, speed, rate, h, grid) -> dict[str, np.ndarray]:
        """The extended graph's inputs on the grid (step ``h`` s); keeps the smooth centre-of-mass path in
        ``grid["com"]``."""
        p, home = self.params, self._home
        props = self._mass_properties(p, cmd.artic, link, cmd.held)
        mass, com = props["mass"], props["com"]
        # the smooth path of the centre of mass in the frame: the payload's release moves it at once, but moves
        # nothing physically, so its jump is taken out of every rate and every position shift
        smooth = com.copy()
        if np.any(~cmd.held):
            jump = (grid.get("start") or {}).get("release_jump")  # a step interface's stretch after the release
            if jump is None:
                held_props = self._mass_properties(p, cmd.artic, link, np.ones(len(cmd.held), bool))
                jump = (held_props["com"] - com)[np.argmax(~cmd.held)]
            grid["release_jump"] = jump
            smooth = np.where(cmd.held[:, None], com, com + jump)
        grid["com"], grid["jump"] = smooth, com - smooth
        drift = np.empty_like(smooth)
        for k in range(3):
            gradient(np.ascontiguousarray(smooth[:, k]), h, drift[:, k])
        out = {"scale_mass": np.sqrt(home["mass"] / mass), "scale_jx": np.sqrt(home["jx"] / props["jx"]),
               "scale_jy": np.sqrt(home["jy"] / props["jy"]), "weight": mass * p.gravity,
               "com_height": p.com[2] + com[:, 2],
               "frame_drift": -drift[:, 0] + speed - grid.get("commanded_speed", speed)}  # fmt: skip
        rot = _rot_z(cmd.artic)
        pin = np.array([*self.mass_model.pin, 0.0])
        for w, (ax, ay) in p.anchors.items():
            point = np.array([ax, ay, 0.0])
            if w[0] == "f":
                point = pin + np.einsum("nij,j->ni", rot, point - pin)
            else:
                point = np.broadcast_to(point, com.shape)
            out[f"lever_x_{w}"], out[f"lever_y_{w}"] = point[:, 0] - com[:, 0], point[:, 1] - com[:, 1]
            out[f"road_rate_{w}"] = rate[w] + drift[:, 2]
        # d'Alembert: the path's acceleration (fore-aft on the surge, lateral as a roll moment at the centre of
        # mass's height), the implement's and payload's accelerations in the frame as moments about the CoM
        along, turn = np.empty(len(speed)), np.empty(len(speed))
        gradient(np.ascontiguousarray(speed, float), h, along)
        gradient(np.ascontiguousarray(yaw, float), h, turn)
        height = out["com_height"]
        flank = grid.get("flank", np.zeros(len(speed)))  # at the contacts, at ground level: h below the CoM
        out["surge_force"] = -mass * along + flank
        roll = mass * speed * turn * height
        pitch = np.zeros(len(speed))
        accel = self._implement_accelerations(cmd, link, h)
        c, s = np.cos(cmd.artic), np.sin(cmd.artic)
        for name, mk in (("implement", p.linkage.boom_mass + p.linkage.bucket_mass), ("payload", props["m_p"])):
            ax, az = accel[name]
            d = props[name] - com
            fx, fy, fz = -mk * c * ax, -mk * s * ax, -mk * az
            roll = roll + d[:, 1] * fz - d[:, 2] * fy
            pitch = pitch + d[:, 2] * fx - d[:, 0] * fz
        out["roll_moment"], out["pitch_moment"] = roll, pitch - height * flank
        return out

    def _implement_accelerations(self, cmd, link, h) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Accelerations (x, z, m/s^2, front frame) of the implement's and payload's points from the cylinder
        accelerations through the linkage's derivatives (velocity-squared terms neglected, as seed 000's loads)."""
        n = len(cmd.artic)
        rate, a_lift, a_tilt = np.empty(n), np.empty(n), np.empty(n)
        gradient(np.ascontiguousarray(cmd.lift_length, float), h, rate)
        gradient(rate.copy(), h, a_lift)
        gradient(np.ascontiguousarray(cmd.tilt_length, float), h, rate)
        gradient(rate.copy(), h, a_tilt)
        base = len(POSE)
        out = {}
        for name, r in (("payload", base), ("implement", base + 2)):
            out[name] = (link[r] * a_lift + link[r + 4] * a_tilt, link[r + 1] * a_lift + link[r + 5] * a_tilt)
        return out

    def _com_shift(self, grid: dict, n: int) -> tuple[np.ndarray, ...]:
        """The smooth centre-of-mass path's shift from equilibrium (x, y, z, m, rear-frame axes) on the grid, then
        the release's jump of the centre of mass (x, y, m) that the smooth path leaves out."""
        com, jump = grid["com"] - self._com_home, grid["jump"]
        return com[:, 0], com[:, 1], com[:, 2], jump[:, 0], jump[:, 1]

    def _rear_frame(self, x: np.ndarray, artic: np.ndarray, point: tuple[float, float], shift: tuple, hubs: dict):
        """The rear frame's pose from the wheel centres' heights ``hubs`` (m from equilibrium), not from the chassis
        states (whose integrals are no pose once the lever arms move: d/dt (y wx) is not y d/dt wx): the vertical
        displacement from equilibrium (m) of its ``point`` ((x, y) from the centre of mass at alpha = 0, at the
        axle pivot's height) and its absolute roll and pitch (rad). See :meth:`_hub_pose`."""
        p, (z0, roll, pitch, _) = self.params, self._hub_pose(artic, hubs)
        local = np.array([point[0] + p.com[0] - p.rear_frame_origin[0], point[1] + p.com[1] - p.rear_frame_origin[1]])
        rise = z0 + _tilt(roll, pitch, (*local, 0.0)) - self._hub_rest[0] - _tilt(*self._hub_rest[1:3], (*local, 0.0))
        return rise, roll, pitch

    def _chassis_signals(self, x: np.ndarray, artic: np.ndarray, shift: tuple, hubs: dict) -> dict[str, np.ndarray]:
        """Rear-frame heave (its centre of mass), roll and pitch, and the axle's roll, from equilibrium, all from
        the wheel centres' heights (:meth:`_hub_pose`)."""
        z0, roll, pitch, axle = self._hub_pose(artic, hubs)
        r0, rest = self._hub_rest, self.mass_model.rear_frame_com
        heave = z0 + _tilt(roll, pitch, rest) - r0[0] - _tilt(r0[1], r0[2], rest)
        return {"heave": heave, "roll": roll - r0[1], "pitch": pitch - r0[2], "axle_roll": axle - r0[3]}

    def _hub_pose(self, artic: np.ndarray, hubs: dict) -> tuple[np.ndarray, ...]:
        """The rear frame's pose from the four wheel centres' heights, as the full model's joints make it: the rear
        frame Ry(pitch) Rx(roll) (yaw aside) stands on the rear axle's pivot (its origin) and, through the vertical
        articulation hinge, on the front axle (the front wheel centres turned by alpha about the pin); the rear
        wheel centres sit on the axle, rolled by the axle angle about the frame's x axis through the pivot. Returns
        the pivot's height (m, above the ground datum), roll, pitch and axle roll (rad), absolute; ``hubs``: each
        wheel centre's height from equilibrium (m), on the ground R - compression at equilibrium. Three fixed-point
        passes (the wheel centres' heights from the pivot, zero in the built-in MJCF, enter through cos terms)."""
        p, g = self.params, self._hub_geometry
        n = len(artic)
        z = {w: p.tyre_radius[w] - self.compression[w] + np.broadcast_to(hubs[w], (n,)) for w in WHEELS}
        c, s = np.cos(artic), np.sin(artic)
        front = {}
        for w in ("fl", "fr"):
            dx, dy = g[w][0] - g["pin"][0], g[w][1] - g["pin"][1]
            front[w] = (g["pin"][0] + c * dx - s * dy, g["pin"][1] + s * dx + c * dy, g[w][2])
        half = 0.5 * (g["rl"][1] - g["rr"][1])
        rear = (0.5 * (g["rl"][0] + g["rr"][0]), 0.0, 0.5 * (g["rl"][2] + g["rr"][2]))  # mean rear centre
        roll, pitch, axle = np.zeros(n), np.zeros(n), np.zeros(n)
        for _ in range(3):
            cp = np.cos(pitch)
            z0 = 0.5 * (z["rl"] + z["rr"]) + np.sin(pitch) * rear[0] - cp * np.cos(roll + axle) * rear[2]
            # z_w - z0 - cos(pitch) cos(roll) z_w0 = -x_w sin(pitch) + y_w cos(pitch) sin(roll), w = fl, fr
            (xl, yl, hl), (xr, yr, hr) = front["fl"], front["fr"]
            bl = z["fl"] - z0 - cp * np.cos(roll) * hl
            br = z["fr"] - z0 - cp * np.cos(roll) * hr
            det = -xl * yr + xr * yl
            sin_pitch = (bl * yr - br * yl) / det
            cos_sin_roll = (-xl * br + xr * bl) / det
            pitch = np.arcsin(np.clip(sin_pitch, -1.0, 1.0))
            roll = np.arcsin(np.clip(cos_sin_roll / np.cos(pitch), -1.0, 1.0))
            axle = np.arcsin(np.clip((z["rl"] - z["rr"]) / (2.0 * half * np.cos(pitch)), -1.0, 1.0)) - roll
        return z0, roll, pitch, axle

    def anchors(self, alpha: float) -> dict[str, tuple[float, float]]:
        """Wheel anchor (x, y) from the home centre of mass (m, rear-frame axes) at articulation ``alpha`` (rad):
        the front wheels turned about the articulation pin."""
        pin = np.array(self.mass_model.pin)
        c, s = math.cos(alpha), math.sin(alpha)
        out = {}
        for w, (x, y) in self.params.anchors.items():
            if w[0] == "f":
                dx, dy = x - pin[0], y - pin[1]
                x, y = pin[0] + c * dx - s * dy, pin[1] + s * dx + c * dy
            out[w] = (float(x), float(y))
        return out
