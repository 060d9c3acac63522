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
  machine's and its wheels' spin inertia (:func:`.pipeline.drives`): articulating slows the front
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
  (:func:`.pipeline.hub_pose`), not from the integrals of the chassis rates (no pose once the levers move).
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
from .loads import lag as _lag
from .loads import mass_properties
from .model import RIGID_CONTACT, ReducedLoader
from .params import LoaderParams, _inertia_about, _Parts, _subtree
from .pipeline import TURNS, Pipeline, hub_pose, parts
from .steering import path, road

TYRE_JOINT = "tyre_{axis}_{wheel}"  # the full model's tyre springs along the hub's axes (slide, stiffness/damping)
AXES = ("v", "u", "s", "wx", "wy", "wz")  # chassis junctions: heave, surge, sway, roll, pitch, yaw
TILT = ("wx", "wy")  # roll and pitch: coupled through the product of inertia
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
        link, held = self._rest(params)
        home = self._mass_rows(params, np.zeros(1), link, held)
        self._home = {k: float(home[j, 0]) for j, k in ((0, "mass"), (4, "jx"), (5, "jy"), (6, "jz"))}
        origin = np.array(params.rear_frame_origin)  # the axle pivot, the rear frame's origin (m, world, qpos0)
        com = np.array(params.com)
        geometry = {w: (ax + com[0] - origin[0], ay + com[1] - origin[1], params.wheel_z[w] - origin[2])
                    for w, (ax, ay) in params.anchors.items()}  # fmt: skip
        geometry["pin"] = (
            self.mass_model.pin[0] + com[0] - origin[0],
            self.mass_model.pin[1] + com[1] - origin[1],
            0.0,
        )
        # the rows of :func:`.pipeline.hub_pose`'s geometry: fl, fr, the pin, rl, rr
        self._hub_geometry = np.array([geometry[k] for k in ("fl", "fr", "pin", "rl", "rr")], float)
        self._pipeline: Pipeline | None = None  # the compiled stage-input pipeline, once used
        super().__init__(params, bumps)
        self._pipeline = None
        self._hub_rest = tuple(float(v[0]) for v in self._solve_hub_pose(np.zeros(1), dict.fromkeys(WHEELS, 0.0)))

    @classmethod
    def from_mjcf(cls, path=None, bumps=()) -> ExtendedLoader:
        params = LoaderParams.from_mjcf(path)
        return cls(params, bumps, MassModel.from_mjcf(params.path))

    def _graph(self):
        return build_extended_graph(self.params, self.mass_model, self._home, flanks=bool(len(self.profiles.x)))

    def _mass_rows(self, p: LoaderParams, artic: np.ndarray, link: np.ndarray, held: np.ndarray) -> np.ndarray:
        """The rows of :func:`.loads.mass_properties` on a grid (mass kg, centre of mass m from the home one, the
        inertias kg m^2, per part its centre and own yaw inertia) at articulation ``artic`` (rad) with the linkage
        rows ``link`` and the payload ``held``: the parts of :func:`.pipeline.parts`."""
        mm, n = self.mass_model, len(artic)
        points, masses, rows = np.empty((4, 3, n)), np.empty((4, n)), np.empty((24, n))
        parts(np.ascontiguousarray(link, float), p.payload_mass * held.astype(float), *p.front_origin,
              p.linkage.boom_mass + p.linkage.bucket_mass, np.array([mm.rear.com, mm.front.com], float),
              np.array([mm.rear.mass, mm.front.mass], float), points, masses)  # fmt: skip
        mass_properties(np.ascontiguousarray(artic, float), points, TURNS, masses, self._inertias, mm.pin[0], mm.pin[1],
                        p.axle.inertia, rows)  # fmt: skip
        return rows

    @staticmethod
    def _rest(p: LoaderParams) -> tuple[np.ndarray, np.ndarray]:
        """The home pose's linkage rows (POSE then RATES) and the payload held, one sample."""
        lk = p.linkage
        link = lk.solve_with_rates(np.array([lk.lift_length0]), np.array([lk.tilt_length0]))
        return link, np.ones(1, bool)

    def _home_inputs(self) -> dict[str, float]:
        lk = self.params.linkage
        link, _, _ = self._linkage(np.array([lk.lift_length0]), np.array([lk.tilt_length0]), np.ones(1, bool))
        self._pipeline = Pipeline(self)  # made again once the equilibrium (and the travel ratio) is known
        return self._pipeline.home(link)

    def _bump_passes(self, target, tau, damping, speed, artic, turning, h: float, start: dict, grid: dict):
        """On bumps, the path's speed V (m/s, the rear axle's centre) and its rate (m/s^2) with the flanks' fore-aft
        force (:meth:`_flank_force`) in the drive line's lag of :func:`.pipeline.drives` (its ``target`` speed,
        time constant ``tau`` s and ``damping`` N s/m on the stage grid, step ``h`` s, from its ``speed``): two
        fixed-point passes, each on the path (:func:`.steering.path`, the articulation ``artic`` rad and its rate
        ``turning`` rad/s) of the speed before it. A step interface's stretch starts where the last one's values
        were (``start["passes"]``: each pass's path, road and speed); ``grid`` keeps them (``passes``) and the
        first pass's speed (``first_speed``)."""
        p = self.params
        passes = start.get("passes") or ({}, {})
        grid["first_speed"], grid["passes"] = speed.copy(), []  # (``speed`` is the kernel's row, written over)
        rate = (target - speed) / tau
        for before in passes:
            track = path(p, speed, artic, turning, h, before.get("path"))
            wheels, height = self._flank_force(track, speed, h, before.get("road"))
            flank = sum(wheels.values())
            speed = _lag(target + flank / damping, tau, h, before.get("speed", math.nan))
            rate = (target + flank / damping - speed) / tau
            grid["passes"].append({"track": track, "height": height, "speed": speed})
        return speed, rate

    def _flank_force(self, track, speed: np.ndarray, h: float, before: dict | None = None) -> tuple[dict, dict]:
        """Fore-aft force (N, forward +) of the bump flanks on each wheel along ``track`` at the path's ``speed``
        (m/s), as the path's passes take it: the tyre's static load times the slope s of its effective road along
        the travel, against the travel (the horizontal part of the resting sphere's normal force), and the drag of
        its axle's drive line (half of its c + b, the open differential's share) on the wheel spinning sqrt(1 + s^2)
        faster as it rolls along the slope (:func:`.pipeline.inputs`); with the effective roads (m) it takes.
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
        """The compiled pipeline (:mod:`.pipeline`, one call a stretch on flat ground)."""
        if self._pipeline is None:
            self._pipeline = Pipeline(self)
        return self._pipeline.rows(u, h, grid)

    def _signals_at(self, t, x, y, grid: dict, ends: np.ndarray, poses: bool = True):
        """The compiled signals of a stretch (:meth:`.pipeline.Pipeline.signals`)."""
        return self._pipeline.signals(t, y, grid, ends, poses)

    def _solve_hub_pose(self, artic: np.ndarray, hubs: dict) -> tuple[np.ndarray, ...]:
        """The rear frame's pose from the four wheel centres' heights, as the full model's joints make it
        (:func:`.pipeline.hub_pose`): the pivot's height (m, above the ground datum), roll, pitch and axle roll
        (rad), absolute; ``hubs``: each wheel centre's height from equilibrium (m)."""
        p = self.params
        n = len(artic)
        z = np.empty((len(WHEELS), n))
        for k, w in enumerate(WHEELS):
            z[k] = p.tyre_radius[w] - self.compression[w] + np.broadcast_to(hubs[w], (n,))
        out = np.empty((4, n))
        hub_pose(np.ascontiguousarray(artic, float), z, self._hub_geometry, out)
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
