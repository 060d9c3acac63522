"""The ``extended`` reduced loader: seed 000's bond graph with what the loader scenarios excite and seed 000 leaves out.

Against the ``paper`` variant (:mod:`.graph`, seed 000 as published) it adds, every number from the same MJCF:

* **pose-dependent mass properties**: mass, centre of mass and inertia of the whole machine follow the
  articulation, the linkage pose and the held payload (rear group fixed in the rear frame; front frame, front
  wheels, implement and payload turned about the articulation hinge; the implement's and payload's centres from
  the planar linkage; :func:`.loads.mass_properties`). The chassis junctions carry the velocities of the moving
  centre of mass; each I sits behind an MTF of modulus sqrt(I0 / I(t)), so the effective inertia is I(t) with
  constant I elements. Roll and pitch sit on the principal axes of the roll-pitch inertia: the articulated front
  half's product of inertia couples them (jxy^2 / (jx jy) = 0.45 at the 40 degree limit, loaded).
* **articulation about the hinge**: chassis axes are the rear frame's; the front wheel anchors turn by alpha
  about the articulation pin (not each half by alpha/2 about the centre of mass), and the lever arms are taken
  from the moving centre of mass (MTFs modulated by the inputs ``lever_x_<w>``, ``lever_y_<w>``). The oscillating
  axle's line is the rear frame's x axis.
* **surge, sway and yaw about the path**, each axle restrained at ground level under its centre, as the full
  model's tyres do it (treads held by the contacts, :func:`tyre_joints`): along the axle by its two lateral tyre
  springs and dampers (``tyre_lat_<w>``); along its heading by its drive line's damping at the contacts
  (:func:`drive_damping`) on the mean of its two treads' speeds (the open differential) and its wheels' spin
  damping (:func:`wheel_spin`), each tread (its wheel's spin inertia as a mass at the contact) on its own fore-aft
  tyre spring (``tyre_long_<w>``) from its hub. The rear axle's ground point follows the oscillating axle's roll
  (its lateral force rolls the axle, so it moves load between the rear tyres); the chassis' yaw e from the path's
  heading makes each axle's speed V_a along the path a lateral slip -V_a e. The path's planar d'Alembert loads (every
  part's acceleration along the articulated path, its centripetal part included, :func:`.loads.planar_loads`)
  act at the centre of mass, so their roll, pitch and yaw moments arise at the ground, where the tyres react them.
* **the drive line's lag on the path**: the path's speed follows the drives' commands, axle by axle, through the
  machine's and its wheels' spin inertia (:meth:`ExtendedLoader._travel_speed`): articulating slows the front
  axle against its drive; each axle's restraint takes its speed on the path less its command, so the drives'
  forces act at the ground.
* **the tyres' vertical forces under the treads**: roll moves each contact across by the centre of mass's height
  over the tread centres, the lateral tyre springs by their deflection.
* **bump flanks, in the ODE**: the horizontal part of each tyre's normal force through its tread sphere's centre,
  minus its dynamic vertical force F times its effective road's slope s along the heading, through an MTF of
  modulus s between the sphere centre's fore-aft perturbation delta and the tyre's vertical bond (power: the
  road rises under the tyre at s d(delta)/dt, and the tyre pushes the tread back by s F); the tread's place on the
  road is the path's plus delta (the road z + s delta, the slope s + s' delta); a one-sided flank yaws the
  machine; a wheel rolling along the slope spins sqrt(1 + s^2) faster, which its drive resists. The path's passes
  take the static loads' part (:meth:`ExtendedLoader._flank_force`), so delta stays small.
* **the rear frame's pose from the wheel centres' heights**: heave, roll, pitch and the axle's roll follow from
  the four hub heights through the articulation hinge and the axle pivot, as the full model's joints make them
  (:meth:`ExtendedLoader._hub_pose`), not from the integrals of the chassis rates (no pose once the levers move).
* the centre of mass moving in the frame as the implement moves: its vertical rate (smooth part) enters every
  tyre's relative velocity; the implement's and payload's accelerations relative to the frame enter as d'Alembert
  forces and moments about the centre of mass.

Neglected: the products of inertia with yaw (jxz^2 / (jx jz) < 2 %), the velocity jump the MTF-scaled inertias
give at the payload's release (the machine is nearly at rest there), the articulation's compliance (the steering
servo 10 times stiffer changes the full model by 0.2 %), the Coriolis terms of the path's turning frame on the
perturbation (psi' against the ~6 rad/s sway-yaw mode), the wheels' gyroscopic moments; the signals and poses read
the path's place (the wheels' perturbation delta off it, up to ~15 mm on the bump, moves no reported position).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from bondbench.mjcf import model_path
from bondbench.mjcf.errors import ModelFileError
from bondbench.mjcf.files import compile_file
from bondbench.mjcf.names import WHEELS

from ..bondgraph import BondGraph
from ..vehicle import tyre
from .graph import AXLE_DAMPING, AXLE_LAW
from .linkage import POSE
from .loads import backward, mass_properties, planar_loads
from .loads import lag as _lag
from .model import RIGID_CONTACT, ReducedLoader
from .operator import Kinematics, Start
from .params import LoaderParams, _inertia_about, _Parts, _subtree
from .pipeline import Pipeline, hub_pose, tilt_height
from .steering import path, road

TYRE_JOINT = "tyre_{axis}_{wheel}"  # the full model's tyre springs along the hub's axes (slide, stiffness/damping)
AXES = ("v", "u", "s", "wx", "wy", "wz")  # chassis junctions: heave, surge, sway, roll, pitch, yaw
TILT = ("wx", "wy")  # roll and pitch: coupled through the product of inertia
TURNS = np.array([0, 1, 1, 1], np.int64)  # the rigid parts (rear group, front group, implement, payload): front half?
LATERAL = ("front", "rear")  # the axles' lateral restraints: the tyres' lateral springs, at ground level
# the chassis rates that move each restraint's ground point through a modulated lever (inputs <way>_<axle>_<axis>);
# the rear ones also move with the sway and the surge directly, and the lateral one with the axle's roll
RESTRAINT_AXES = {"lat_front": ("u", "s", "wx", "wy", "wz"), "long_front": ("u", "s", "wx", "wy", "wz"),
                  "lat_rear": ("wx", "wz"), "long_rear": ("wy", "wz")}  # fmt: skip


def tyre_joints(m: mujoco.MjModel, axis: str) -> dict[str, tuple[float, float]]:
    """Per wheel: (stiffness N/m, damping N s/m) of its tyre joint ``tyre_<axis>_<w>`` (``axis`` long or lat);
    empty when the MJCF has none. The one place that names these joints."""
    out = {}
    for w in WHEELS:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, TYRE_JOINT.format(axis=axis, wheel=w))
        if j >= 0:
            out[w] = (float(m.jnt_stiffness[j]), float(m.dof_damping[m.jnt_dofadr[j]]))
    return out


def longitudinal_joints(m: mujoco.MjModel) -> dict[str, tuple[float, float]]:
    """Per wheel: (stiffness N/m, damping N s/m) of its longitudinal tyre joint ``tyre_long_<w>``; empty when the
    MJCF has none (then the drive line alone restrains the surge)."""
    return tyre_joints(m, "long")


def wheel_spin_each(m: mujoco.MjModel) -> dict[str, tuple[float, float]]:
    """Per wheel: its spin inertia and spin damping as seen at its contact, J / R^2 (kg) and b / R^2 (N s/m): J the
    spin joint ``wheel_<w>_spin``'s armature plus its body's inertia about the joint's axis (kg m^2), b its damping
    (N m s/rad), R the tyre sphere's radius."""
    out = {}
    for w in WHEELS:
        j = m.joint(f"wheel_{w}_spin").id
        b, dof = m.jnt_bodyid[j], m.jnt_dofadr[j]
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, m.body_iquat[b])
        axis = rot.reshape(3, 3).T @ m.jnt_axis[j]  # the joint's axis in the body's principal axes
        inertia = float(m.dof_armature[dof] + axis @ (m.body_inertia[b] * axis))
        radius = float(m.geom(f"tyre_{w}").size[0])
        out[w] = (inertia / radius**2, float(m.dof_damping[dof]) / radius**2)
    return out


def wheel_spin(m: mujoco.MjModel) -> dict[str, tuple[float, float]]:
    """Per axle (``front``, ``rear``): the sums over its wheels of :func:`wheel_spin_each` (kg, N s/m)."""
    each = wheel_spin_each(m)
    return {a: tuple(sum(each[w][i] for w in WHEELS if w[0] == a[0]) for i in range(2)) for a in LATERAL}


def drive_damping(m: mujoco.MjModel) -> dict[str, float]:
    """Fore-aft damping (N s/m) at the contacts of the velocity-servo drives, per axle (``front``, ``rear``): a
    drive of gain kv on a fixed tendon sum_j a_j q_j of wheel spins resists a common hub velocity v (each wheel
    rolling at v/R_j) with kv (sum_j a_j / R_j)^2, R_j the wheel's tyre sphere radius; a drive on both axles'
    wheels is shared between them in proportion to their a_j / R_j."""
    out = dict.fromkeys(LATERAL, 0.0)
    axle_of = {m.body(f"tread_{w}").id: next(a for a in LATERAL if a[0] == w[0]) for w in WHEELS}
    for i in range(m.nu):
        if m.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_TENDON or not m.actuator_biasprm[i][2] < 0:
            continue
        t = m.actuator_trnid[i][0]
        a, n = m.tendon_adr[t], m.tendon_num[t]
        levers = dict.fromkeys(LATERAL, 0.0)
        for k in range(a, a + n):
            body = m.jnt_bodyid[m.wrap_objid[k]]
            sphere = mujoco.mjtGeom.mjGEOM_SPHERE
            spheres = [g for g in range(m.ngeom) if m.geom_bodyid[g] == body and m.geom_type[g] == sphere
                       and m.geom_contype[g]]  # fmt: skip
            if spheres and body in axle_of:
                levers[axle_of[body]] += m.wrap_prm[k] / float(m.geom_size[spheres[0]][0])
        lever = sum(levers.values())
        for axle, part in levers.items():
            if lever:
                out[axle] += -m.actuator_biasprm[i][2] * m.actuator_gear[i][0] ** 2 * lever * part
    return out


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
    restraint, the tyre's fore-aft spring (None: not in the MJCF) and each axle's lateral tyre springs (the sum
    of its two wheels' ``tyre_lat_<w>``: stiffness N/m, damping N s/m)."""

    rear: Group
    front: Group
    implement_inertia: np.ndarray
    payload_inertia: np.ndarray
    pin: tuple[float, float]
    drive_damping: dict[str, float]  # "front", "rear" -> the axle's drive line damping at the contacts (N s/m)
    spin: dict[str, tuple[float, float]]  # the axle's wheel spin inertia (kg) and damping (N s/m) at the contacts
    longitudinal: dict[str, tuple[float, float]]  # the axle's fore-aft tyre stiffness, damping (none: not in MJCF)
    rear_frame_com: tuple[float, float, float]  # the rear frame body's centre of mass from its origin (m)
    lateral: dict[str, tuple[float, float]]  # "front", "rear" -> the axle's lateral tyre stiffness, damping
    treads: dict[str, tuple[float, float, float]]  # wheel -> its fore-aft tyre stiffness, damping, spin mass (kg)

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
        lateral = tyre_joints(m, "lat")
        axles = {axle: [lateral[w] for w in WHEELS if w[0] == axle[0] and w in lateral] for axle in LATERAL}
        if any(len(springs) != 2 or not sum(k for k, _ in springs) > 0 for springs in axles.values()):
            raise ModelFileError(f"{path}: the extended reduced loader needs lateral tyre springs tyre_lat_<w> with "
                                 f"stiffness > 0 on every wheel ({lateral})")  # fmt: skip
        if set(joints) != set(WHEELS):
            raise ModelFileError(f"{path}: the extended reduced loader needs fore-aft tyre springs tyre_long_<w> on "
                                 f"every wheel ({joints})")  # fmt: skip
        spin = wheel_spin_each(m)
        pin = d.site("artic_pin").xpos - com
        return cls(
            rear=group(rear),
            front=group(front),
            implement_inertia=implement.inertia,
            payload_inertia=group([parts.payload]).inertia,
            pin=(float(pin[0]), float(pin[1])),
            drive_damping=drive_damping(m),
            spin=wheel_spin(m),
            longitudinal={
                axle: (sum(joints[w][0] for w in ws), sum(joints[w][1] for w in ws))
                for axle in LATERAL
                if (ws := [w for w in joints if w[0] == axle[0]])
            },  # fmt: skip
            rear_frame_com=tuple(float(v) for v in d.xipos[m.body("rear_frame").id] - d.xpos[m.body("rear_frame").id]),
            lateral={axle: (sum(k for k, _ in v), sum(c for _, c in v)) for axle, v in axles.items()},
            treads={w: (*joints[w], spin[w][0]) for w in WHEELS},
        )


def build_extended_graph(p: LoaderParams, mm: MassModel, home: dict[str, float], flanks: bool = True) -> BondGraph:
    """The extended variant's bond graph; ``home`` gives the mass properties at the home pose (the constant
    I elements: ``mass``, ``jx``, ``jy``, ``jz``); ``flanks``: with the bump flanks' elements (a graph for flat
    ground has none: every slope would be zero)."""
    g = BondGraph("reduced loader (extended)")
    inertias = {"v": home["mass"], "u": home["mass"], "s": home["mass"], "wx": home["jx"], "wy": home["jy"],
                "wz": home["jz"]}  # fmt: skip
    scale = {"v": "scale_mass", "u": "scale_mass", "s": "scale_mass", "wz": "scale_jz"}
    for axis in AXES:
        g.one(f"chassis.{axis}")
        g.one(f"core.{axis}")
        g.bond(f"core.{axis}", g.i(f"chassis.I_{axis}", inertias[axis]))
        if axis in TILT:
            continue
        mtf = g.mtf(f"chassis.scale_{axis}", "k", signals={"k": scale[axis]})
        g.bond(f"core.{axis}", mtf)
        g.bond(mtf, f"chassis.{axis}")
    # roll and pitch: the I's on the principal axes of the roll-pitch inertia (the articulated front half's
    # product of inertia turns them), each chassis rate the sum of the two, turned and scaled (inputs tilt_<i><j>)
    for axis in TILT:
        g.bond(g.zero(f"tilt.{axis}"), f"chassis.{axis}")
        for core in TILT:
            mtf = g.mtf(f"tilt.{axis}_{core}", "k", signals={"k": f"tilt_{axis}_{core}"})
            g.bond(f"core.{core}", mtf)
            g.bond(mtf, f"tilt.{axis}")
    g.sensor("chassis.heave", "chassis.v")
    g.sensor("chassis.surge", "chassis.u")
    g.sensor("chassis.roll", "chassis.wx")
    g.sensor("chassis.pitch", "chassis.wy")
    g.sensor("chassis.yaw", "chassis.wz")  # the chassis' yaw from the path's heading (rad)
    g.bond("chassis.v", g.se("weight", "weight"))
    for axis, force in (("u", "surge_force"), ("s", "sway_force")):
        g.bond(g.se(force, force), f"chassis.{axis}")
    for axis, moment in (("wx", "roll_moment"), ("wy", "pitch_moment"), ("wz", "yaw_moment")):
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

    # each tyre's vertical force acts under its tread's centre: the roll r moves that point across by d r (d the
    # centre of mass's height over the tread centres, ``roll_drop_<axle>``; the rear one through the axle pivot)
    # and the lateral tyre springs by their deflection (the treads stay where the contacts hold them)
    for w in WHEELS:
        axle = next(a for a in LATERAL if a[0] == w[0])
        add = g.zero(f"sum_{w}")
        g.bond("chassis.v", add)
        across = {"y": f"lever_y_{w}", "d": f"roll_drop_{axle}", "r": "chassis.roll", "q": f"lat_{axle}.shift"}
        for axis, modulus, signals in (("wx", "y + d*r - q", across), ("wy", "-x", {"x": f"lever_x_{w}"})):
            lever = g.mtf(f"lever_{axis}_{w}", modulus, signals=signals)
            g.bond(f"chassis.{axis}", lever)
            g.bond(lever, add)
        if w[0] == "r":
            arm = a.half_track if w[1] == "l" else -a.half_track
            side = g.mtf(f"axle.arm_{w}", "s - q", params={"s": arm}, signals={"q": "lat_rear.shift"})
            g.bond("axle.rel", side)
            g.bond(side, add)
        g.bond(add, g.one(f"p_{w}"))
        g.add(f"tyre_{w}", tyre(p.tyre_stiffness, p.tyre_damping, road_rate=f"road_rate_{w}"))
        g.bond(f"tyre_{w}.hub", f"p_{w}")

    # each axle's restraints at ground level: the velocity, along the axle (lat) and along the axle's heading
    # (long), of the point on the ground under the axle's centre moving with the chassis (the rear one with the
    # oscillating axle), less the drive's command (Sf ``drive_slip_<axle>``, long only); lat into the axle's two
    # lateral tyre springs and dampers, long into its drive line's damping in series with its fore-aft tyre
    # springs (see the module's docstring)
    for axle in LATERAL:
        for way in ("lat", "long"):
            name = f"{way}_{axle}"
            add = g.zero(f"{name}.sum")
            for axis in RESTRAINT_AXES[name]:
                lever = g.mtf(f"{name}.from_{axis}", "k", signals={"k": f"{name}_{axis}"})
                g.bond(f"chassis.{axis}", lever)
                g.bond(lever, add)
            g.bond(add, g.one(name))
            g.output(f"{name}.force", f"{name}.sum", "effort")
        g.sensor(f"lat_{axle}.shift", f"lat_{axle}")  # the ground point's lateral shift from its tread (m)
        # the chassis yawed by e from the path: the axle's own speed along the path, V_a, is -V_a e across it
        heading = g.sf(f"lat_{axle}.heading", "-v*e", signals={"v": f"axle_speed_{axle}", "e": "chassis.yaw"})
        g.bond(heading, f"lat_{axle}.sum")
        k, c = mm.lateral[axle]
        g.bond(f"lat_{axle}", g.c(f"lat_{axle}.k", k))
        if c:
            g.bond(f"lat_{axle}", g.r(f"lat_{axle}.c", c))
        # the drive line: a damper on the mean of the axle's two treads' speeds (its open differential) less the
        # drive's command, with what spinning the wheels up along the path takes (``tread_force_<axle>``)
        mean = g.zero(f"long_{axle}.mean")
        g.bond(g.sf(f"drive_slip_{axle}", f"drive_slip_{axle}"), mean)
        g.bond(mean, g.one(f"long_{axle}.drive"))
        g.bond(f"long_{axle}.drive", g.r(f"long_{axle}.drive_c", mm.drive_damping[axle] + mm.spin[axle][1]))
        g.bond(g.se(f"tread_force_{axle}", f"tread_force_{axle}"), f"long_{axle}.drive")
    g.bond("chassis.s", "lat_rear.sum")
    g.bond("chassis.u", "long_rear.sum")
    g.bond("axle.w", g.tf("lat_rear.from_axle", p.rear_frame_origin[2]))  # the pivot's height above the ground
    g.bond("lat_rear.from_axle", "lat_rear.sum")
    # each wheel's tread: its hub's centre moves along the axle's heading with the axle's ground point
    # (``long_<axle>``, the path's motion aside) and the chassis' pitch and yaw about it (levers ``fore_<w>_<axis>``:
    # the tread sphere's centre R + road above the ground, the wheel t_w across the axle); the tread, its wheel's
    # spin inertia as a mass at the contact (the path's part of it in ``tread_force_<axle>``), hangs on its fore-aft
    # tyre spring and drives through the axle's differential. Its perturbation from the path, delta_w (sensor
    # ``fore_<w>.shift``), puts the tread where its effective road is z_p + s delta_w (s the road's slope along the
    # heading, ``slope_<w>``): the road rises under the tyre at s d(delta_w)/dt through an MTF of modulus s, whose
    # effort is the tyre's dynamic vertical force F back on the tread as -s F along the heading (the horizontal part
    # of the normal force through the sphere's centre), and at s' delta_w (Sf, s' = c V_a, c = ``curve_<w>`` the
    # slope's rate along the heading, V_a = ``axle_speed_<axle>``); the MTF's modulus is the slope where the tread
    # is, s + c delta_w
    for w in WHEELS:
        axle = next(a for a in LATERAL if a[0] == w[0])
        add = g.zero(f"fore_{w}.sum")
        g.bond(f"long_{axle}", add)
        g.bond("chassis.wz", g.tf(f"fore_{w}.from_wz", -(p.track if w[1] == "l" else -p.track)))
        g.bond(f"fore_{w}.from_wz", add)
        series = g.zero(f"fore_{w}.series")
        g.bond(add, g.one(f"fore_{w}.hub"))
        g.bond(f"fore_{w}.hub", series)
        k, c, spin = mm.treads[w]
        g.bond(series, g.one(f"fore_{w}.tyre"))
        g.bond(f"fore_{w}.tyre", g.c(f"fore_{w}.tyre_k", k))
        if c:
            g.bond(f"fore_{w}.tyre", g.r(f"fore_{w}.tyre_c", c))
        g.bond(series, g.one(f"fore_{w}"))
        g.bond(f"fore_{w}", g.i(f"fore_{w}.spin", spin))
        g.bond(f"fore_{w}", g.tf(f"fore_{w}.to_drive", 0.5))
        g.bond(f"fore_{w}.to_drive", f"long_{axle}.mean")
        if not flanks:
            continue
        centre = g.zero(f"fore_{w}.centre_sum")
        g.bond(f"fore_{w}", centre)
        for axis in ("wx", "wy") if axle == "front" else ("wy",):
            lever = g.mtf(f"fore_{w}.from_{axis}", "k", signals={"k": f"fore_{w}_{axis}"})
            g.bond(f"chassis.{axis}", lever)
            g.bond(lever, centre)
        g.bond(centre, g.one(f"fore_{w}.centre"))
        g.sensor(f"fore_{w}.shift", f"fore_{w}.centre")
        at = {"k": f"slope_{w}", "c": f"curve_{w}", "q": f"fore_{w}.shift", "v": f"axle_speed_{axle}"}
        g.bond(f"fore_{w}.centre", g.mtf(f"flank_{w}", "k + c*q", signals=at))
        g.bond(f"flank_{w}", f"tyre_{w}.ends")
        bend = g.sf(f"fore_{w}.bend", "c*v*q", signals=at)
        g.bond(bend, f"tyre_{w}.ends")
    return g


def front_ratio(p: LoaderParams, artic: np.ndarray) -> np.ndarray:
    """The front axle centre's speed over the rear one's in a steady turn at articulation ``artic`` (rad):
    (lr + lf cos alpha) / (lf + lr cos alpha), as the full model's drives take it."""
    return (p.lr + p.lf * np.cos(artic)) / (p.lf + p.lr * np.cos(artic))


def _principal(jx: np.ndarray, jxy: np.ndarray, jy: np.ndarray, home: dict[str, float]) -> dict[str, np.ndarray]:
    """The roll-pitch inertia [[jx, jxy], [jxy, jy]] (kg m^2) as the graph takes it: axes 1 and 2 turned by theta
    (tan 2 theta = 2 jxy / (jx - jy), axis 1 the one nearer roll) with inertias I1, I2, on I elements of the home
    pose's ``jx``, ``jy`` (where jxy = 0): chassis (wx, wy) = R(theta) diag(k1, k2) (core.wx, core.wy), k_i =
    sqrt(I_i home / I_i), so that the chassis sees R diag(I1, I2) R^T, the tensor."""
    with np.errstate(divide="ignore", invalid="ignore"):  # jx = jy: 45 degrees, or none without a product
        theta = np.where(jxy == 0.0, 0.0, 0.5 * np.arctan(2.0 * jxy / (jx - jy)))
    c, s = np.cos(theta), np.sin(theta)
    i1 = c * c * jx + 2.0 * s * c * jxy + s * s * jy
    i2 = s * s * jx - 2.0 * s * c * jxy + c * c * jy
    k1, k2 = np.sqrt(home["jx"] / i1), np.sqrt(home["jy"] / i2)
    return {"tilt_wx_wx": c * k1, "tilt_wx_wy": -s * k2, "tilt_wy_wx": s * k1, "tilt_wy_wy": c * k2}


class ExtendedLoader(ReducedLoader):
    """The ``extended`` variant: pose-dependent mass properties, articulation about the hinge, a surge
    restrained at ground level (see the module's docstring). Same inputs and signals as seed 000's."""

    VARIANT = "extended"
    REAR_TURN = 0.0  # chassis axes are the rear frame's

    def __init__(self, params: LoaderParams, bumps=(), mass_model: MassModel | None = None) -> None:
        self.mass_model = mass_model or MassModel.from_mjcf(params.path)
        mm = self.mass_model
        self._inertias = np.ascontiguousarray(
            [mm.rear.inertia, mm.front.inertia, mm.implement_inertia, mm.payload_inertia]
        )
        zero = np.zeros(1)
        self._home = {k: float(v[0]) for k, v in self._mass_properties(params, zero, *self._rest(params)).items()
                      if k in ("mass", "jx", "jy", "jz")}  # fmt: skip
        origin = np.array(params.rear_frame_origin)  # the axle pivot, the rear frame's origin (m, world, qpos0)
        com = np.array(params.com)
        geometry = {w: (ax + com[0] - origin[0], ay + com[1] - origin[1], params.wheel_z[w] - origin[2])
                    for w, (ax, ay) in params.anchors.items()}  # fmt: skip
        geometry["pin"] = (self.mass_model.pin[0] + com[0] - origin[0], self.mass_model.pin[1] + com[1] - origin[1])
        self._hub_geometry = geometry
        self._hub_cache: tuple | None = None  # the last (artic, hubs, pose) of :meth:`_hub_pose`
        self._pipeline: Pipeline | None = None  # the compiled stage-input pipeline, once used
        super().__init__(params, bumps)
        self._hub_rest = tuple(float(v[0]) for v in self._hub_pose(np.zeros(1), dict.fromkeys(WHEELS, 0.0)))

    @classmethod
    def from_mjcf(cls, path=None, bumps=()) -> ExtendedLoader:
        params = LoaderParams.from_mjcf(path)
        return cls(params, bumps, MassModel.from_mjcf(params.path))

    def _graph(self):
        return build_extended_graph(self.params, self.mass_model, self._home, flanks=bool(len(self.profiles.x)))

    @staticmethod
    def _rest(p: LoaderParams) -> tuple[np.ndarray, np.ndarray]:
        """The home pose's linkage rows (POSE then RATES) and the payload held, one sample."""
        lk = p.linkage
        link = lk.solve_with_rates(np.array([lk.lift_length0]), np.array([lk.tilt_length0]))
        return link, np.ones(1, bool)

    def _mass_properties(self, p: LoaderParams, artic: np.ndarray, link: np.ndarray, held: np.ndarray) -> dict:
        """On the grid: total ``mass`` (kg), centre of mass ``com`` (n, 3; m from the home centre of mass,
        rear-frame axes), ``jx`` (about the centre of mass, less the axle's), ``jy``, ``jz`` and the product ``jxy``
        (the tensor's xy element, kg m^2), the points ``implement`` and ``payload`` (n, 3), the payload's mass held
        (kg), ``rows``: those of :func:`.loads.mass_properties` (per rigid part, rear group, front group, implement
        and payload: its centre and own yaw inertia), and ``masses``: the parts' masses (parts, n, kg)."""
        mm, n = self.mass_model, len(artic)
        front = np.array(p.front_origin)
        points = np.empty((4, 3, n))
        for j, centre in enumerate((mm.rear.com, mm.front.com)):
            points[j] = np.asarray(centre)[:, None]
        for j, (kx, kz) in ((2, ("implement_x", "implement_z")), (3, ("load_x", "load_z"))):
            points[j, 0], points[j, 1], points[j, 2] = (
                front[0] + link[POSE.index(kx)],
                front[1],
                front[2] + link[POSE.index(kz)],
            )
        m_p = p.payload_mass * held.astype(float)
        masses = np.empty((4, n))
        masses[0], masses[1], masses[2], masses[3] = (
            mm.rear.mass,
            mm.front.mass,
            p.linkage.boom_mass + p.linkage.bucket_mass,
            m_p,
        )
        rows = np.empty((8 + 4 * 4, n))
        mass_properties(np.ascontiguousarray(artic, float), points, TURNS, masses, self._inertias, mm.pin[0], mm.pin[1],
                        p.axle.inertia, rows)  # fmt: skip
        return {
            "mass": rows[0],
            "com": rows[1:4].T,
            "jx": rows[4],
            "jy": rows[5],
            "jz": rows[6],
            "jxy": rows[7],
            "implement": rows[16:19].T,
            "payload": rows[20:23].T,
            "m_p": m_p,
            "rows": rows,
            "masses": masses,
        }

    def _home_inputs(self) -> dict[str, float]:
        lk = self.params.linkage
        zero = np.zeros(1)
        cmd = Kinematics(zero, np.array([lk.lift_length0]), np.array([lk.tilt_length0]), np.ones(1, bool))
        link, _, _ = self._linkage(cmd.lift_length, cmd.tilt_length, cmd.held)
        grid: dict = {"artic_rate": zero}
        values = self._extended_inputs(cmd, link, zero, {w: zero for w in WHEELS}, 1.0, grid)
        self._com_home = grid["com"][0].copy()  # the centre of mass at equilibrium, payload held as loaded
        return {k: float(v[0]) for k, v in values.items()}

    def _travel_speed(self, commanded: np.ndarray, cmd: Kinematics, h: float, grid: dict) -> np.ndarray:
        """The path's speed V (m/s, the rear axle's centre) as the velocity-servo drives give it. Each axle's drive
        line is a damper c_a at its contacts (:func:`drive_damping`) pulling the axle's speed along its heading to
        the command, and its wheels' spin damping a damper b_a pulling it to rest (:func:`wheel_spin`): the rear
        axle's command is ``commanded`` V_c, the front one's V_c f(alpha_r) (the full model's drive law, f the
        front axle's speed ratio of :func:`front_ratio`, alpha_r the steering request). On the path the front axle
        runs at V f(alpha) - e, e = lr lf sin(alpha) alpha' / (lr cos(alpha) + lf) (articulating slows it), so the
        machine's mass M (payload while held) and its wheels' spin inertia J (as a mass at the contacts) follow
        (M + J) dV/dt = c_r V_c - (c_r + b_r) V + f (c_f V_c f(alpha_r) - (c_f + b_f) (V f - e)) (+ the bump
        flanks' force): a lag of (M + J) / (c_r + b_r + (c_f + b_f) f^2), 0.31 s loaded in the built-in MJCF. What
        each axle's dampers then still pull, its speed on the path less c_a / (c_a + b_a) of its command, enters its
        fore-aft restraint (``drive_slip_<axle>``), so the drives' forces act at the ground, axle by axle."""
        p, mm = self.params, self.mass_model
        cr, cf = (mm.drive_damping[a] for a in ("rear", "front"))
        br, bf = (mm.spin[a][1] for a in ("rear", "front"))
        grid["artic_rate"] = rate = self._artic_rate(cmd, grid)
        request = cmd.artic + p.drives.steer_lag * rate if cmd.request is None else cmd.request
        ratio, ratio_cmd = front_ratio(p, cmd.artic), front_ratio(p, request)
        slow = p.lr * p.lf * np.sin(cmd.artic) * rate / (p.lr * np.cos(cmd.artic) + p.lf)
        commanded = np.ascontiguousarray(commanded, float)
        c = cr + br + (cf + bf) * ratio**2
        # a step interface's stretch starts where the last one's values were: the speed (each pass's, on bumps),
        # and each pass's path and road (grid["passes"] keeps them)
        start = grid.get("start") or {}
        if not np.all(c > 0):
            speed = commanded
        else:
            target = (cr * commanded + ratio * (cf * commanded * ratio_cmd + (cf + bf) * slow)) / c
            tau = (self._home["mass"] - p.payload_mass * (~cmd.held) + sum(j for j, _ in mm.spin.values())) / c
            passes = start.get("passes") or ({}, {})
            speed = _lag(target, tau, h, start.get("first_speed", start.get("speed", math.nan)))
            grid["speed_rate"] = (target - speed) / tau
            if len(self.profiles.x):  # on bumps: the flanks' fore-aft force slows the path (two fixed-point passes)
                grid["first_speed"], grid["passes"] = speed, []
                for before in passes:
                    track = path(p, speed, cmd.artic, grid["turning"], h, before.get("path"))
                    wheels, height = self._flank_force(track, speed, h, before.get("road"))
                    flank = sum(wheels.values())
                    speed = _lag(target + flank / c, tau, h, before.get("speed", math.nan))
                    grid["speed_rate"] = (target + flank / c - speed) / tau
                    grid["passes"].append({"track": track, "height": height, "speed": speed})
        grid["axle_speed"] = {"rear": speed, "front": speed * ratio - slow}
        share = {a: mm.drive_damping[a] / (mm.drive_damping[a] + mm.spin[a][1]) for a in LATERAL}
        grid["drive_slip"] = {axle: grid["axle_speed"][axle] - commanded * scale * share[axle]
                              for axle, scale in (("rear", 1.0), ("front", ratio_cmd))}  # fmt: skip
        return speed

    def _artic_rate(self, cmd: Kinematics, grid: dict) -> np.ndarray:
        """The articulation's rate (rad/s) on the grid: the steering drive's first-order lag tau pulls it toward the
        request at (request - alpha) / tau (each stage's rate from that stage alone); the path's causal difference
        (``grid["turning"]``) where there is no lag or no request."""
        tau = self.params.drives.steer_lag
        if cmd.request is not None and tau > 0:
            return (cmd.request - cmd.artic) / tau
        return grid["turning"]

    def _flank_force(self, track, speed: np.ndarray, h: float, before: dict | None = None) -> tuple[dict, dict]:
        """Fore-aft force (N, forward +) of the bump flanks on each wheel along ``track`` at the path's ``speed``
        (m/s), as the path's passes take it: the tyre's static load times the slope s of its effective road along
        the travel, against the travel (the horizontal part of the resting sphere's normal force), and the drag of
        its axle's drive line (half of its c + b, the open differential's share) on the wheel spinning sqrt(1 + s^2)
        faster as it rolls along the slope (:meth:`_extended_inputs`); with the effective roads (m) it takes.
        ``before``: the roads two and one samples before (see :func:`.steering.road`). The ODE takes the rest: the
        dynamic loads, the machine's place off the path (:func:`build_extended_graph`)."""
        height, rate = road(self.profiles, track, h, self.params.tyre_radius, RIGID_CONTACT, before)
        moving = np.abs(speed) > 0.05
        per_speed = np.divide(1.0, speed, out=np.zeros_like(speed), where=moving)
        static, mm, out = self.static(), self.mass_model, {}
        for w in WHEELS:
            axle = next(a for a in LATERAL if a[0] == w[0])
            slope = rate[w] * per_speed
            drag = 0.5 * (mm.drive_damping[axle] + mm.spin[axle][1]) * speed * (np.sqrt(1.0 + slope**2) - 1.0)
            out[w] = -static[f"tyre_load_{w}"] * slope - drag
        return out, height

    def _stage_rows(self, u: dict[str, np.ndarray], h: float, grid: dict) -> np.ndarray:
        """On flat ground the compiled pipeline (:mod:`.pipeline`, one call a stretch), on bumps the numpy one."""
        if len(self.profiles.x):
            return super()._stage_rows(u, h, grid)
        if self._pipeline is None:
            self._pipeline = Pipeline(self)
        return self._pipeline.rows(u, h, grid)

    def _signals_at(self, t, x, y, grid: dict, ends: np.ndarray, poses: bool = True):
        """On a stretch of the compiled pipeline its compiled signals (:meth:`.pipeline.Pipeline.signals`)."""
        if "compiled" in grid:
            return self._pipeline.signals(t, y, grid, ends, poses)
        return super()._signals_at(t, x, y, grid, ends, poses)

    def _grid_inputs(self, cmd, link, track, speed, rate, h, grid) -> dict[str, np.ndarray]:
        return self._extended_inputs(cmd, link, speed, rate, h, grid)

    def _extended_inputs(self, cmd, link, speed, rate, h, grid) -> dict[str, np.ndarray]:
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
                at = slice(k := int(np.argmax(~cmd.held)), k + 1)  # the release's sample, the payload still in
                jump = (self._mass_properties(p, cmd.artic[at], link[:, at], np.ones(1, bool))["com"] - com[at])[0]
            grid["release_jump"] = jump
            smooth = np.where(cmd.held[:, None], com, com + jump)
        grid["com"], grid["jump"] = smooth, com - smooth
        drift = np.empty(len(smooth))  # the centre of mass's vertical rate in the frame (m/s)
        backward(np.ascontiguousarray(smooth[:, 2]), h, drift)
        out = {"scale_mass": np.sqrt(home["mass"] / mass), "scale_jz": np.sqrt(home["jz"] / props["jz"]),
               "weight": mass * p.gravity, **_principal(props["jx"], props["jxy"], props["jy"], home)}  # fmt: skip
        zero = np.zeros(len(speed))
        for axle in LATERAL:
            out[f"drive_slip_{axle}"] = grid.get("drive_slip", {}).get(axle, zero)
            out[f"axle_speed_{axle}"] = grid.get("axle_speed", {}).get(axle, speed)
        c, s = np.cos(cmd.artic), np.sin(cmd.artic)
        px, py = self.mass_model.pin
        for w, (ax, ay) in p.anchors.items():
            if w[0] == "f":  # turned about the hinge
                ax, ay = px + c * (ax - px) - s * (ay - py), py + s * (ax - px) + c * (ay - py)
            out[f"lever_x_{w}"], out[f"lever_y_{w}"] = ax - com[:, 0], ay - com[:, 1]
            out[f"road_rate_{w}"] = rate[w] + drift
        height = p.com[2] + com[:, 2]  # the centre of mass above the ground (m)
        # the lateral restraints' levers: the front axle's ground point (x, y from the centre of mass, height
        # below it) along the front axle; the rear axle's centre and the pivot's height (the ground point then
        # follows the oscillating axle, TF in the graph)
        gx = 0.5 * (out["lever_x_fl"] + out["lever_x_fr"])
        gy = 0.5 * (out["lever_y_fl"] + out["lever_y_fr"])
        rx, ry = (0.5 * (out[f"lever_{k}_rl"] + out[f"lever_{k}_rr"]) for k in "xy")
        out["roll_drop_front"] = height - p.tyre_radius["fl"]  # over the front treads' centres (flat ground)
        out["roll_drop_rear"] = height - p.rear_frame_origin[2]  # over the axle pivot
        out.update(lat_front_u=-s, lat_front_s=c, lat_front_wx=c * height, lat_front_wy=s * height,
                   lat_front_wz=s * gy + c * gx, lat_rear_wx=height - p.rear_frame_origin[2], lat_rear_wz=rx,
                   long_front_u=c, long_front_s=s, long_front_wx=s * height, long_front_wy=-c * height,
                   long_front_wz=s * gx - c * gy, long_rear_wy=-height, long_rear_wz=-ry)  # fmt: skip
        # d'Alembert: the planar accelerations of the parts in the path's motion (fore-aft on the surge, lateral on
        # the sway, their moments about the CoM), the implement's and payload's accelerations in the frame as
        # moments about the CoM
        force, roll, pitch, yaw_moment = self._planar_loads(props, cmd, grid, speed, h)
        out["surge_force"], out["sway_force"] = force[0], force[1]
        # on each axle's treads, between its fore-aft tyre springs and the ground: what spinning the wheels up
        # takes from the traction; on bumps, the flanks' inputs, and a wheel rolls along its road's surface: on a
        # slope s it spins sqrt(1 + s^2) faster for the same speed along the heading, and the axle's drive (through
        # its open differential: the wheels' mean) sees that
        bumps = bool(len(self.profiles.x))
        if bumps:
            out.update(self._flank_inputs(rate, out, c, s, grid.get("height", {}), h))
        accel = np.empty(len(speed))
        for axle in LATERAL:
            rolling = out[f"axle_speed_{axle}"]
            if bumps:
                wheels = [w for w in WHEELS if w[0] == axle[0]]
                rolling = rolling * sum(np.sqrt(1.0 + out[f"slope_{w}"] ** 2) for w in wheels) / len(wheels)
                out[f"drive_slip_{axle}"] = out[f"drive_slip_{axle}"] + rolling - out[f"axle_speed_{axle}"]
            backward(np.ascontiguousarray(rolling, float), h, accel)
            out[f"tread_force_{axle}"] = -self.mass_model.spin[axle][0] * accel
        accel = self._implement_accelerations(cmd, link, h)
        for name, mk in (("implement", p.linkage.boom_mass + p.linkage.bucket_mass), ("payload", props["m_p"])):
            ax, az = accel[name]
            d = props[name] - com
            fx, fy, fz = -mk * c * ax, -mk * s * ax, -mk * az
            out["surge_force"], out["sway_force"] = out["surge_force"] + fx, out["sway_force"] + fy
            roll = roll + d[:, 1] * fz - d[:, 2] * fy
            pitch = pitch + d[:, 2] * fx - d[:, 0] * fz
            yaw_moment = yaw_moment + d[:, 0] * fy - d[:, 1] * fx
        out["roll_moment"], out["pitch_moment"], out["yaw_moment"] = roll, pitch, yaw_moment
        return out

    def _flank_inputs(self, rate: dict, out: dict, c: np.ndarray, s: np.ndarray, heights: dict, h: float) -> dict:
        """The bump flanks' inputs on the grid (step ``h`` s) for :func:`build_extended_graph`: each wheel's road
        slope along its axle's heading, ``slope_<w>`` = its effective road's rate ``rate[w]`` (m/s) over the axle's
        speed along the path (``out["axle_speed_<axle>"]``; zero below 0.05 m/s, where the rate tells no slope),
        its rate along the heading ``curve_<w>`` (1/m: its causal rate over the axle's speed), and the levers
        ``fore_<w>_<axis>`` of the chassis' pitch (and, on the front axle turned by alpha, c = cos alpha,
        s = sin alpha, roll) rates at the tread sphere's centre, its radius plus the road's height ``heights[w]``
        (m) above the axle's ground point."""
        p, result, bend = self.params, {}, np.empty(len(c))
        for w in WHEELS:
            axle = next(a for a in LATERAL if a[0] == w[0])
            speed = out[f"axle_speed_{axle}"]
            moving = np.abs(speed) > 0.05
            slope = np.divide(rate[w], speed, out=np.zeros(len(c)), where=moving)
            backward(slope, h, bend)
            result[f"slope_{w}"] = slope
            result[f"curve_{w}"] = np.divide(bend, speed, out=np.zeros(len(c)), where=moving)
            above = p.tyre_radius[w] + heights.get(w, 0.0)
            if axle == "front":
                result[f"fore_{w}_wy"], result[f"fore_{w}_wx"] = c * above, -s * above
            else:
                result[f"fore_{w}_wy"] = above + 0.0 * c
        return result

    def _planar_loads(self, props: dict, cmd: Kinematics, grid: dict, speed: np.ndarray, h: float):
        """The d'Alembert loads of the path's planar motion on the grid (step ``h`` s): the rear axle's centre O
        moving at ``speed`` (m/s) along the rear frame's heading psi, the front half turned by ``cmd.artic`` (rad,
        at ``grid["artic_rate"]`` rad/s) about the hinge. A rear-half point at r from O accelerates by a_O + psi''
        z x r - psi'^2 r, a front-half one at pin + d by a_O + psi'' z x pin - psi'^2 pin + (psi'' + alpha'') z x d
        - (psi' + alpha')^2 d (rear-frame axes, a_O = (V', V psi')), V' the drive line's lag's rate
        (``grid["speed_rate"]``, a causal difference without it), alpha'' the steering drive's
        (:meth:`_artic_accel`) and psi'' the derivative of the path's yaw rate through them. Returns the force (x,
        y, N) at the centre of mass and the roll, pitch and yaw moments (N m) about it of -m a of every part (and of
        each part's own yaw inertia), :func:`.loads.planar_loads`."""
        n, p = len(speed), self.params
        artic, artic_rate = cmd.artic, np.ascontiguousarray(grid["artic_rate"], float)
        speed = np.ascontiguousarray(speed, float)
        along = grid.get("speed_rate")
        if along is None:
            along = np.empty(n)
            backward(speed, h, along)
        along = np.ascontiguousarray(along, float)
        artic_accel = self._artic_accel(cmd, artic_rate, grid, h)
        # the path's yaw rate psi' = N / D as the path takes it (:mod:`.steering`), N = V sin(alpha) - lf alpha',
        # D = lr cos(alpha) + lf, and its derivative (N' - psi' D') / D from the rates above
        sin, cos = np.sin(artic), np.cos(artic)
        across = p.lr * cos + p.lf
        turn = (speed * sin - p.lf * artic_rate) / across
        turn_rate = (
            along * sin + speed * cos * artic_rate - p.lf * artic_accel + turn * p.lr * sin * artic_rate
        ) / across
        origin = np.array(p.rear_frame_origin[:2]) - np.array(p.com[:2])  # O from the home centre of mass (m)
        out = np.empty((5, n))
        planar_loads(props["rows"], TURNS, props["masses"], artic_rate, turn, turn_rate,
                     artic_accel, speed, along, origin[0], origin[1], *self.mass_model.pin, out)  # fmt: skip
        return out[:2], out[2], out[3], out[4]

    def _artic_accel(self, cmd: Kinematics, artic_rate: np.ndarray, grid: dict, h: float) -> np.ndarray:
        """The articulation's acceleration (rad/s^2) on the grid (step ``h`` s): the steering drive's lag tau pulls
        its rate alpha' = (r - alpha) / tau toward the request's, alpha'' = (r' - alpha') / tau, r' the request's
        rate-limited slope into each stage (from the last stretch's request before the first, the start's, or
        the run's start at rest); a causal difference of ``artic_rate`` where there is no lag or no request."""
        tau = self.params.drives.steer_lag
        if cmd.request is None or not tau > 0:
            accel = np.empty(len(artic_rate))
            backward(artic_rate, h, accel)
            return accel
        start = (grid.get("start") or {}).get("kinematics", Start())
        slope = np.diff(cmd.request, prepend=start.request) / h
        return (slope - artic_rate) / tau

    def _implement_accelerations(self, cmd, link, h) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Accelerations (x, z, m/s^2, front frame) of the implement's and payload's points from the cylinder
        accelerations through the linkage's derivatives (velocity-squared terms neglected, as seed 000's loads)."""
        n = len(cmd.artic)
        rate, a_lift, a_tilt = np.empty(n), np.empty(n), np.empty(n)
        backward(np.ascontiguousarray(cmd.lift_length, float), h, rate)
        backward(rate, h, a_lift)
        backward(np.ascontiguousarray(cmd.tilt_length, float), h, rate)
        backward(rate, h, a_tilt)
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
        rest = self._hub_rest
        rise = z0 + tilt_height(roll, pitch, (*local, 0.0)) - rest[0] - tilt_height(*rest[1:3], (*local, 0.0))
        return rise, roll, pitch

    def _chassis_signals(self, x: np.ndarray, artic: np.ndarray, shift: tuple, hubs: dict) -> dict[str, np.ndarray]:
        """Rear-frame heave (its centre of mass), roll and pitch, and the axle's roll, from equilibrium, all from
        the wheel centres' heights (:meth:`_hub_pose`)."""
        z0, roll, pitch, axle = self._hub_pose(artic, hubs)
        r0, rest = self._hub_rest, self.mass_model.rear_frame_com
        heave = z0 + tilt_height(roll, pitch, rest) - r0[0] - tilt_height(r0[1], r0[2], rest)
        return {"heave": heave, "roll": roll - r0[1], "pitch": pitch - r0[2], "axle_roll": axle - r0[3]}

    def _hub_pose(self, artic: np.ndarray, hubs: dict) -> tuple[np.ndarray, ...]:
        """The rear frame's pose from the four wheel centres' heights, as the full model's joints make it: the rear
        frame Ry(pitch) Rx(roll) (yaw aside) stands on the rear axle's pivot (its origin) and, through the vertical
        articulation hinge, on the front axle (the front wheel centres turned by alpha about the pin); the rear
        wheel centres sit on the axle, rolled by the axle angle about the frame's x axis through the pivot. Returns
        the pivot's height (m, above the ground datum), roll, pitch and axle roll (rad), absolute; ``hubs``: each
        wheel centre's height from equilibrium (m), on the ground R - compression at equilibrium. Three fixed-point
        passes (the wheel centres' heights from the pivot, zero in the built-in MJCF, enter through cos terms)."""
        cached = self._hub_cache
        if cached is not None and cached[0] is artic and cached[1] is hubs:  # the signals' and the poses' call
            return cached[2]
        pose = self._solve_hub_pose(artic, hubs)
        self._hub_cache = (artic, hubs, pose)
        return pose

    def _solve_hub_pose(self, artic: np.ndarray, hubs: dict) -> tuple[np.ndarray, ...]:
        """:meth:`_hub_pose`, computed (:func:`.pipeline.hub_pose`)."""
        p, g = self.params, self._hub_geometry
        n = len(artic)
        z = np.empty((len(WHEELS), n))
        for k, w in enumerate(WHEELS):
            z[k] = p.tyre_radius[w] - self.compression[w] + np.broadcast_to(hubs[w], (n,))
        geometry = np.array([[*g["fl"]], [*g["fr"]], [*g["pin"], 0.0], [*g["rl"]], [*g["rr"]]], float)
        out = np.empty((4, n))
        hub_pose(np.ascontiguousarray(artic, float), z, geometry, out)
        return out[0], out[1], out[2], out[3]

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
