"""The extended reduced loader's stage-input pipeline and signals, compiled: one kernel call a stretch.

:func:`stretch` computes, on a stretch of the RK4 stage grid (step ``h`` s), the extended variant's bond-graph
inputs in one compiled call: the operator law and the drives (:func:`.operator.kinematics`), the loaded linkage
(:meth:`.linkage.Linkage.loaded`), the path's articulation rate (:meth:`~.model.ReducedLoader._turning`), the drive
line's lag on the path (:func:`drives`), the path (:func:`.steering.path`) and the graph's inputs (:func:`inputs`:
the pose-dependent mass properties, the planar d'Alembert loads, the treads' and the implement's loads), written
straight into the graph's input rows (a row a stage, the system's input order). On bumps the same kernels run with
the bump-only pieces between them: :func:`drives`, the path's passes through the flanks' static force
(:meth:`.extended.ExtendedLoader._bump_passes`), the path, the effective roads (:func:`.steering.road`), then
:func:`inputs` with the roads' rates and heights (the flanks' slopes and levers). :func:`span_signals` gives the
signals and poses of a stretch's samples. tests/test_loader_step_pipeline.py checks every value against the numpy
pipeline kept there as the independent reference (the values agree to round-off: the transcendental functions are
LLVM's, not numpy's).

A stretch's cost is then one call's dispatch and its arithmetic, not ~150 numpy calls: what lets the step interface
prepare a stretch well inside a 1 kHz period (issue 15) and a whole run's inputs cost little beside its loop.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from numba import njit

from bondbench.mjcf.loader.names import SIGNALS
from bondbench.mjcf.loader.operator import _operate, _Step
from bondbench.mjcf.names import WHEELS, names_of
from bondbench.mjcf.terrain import terrain_height

from .linkage import POSE, RATES, _loaded
from .loads import backward, lag, mass_properties, planar_loads
from .model import RIGID_CONTACT
from .operator import Kinematics, _gain, follow
from .steering import Path2D, _integrate, road

# the kernel's outputs, the extended graph's inputs (each written to its column of the system's input rows)
OUTPUTS = (
    "scale_mass", "scale_jz", "weight", "tilt_wx_wx", "tilt_wx_wy", "tilt_wy_wx", "tilt_wy_wy",
    "drive_slip_front", "axle_speed_front", "drive_slip_rear", "axle_speed_rear",
    "lever_x_fl", "lever_y_fl", "road_rate_fl", "lever_x_fr", "lever_y_fr", "road_rate_fr",
    "lever_x_rl", "lever_y_rl", "road_rate_rl", "lever_x_rr", "lever_y_rr", "road_rate_rr",
    "roll_drop_front", "roll_drop_rear", "lat_front_u", "lat_front_s", "lat_front_wx", "lat_front_wy", "lat_front_wz",
    "lat_rear_wx", "lat_rear_wz", "long_front_u", "long_front_s", "long_front_wx", "long_front_wy", "long_front_wz",
    "long_rear_wy", "long_rear_wz", "surge_force", "sway_force", "tread_force_front", "tread_force_rear",
    "roll_moment", "pitch_moment", "yaw_moment",
)  # fmt: skip
# then the bump flanks' inputs (a graph on bumps only): each wheel's road slope and its rate along the heading, the
# levers of the pitch rate (and the front wheels' of the roll rate) at the tread sphere's centre
FLANKS = (*(f"slope_{w}" for w in WHEELS), *(f"curve_{w}" for w in WHEELS), *(f"fore_{w}_wy" for w in WHEELS),
          "fore_fl_wx", "fore_fr_wx")  # fmt: skip
# where a stretch starts (a float array): the articulation request one stage before (rad), the lagged articulation,
# each piston's extension and its lagged extension at the first stage (rad, m; NaN: the command), the articulation
# two and one stages before (rad; NaN: none), the path's start x, y (m), yaw (rad), the path speed there (m/s; NaN:
# its target) and the payload's release jump of the centre of mass (x, y, z, m; NaN: not yet known)
START = ("request", "artic", "lift_extension", "lift", "tilt_extension", "tilt", "artic_earlier", "artic_last",
         "x", "y", "yaw", "speed", "jump_x", "jump_y", "jump_z")  # fmt: skip
# the stretch's kinematics kept for the signals and the next stretch's start (rows of the kernel's ``kin``)
# and what :func:`inputs` reads of :func:`drives` (the lag's target, time constant and damping, the commanded speed,
# the front axle's speed ratios, its slowing by the articulation's rate, the articulation's cosine and sine, the
# payload's mass held)
KIN = ("artic", "request", "lift_extension", "tilt_extension", "lift", "tilt", "lift_length", "tilt_length", "turning",
       "artic_rate", "speed", "speed_rate", "com_x", "com_y", "com_z", "jump_x", "jump_y", "jump_z", "target", "tau",
       "damping", "commanded", "ratio", "ratio_cmd", "slow", "cos", "sin", "payload_mass")  # fmt: skip
_K = IntEnum("_K", {name: k for k, name in enumerate(KIN)})  # the rows by name, in the kernels too
SIGNAL_NAMES = tuple(names_of(SIGNALS))
BODIES = ("rear_frame", *(f"wheel_{w}" for w in WHEELS))  # the poses' bodies, :meth:`~.model.ReducedLoader._poses`
_LINK = len(POSE) + len(RATES)
TURNS = np.array([0, 1, 1, 1], np.int64)  # the rigid parts (rear group, front group, implement, payload): front half?


class C(IntEnum):
    """Where the kernel's numbers sit in its constants array (:meth:`Pipeline.constants`): the per-stage gains
    of the drives' lags (-1: none), the steering lag (s), the strokes (m), the cylinders' qpos0 lengths (m) and
    stiffness (N/m), the loaded lengths' stops (m), payload and implement mass (kg), gravity (m/s^2), the travel
    ratio, lr and lf (m), half track (m), the drive lines' damping and the spin damping and inertia at the
    contacts (front and rear, N s/m, kg), the total spin inertia (kg), the home mass (kg) and inertias jx, jy, jz
    (kg m^2), the axle's inertia (kg m^2), the hinge (x, y from the home centre of mass, m), the front frame's
    origin (m), the home centre of mass's height (m), the front tyre's radius (m), the rear frame's origin (m,
    world), the rear axle's centre from the home centre of mass (m) and the operator law's numbers
    (:class:`~bondbench.mjcf.loader.operator.Operator`)."""

    steer_gain = 0
    lift_gain = 1
    tilt_gain = 2
    steer_lag = 3
    lift_low = 4
    lift_high = 5
    tilt_low = 6
    tilt_high = 7
    lift_length0 = 8
    tilt_length0 = 9
    lift_stiffness = 10
    tilt_stiffness = 11
    lift_stop_low = 12
    lift_stop_high = 13
    tilt_stop_low = 14
    tilt_stop_high = 15
    payload_mass = 16
    implement_mass = 17
    gravity = 18
    travel_ratio = 19
    lr = 20
    lf = 21
    half_track = 22
    drive_front = 23
    drive_rear = 24
    spin_damping_front = 25
    spin_damping_rear = 26
    spin_mass_front = 27
    spin_mass_rear = 28
    spin_mass = 29
    home_mass = 30
    home_jx = 31
    home_jy = 32
    home_jz = 33
    axle_inertia = 34
    pin_x = 35
    pin_y = 36
    front_x = 37
    front_y = 38
    front_z = 39
    com_height = 40
    front_radius = 41
    origin_x = 42
    origin_y = 43
    origin_z = 44
    axle_x = 45
    axle_y = 46
    op_steer_gain = 47
    artic_limit = 48
    steer_rate = 49
    lift_speed = 50
    tilt_speed = 51
    k_load = 52
    op_payload_mass = 53
    rated_mass = 54


class Pipeline:
    """The compiled pipeline of one extended loader ``model`` (built once; see
    :meth:`.extended.ExtendedLoader._stage_rows`): its constants, the arrays the kernel reads and each output's
    column in the system's inputs."""

    def __init__(self, model) -> None:
        self.model = m = model
        p, mm, home = m.params, m.mass_model, m._home
        lk, op, drives = p.linkage, p.operator, p.drives
        inputs = m.system.inputs
        self.flanks = bool(len(m.profiles.x))
        if sorted(inputs) != sorted(OUTPUTS + (FLANKS if self.flanks else ())):
            raise ValueError(f"the compiled pipeline's outputs are not the graph's inputs ({sorted(inputs)})")
        self.columns = np.array([inputs.index(k) if k in inputs else -1 for k in OUTPUTS + FLANKS], np.int64)
        self.radii = np.array([p.tyre_radius[w] for w in WHEELS], float)
        self.width = len(inputs)
        self.geometry = lk.geometry
        self.anchors = np.array([p.anchors[w] for w in WHEELS], float)
        self.fixed = np.array([mm.rear.com, mm.front.com], float)
        self.group_masses = np.array([mm.rear.mass, mm.front.mass], float)
        self.inertias = m._inertias
        self._h = math.nan
        self._constants = np.empty(len(C))
        self._signal_constants: tuple | None = None
        base = dict(
            steer_lag=drives.steer_lag,
            lift_low=op.lift_stroke[0], lift_high=op.lift_stroke[1], tilt_low=op.tilt_stroke[0],
            tilt_high=op.tilt_stroke[1], lift_length0=lk.lift_length0, tilt_length0=lk.tilt_length0,
            lift_stiffness=drives.lift_stiffness, tilt_stiffness=drives.tilt_stiffness,
            lift_stop_low=m._lift_stops[0], lift_stop_high=m._lift_stops[1], tilt_stop_low=m._tilt_stops[0],
            tilt_stop_high=m._tilt_stops[1], payload_mass=p.payload_mass, implement_mass=m._implement_mass,
            gravity=p.gravity, lr=p.lr, lf=p.lf, half_track=p.track,
            drive_front=mm.drive_damping["front"], drive_rear=mm.drive_damping["rear"],
            spin_damping_front=mm.spin["front"][1], spin_damping_rear=mm.spin["rear"][1],
            spin_mass_front=mm.spin["front"][0], spin_mass_rear=mm.spin["rear"][0],
            spin_mass=sum(j for j, _ in mm.spin.values()), home_mass=home["mass"], home_jx=home["jx"],
            home_jy=home["jy"], home_jz=home["jz"], axle_inertia=p.axle.inertia, pin_x=mm.pin[0], pin_y=mm.pin[1],
            front_x=p.front_origin[0], front_y=p.front_origin[1], front_z=p.front_origin[2], com_height=p.com[2],
            front_radius=p.tyre_radius["fl"],
            op_steer_gain=op.steer_gain, artic_limit=op.artic_limit, steer_rate=op.steer_rate,
            lift_speed=op.lift_speed, tilt_speed=op.tilt_speed, k_load=op.k_load, op_payload_mass=op.payload_mass,
            rated_mass=op.payload_rated_mass, origin_x=p.rear_frame_origin[0], origin_y=p.rear_frame_origin[1],
            origin_z=p.rear_frame_origin[2],
            axle_x=p.rear_frame_origin[0] - p.com[0], axle_y=p.rear_frame_origin[1] - p.com[1],
        )  # fmt: skip
        self._base = {k: float(v) for k, v in base.items()}

    def constants(self, h: float) -> np.ndarray:
        """The kernel's constants (indexed by :class:`C`) for a stage step ``h`` (s), kept while it stays."""
        if h != self._h:
            d = self.model.params.drives
            gains = {"steer_gain": _gain(h, d.steer_lag), "lift_gain": _gain(h, d.lift_lag),
                     "tilt_gain": _gain(h, d.tilt_lag)}  # fmt: skip
            # the travel ratio is known once the equilibrium is (the home inputs, :meth:`home`, move nothing)
            values = {**self._base, "travel_ratio": getattr(self.model, "travel_ratio", math.nan), **gains}
            self._constants = np.array([values[k.name] for k in C], float)
            self._h = h
        return self._constants

    def rows(self, u: dict[str, np.ndarray], h: float, grid: dict) -> np.ndarray:
        """The graph's input rows (a stage a row, the system's input order) on the stretch of operator inputs ``u``
        (INPUTS arrays, step ``h`` s), from ``grid["start"]`` (see :meth:`~.model.ReducedLoader._stage_inputs`);
        ``grid`` gets what that keeps in it (the signals' and the next stretch's)."""
        m = self.model
        start = grid.get("start") or {}
        begin = np.full(len(START), math.nan)
        kin0 = start.get("kinematics")
        begin[0] = kin0.request if kin0 is not None else 0.0
        if kin0 is not None:
            begin[1:6] = kin0.artic, kin0.lift_extension, kin0.lift, kin0.tilt_extension, kin0.tilt
        else:
            begin[2], begin[4] = 0.0, 0.0
        if start.get("artic_before") is not None:
            begin[6:8] = start["artic_before"]
        begin[8:11] = start["path"] if start.get("path") is not None else (*m.params.rear_frame_origin[:2], 0.0)
        begin[11] = start.get("first_speed", start.get("speed", math.nan))
        if start.get("release_jump") is not None:
            begin[12:15] = start["release_jump"]
        levers = ("steer", "speed", "lift_lever", "tilt_lever", "unload")
        steer, speed, lift, tilt, unload = (np.ascontiguousarray(u[k], float) for k in levers)
        n = len(steer)
        rows = np.empty((n, self.width))
        kin, link, lengths, track = np.empty((len(KIN), n)), np.empty((_LINK, n)), np.empty((2, n)), np.empty((11, n))
        held = np.empty(n, np.bool_)
        props = np.empty((24, n))
        c = self.constants(h)
        if not self.flanks:
            flags = stretch(steer, speed, lift, tilt, unload, h, c, self.geometry, self.anchors, self.fixed,
                            self.group_masses, self.inertias, self.radii, begin, self.columns, rows, kin, link,
                            lengths, track, held, props)  # fmt: skip
            height = dict.fromkeys(WHEELS, np.zeros(n))
        else:  # on bumps: the path's passes and the effective roads between the kernels
            flags = drives(steer, speed, lift, tilt, unload, h, c, self.geometry, begin, kin, link, lengths, held)
            k = _K
            if flags & 1:
                kin[k.speed], kin[k.speed_rate] = m._bump_passes(kin[k.target], kin[k.tau], kin[k.damping],
                                                                 kin[k.speed], kin[k.artic], kin[k.turning], h,
                                                                 start, grid)  # fmt: skip
            _integrate(kin[k.speed], kin[k.artic], kin[k.turning], h, m.params.lr, m.params.lf, m.params.track,
                       begin[8], begin[9], begin[10], track)  # fmt: skip
            height, rate = road(m.profiles, _path2d(track), h, m.params.tyre_radius, RIGID_CONTACT, start.get("road"))
            flags |= inputs(h, c, self.anchors, self.fixed, self.group_masses, self.inertias, self.radii, begin,
                            self.columns, rows, kin, link, held, props, np.array([rate[w] for w in WHEELS]),
                            np.array([height[w] for w in WHEELS]), True)  # fmt: skip
        k = _K
        extension, followed = (kin[k.lift_extension], kin[k.tilt_extension]), (kin[k.lift], kin[k.tilt])
        cmd = Kinematics(kin[k.artic], kin[k.lift_length], kin[k.tilt_length], held, kin[k.request], extension,
                         followed)  # fmt: skip
        grid.update(cmd=cmd, link=link, lift=lengths[0], tilt=lengths[1], track=_path2d(track), height=height,
                    speed=kin[k.speed], turning=kin[k.turning], artic_rate=kin[k.artic_rate],
                    com=kin[k.com_x : k.com_z + 1].T, jump=kin[k.jump_x : k.jump_z + 1].T)  # fmt: skip
        grid["compiled"] = (kin, link, lengths, track)  # what :meth:`signals` reads
        if flags & 1:  # the drive line's lag ran (every c > 0)
            grid["speed_rate"] = kin[k.speed_rate]
        if flags & 2:  # the payload released on the stretch
            grid["release_jump"] = begin[12:15].copy()
        return rows

    def home(self, link: np.ndarray) -> dict[str, float]:
        """The graph's inputs at rest in the home pose (the loaded linkage's rows ``link`` there, one sample; the
        payload held, every rate zero, the stage step 1 s)."""
        kin = np.zeros((len(KIN), 1))
        k = _K
        linkage = self.model.params.linkage
        kin[k.lift_length], kin[k.tilt_length] = linkage.lift_length0, linkage.tilt_length0
        kin[k.ratio], kin[k.ratio_cmd], kin[k.cos] = 1.0, 1.0, 1.0
        kin[k.payload_mass] = self.model.params.payload_mass
        begin = np.full(len(START), math.nan)
        begin[0] = 0.0
        rows = np.empty((1, self.width))
        zero = np.zeros((4, 1))
        inputs(1.0, self.constants(1.0), self.anchors, self.fixed, self.group_masses, self.inertias, self.radii,
               begin, self.columns, rows, kin, link, np.ones(1, np.bool_), np.empty((24, 1)), zero, zero,
               self.flanks)  # fmt: skip
        names = self.model.system.inputs
        return {name: float(rows[0, j]) for j, name in enumerate(names)}

    def signals(self, t: np.ndarray, y: np.ndarray, grid: dict, ends: np.ndarray, poses: bool):
        """Every signal of SIGNALS (name -> array) and the poses (body -> (n, 7); none unless ``poses``: {}) at the
        stages ``ends`` of a stretch made by :meth:`rows` (``grid``), the samples at times ``t`` (s) with the
        outputs ``y`` (a row each): what :meth:`~.model.ReducedLoader._signals` gives there, in one call
        (:func:`span_signals`)."""
        kin, link, lengths, track = grid["compiled"]
        if self._signal_constants is None:
            self._signal_constants = self._signal_arrays()
        n = len(ends)
        sig, bodies = np.empty((len(SIGNAL_NAMES), n)), np.empty((len(BODIES), n if poses else 0, 7))
        ends = np.ascontiguousarray(ends, np.int64)
        m = self.model
        if self.flanks:  # the terrain under the wheels and their effective roads at the samples
            ground = np.array([terrain_height(m.bumps, track[3 + 2 * j, ends], track[4 + 2 * j, ends])
                               for j in range(len(WHEELS))])  # fmt: skip
            height = np.array([grid["height"][w][ends] for w in WHEELS])
        else:
            ground = height = np.zeros((len(WHEELS), n))
        span_signals(np.ascontiguousarray(t, float), ends, np.ascontiguousarray(y), kin[_K.artic], track, link,
                     lengths, ground, height, *self._signal_constants, sig, bodies)  # fmt: skip
        return dict(zip(SIGNAL_NAMES, sig, strict=True)), (dict(zip(BODIES, bodies, strict=True)) if poses else {})

    def _signal_arrays(self) -> tuple:
        """The constants of :func:`span_signals` (see there)."""
        m = self.model
        p, out = m.params, m._out
        outputs = np.array([out[f"tyre_{w}.{k}"] for k in ("defl", "force") for w in WHEELS], np.int64)
        seat = np.array([p.tyre_radius[w] - m.compression[w] for w in WHEELS])
        r0, rest = m._hub_rest, m.mass_model.rear_frame_com
        ox, oy, oz = p.rear_frame_origin
        point = (ox - p.com[0], oy - p.com[1])
        local = (point[0] + p.com[0] - p.rear_frame_origin[0], point[1] + p.com[1] - p.rear_frame_origin[1], 0.0)
        at_rest = (float(tilt_height(r0[1], r0[2], rest)), float(tilt_height(r0[1], r0[2], local)))
        frame = np.array([*rest, at_rest[0], *local, at_rest[1], oz])
        wheel_z = np.array([p.wheel_z[w] for w in WHEELS])
        return outputs, np.ascontiguousarray(m.y_eq, float), seat, m._hub_geometry, np.array(r0, float), frame, wheel_z


def _path2d(track: np.ndarray) -> Path2D:
    """The path of a stretch's ``track`` rows (:func:`.steering._integrate`)."""
    return Path2D(track[0], track[1], track[2], {w: (track[3 + 2 * j], track[4 + 2 * j]) for j, w in enumerate(WHEELS)})


def tilt_height(roll, pitch, point: tuple[float, float, float]):
    """Height (m) of a frame ``point`` (x, y, z from the frame's origin) above the origin once the frame is
    Ry(pitch) Rx(roll) (arrays or numbers; see :func:`span_signals`)."""
    x, y, z = point
    return -np.sin(pitch) * x + np.cos(pitch) * (np.sin(roll) * y + np.cos(roll) * z)


@njit(cache=True)
def span_signals(t, ends, y, artic, track, link, lengths, ground, height, outputs, y_eq, seat, geometry, hub_rest,
                 frame, wheel_z, sig, bodies) -> None:  # fmt: skip
    """The extended loader's signals at the stages ``ends`` of a stretch (:meth:`Pipeline.signals`):
    rows of ``sig`` the SIGNALS, of ``bodies`` the BODIES' poses (none if it has no columns), from the sample
    times ``t`` (s), the outputs ``y`` (a row a sample; ``outputs`` the columns of the tyres' deflections, then of
    their forces, WHEELS order; ``y_eq`` at equilibrium), the stretch's articulation, path, linkage rows and loaded
    cylinder lengths, the terrain's height under each wheel and its effective road's (m, rows WHEELS, a column a
    sample), each tyre's seat (radius less static compression, m), the hub geometry of :func:`hub_pose`
    and its rest pose ``hub_rest``, ``frame``: the rear frame body's centre of mass (m, from its origin) and its
    tilt at rest (m), the rear frame origin's local point and its tilt at rest, and the origin's height (m), and
    the wheel centres' heights at qpos0 (m). The formulas are ``ReducedLoader._state_signals`` and ``_poses`` with
    the rear frame's pose from the wheel centres' heights (:func:`hub_pose`)."""
    n = ends.shape[0]
    z = np.empty((4, n))
    turned = np.empty(n)
    for i in range(n):
        k = ends[i]
        turned[i] = artic[k]
        sig[0, i] = t[i]
        sig[4, i], sig[5, i], sig[6, i], sig[8, i] = track[2, k], track[0, k], track[1, k], artic[k]
        sig[9, i], sig[10, i], sig[11, i], sig[12, i] = link[2, k], link[3, k], lengths[0, k], lengths[1, k]
        sig[13, i], sig[14, i] = link[4, k], link[5, k]
        for w in range(4):
            # the settled hub height above the terrain under the hub less the present one: the hub rides the
            # effective road less the spring's extra compression
            defl = y[i, outputs[w]] - y_eq[outputs[w]] + ground[w, i] - height[w, i]
            sig[15 + w, i] = defl
            sig[19 + w, i] = y[i, outputs[4 + w]]
            z[w, i] = seat[w] + (ground[w, i] - defl)
    pose = np.empty((4, n))
    hub_pose(turned, z, geometry, pose)
    rx, ry, rz, rest_tilt = frame[0], frame[1], frame[2], frame[3]
    lx, ly, lz, local_tilt, oz = frame[4], frame[5], frame[6], frame[7], frame[8]
    for i in range(n):
        z0, roll, pitch = pose[0, i], pose[1, i], pose[2, i]
        sp, cp, sr, cr = math.sin(pitch), math.cos(pitch), math.sin(roll), math.cos(roll)
        sig[1, i] = z0 + (-sp * rx + cp * (sr * ry + cr * rz)) - hub_rest[0] - rest_tilt
        sig[2, i], sig[3, i], sig[7, i] = roll - hub_rest[1], pitch - hub_rest[2], pose[3, i] - hub_rest[3]
        if bodies.shape[1] == 0:
            continue
        k = ends[i]
        yaw = track[2, k]
        rise = z0 + (-sp * lx + cp * (sr * ly + cr * lz)) - hub_rest[0] - local_tilt
        cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
        cph, sph = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
        crh, srh = math.cos(0.5 * roll), math.sin(0.5 * roll)
        b = bodies[0, i]
        b[0], b[1], b[2] = track[0, k], track[1, k], oz + rise
        b[3] = crh * cph * cy + srh * sph * sy
        b[4] = srh * cph * cy - crh * sph * sy
        b[5] = crh * sph * cy + srh * cph * sy
        b[6] = crh * cph * sy - srh * sph * cy
        for w in range(4):
            b = bodies[1 + w, i]
            heading = yaw + (artic[k] if w < 2 else 0.0)
            b[0], b[1], b[2] = track[3 + 2 * w, k], track[4 + 2 * w, k], wheel_z[w] + ground[w, i] - sig[15 + w, i]
            b[3], b[4], b[5], b[6] = math.cos(0.5 * heading), 0.0, 0.0, math.sin(0.5 * heading)


@njit(cache=True, error_model="numpy")
def stretch(steer, speed_lever, lift_lever, tilt_lever, unload, h, c, geometry, anchors, fixed, group_masses,
            inertias, radii, begin, columns, rows, kin, link, lengths, track, held, props) -> int:  # fmt: skip
    """One stretch of the pipeline on flat ground (see the module's docstring): :func:`drives`, the path
    (:func:`.steering._integrate`) and :func:`inputs` in one call, no road under the wheels. Returns their flags."""
    flags = drives(steer, speed_lever, lift_lever, tilt_lever, unload, h, c, geometry, begin, kin, link, lengths,
                   held)  # fmt: skip
    _integrate(kin[_K.speed], kin[0], kin[_K.turning], h, c[C.lr], c[C.lf], c[C.half_track], begin[8],
               begin[9], begin[10], track)  # fmt: skip
    flat = np.zeros((4, steer.shape[0]))
    return flags | inputs(h, c, anchors, fixed, group_masses, inertias, radii, begin, columns, rows, kin, link, held,
                          props, flat, flat, False)  # fmt: skip


@njit(cache=True, error_model="numpy")
def drives(steer, speed_lever, lift_lever, tilt_lever, unload, h, c, geometry, begin, kin, link, lengths,
           held) -> int:  # fmt: skip
    """The operator law, the drives, the loaded linkage and the drive line's lag on the path of a stretch: the
    levers' arrays (steer rad, speed m/s, lift and tilt -1..1, unload) on stages every ``h`` s, the constants ``c``
    (indexed by :class:`C`), the linkage's GEOMETRY record array and the START values ``begin``. Fills the KIN rows
    of ``kin`` up to the path's speed (m/s) and its rate (m/s^2; the lag's own, or a causal difference without
    it) and the lag's target (m/s), time constant (s) and damping (N s/m), the linkage rows ``link`` (POSE,
    RATES), the loaded cylinder lengths ``lengths`` (m) and ``held``. Returns 1 if the lag ran (every damping
    > 0), else 0. The lag (what :meth:`.extended.ExtendedLoader._bump_passes` continues on bumps): each axle's
    drive line is a damper c_a at its contacts and its wheels' spin damping a damper b_a to rest; the rear axle's
    command is V_c, the front one's V_c f(alpha_r) (f = (lr + lf cos) / (lf + lr cos), alpha_r the steering
    request); on the path the front axle runs at V f(alpha) - e, e = lr lf sin(alpha) alpha' / (lr cos(alpha) +
    lf), so the machine's mass M (payload while held) and its wheels' spin inertia J follow (M + J) dV/dt =
    c_r V_c - (c_r + b_r) V + f (c_f V_c f(alpha_r) - (c_f + b_f) (V f - e))."""
    n = steer.shape[0]
    flags = 0
    artic, request = kin[0], kin[1]
    lift, tilt = kin[4], kin[5]
    # the operator law and the drives (operator.kinematics)
    step = _Step(c[C.op_steer_gain], c[C.artic_limit], c[C.steer_rate] * h, begin[0], c[C.lift_speed],
                 c[C.tilt_speed], c[C.k_load], c[C.op_payload_mass], c[C.rated_mass])  # fmt: skip
    _operate(steer, lift_lever, tilt_lever, unload, step, artic, lift, tilt, held)
    lift_length, tilt_length, m_p = kin[6], kin[7], kin[_K.payload_mass]
    follow(artic, lift, tilt, h, c[C.steer_gain], c[C.lift_gain], c[C.tilt_gain], c[C.lift_low], c[C.lift_high],
           c[C.tilt_low], c[C.tilt_high], begin[1], begin[2], begin[3], begin[4], begin[5], c[C.lift_length0],
           c[C.tilt_length0], request, kin[2], kin[3], lift_length, tilt_length)  # fmt: skip
    payload = np.empty(n)
    for i in range(n):
        m_p[i] = c[C.payload_mass] * (1.0 if held[i] else 0.0)
        payload[i] = m_p[i] * c[C.gravity]
    # the loaded linkage (model._linkage) and the path's articulation rate (model._turning)
    stops = c[C.lift_stop_low], c[C.lift_stop_high], c[C.tilt_stop_low], c[C.tilt_stop_high]
    _loaded(geometry, lift_length, tilt_length, payload, c[C.gravity], c[C.lift_stiffness], c[C.tilt_stiffness],
            *stops, link, lengths)  # fmt: skip
    turning = kin[8]
    backward(artic, h, turning, begin[7], begin[6])
    # the drive line's lag on the path
    artic_rate, speed, speed_rate = kin[9], kin[10], kin[11]
    lagged = c[C.steer_lag] > 0.0
    commanded, ratio, ratio_cmd, slow = kin[_K.commanded], kin[_K.ratio], kin[_K.ratio_cmd], kin[_K.slow]
    damping, cos, sin = kin[_K.damping], kin[_K.cos], kin[_K.sin]
    cr, cf, br, bf = c[C.drive_rear], c[C.drive_front], c[C.spin_damping_rear], c[C.spin_damping_front]
    positive = True
    for i in range(n):
        artic_rate[i] = (request[i] - artic[i]) / c[C.steer_lag] if lagged else turning[i]
        cos[i], sin[i] = math.cos(artic[i]), math.sin(artic[i])
        ca, sa = cos[i], sin[i]
        ratio[i] = (c[C.lr] + c[C.lf] * ca) / (c[C.lf] + c[C.lr] * ca)
        cq = math.cos(request[i])
        ratio_cmd[i] = (c[C.lr] + c[C.lf] * cq) / (c[C.lf] + c[C.lr] * cq)
        slow[i] = c[C.lr] * c[C.lf] * sa * artic_rate[i] / (c[C.lr] * ca + c[C.lf])
        commanded[i] = c[C.travel_ratio] * speed_lever[i]
        damping[i] = cr + br + (cf + bf) * (ratio[i] * ratio[i])
        positive = positive and damping[i] > 0.0
    if positive:
        flags |= 1
        target, tau = kin[_K.target], kin[_K.tau]
        for i in range(n):
            v = commanded[i]
            target[i] = (cr * v + ratio[i] * (cf * v * ratio_cmd[i] + (cf + bf) * slow[i])) / damping[i]
            tau[i] = (c[C.home_mass] - c[C.payload_mass] * (0.0 if held[i] else 1.0) + c[C.spin_mass]) / damping[i]
        speed[:] = lag(target, tau, h, begin[11])
        for i in range(n):
            speed_rate[i] = (target[i] - speed[i]) / tau[i]
    else:
        speed[:] = commanded
        backward(speed, h, speed_rate)
    return flags


@njit(cache=True)
def parts(link, m_p, front_x, front_y, front_z, implement_mass, fixed, group_masses, points, masses) -> None:
    """The rigid parts' centres (``points``: parts, xyz, n; m from the home centre of mass, rear-frame axes, the
    front ones at alpha = 0) and masses (``masses``: parts, n; kg) of :func:`.loads.mass_properties` on a grid: the
    rear and front groups (``fixed``, ``group_masses``), the implement and the payload (``m_p`` kg held) from the
    linkage rows ``link`` (POSE) off the front frame's origin (m), the implement's mass (kg)."""
    for i in range(link.shape[1]):
        for j in range(2):
            points[j, 0, i], points[j, 1, i], points[j, 2, i] = fixed[j, 0], fixed[j, 1], fixed[j, 2]
            masses[j, i] = group_masses[j]
        points[2, 0, i], points[2, 1, i], points[2, 2, i] = (
            front_x + link[6, i],
            front_y,
            front_z + link[7, i],
        )
        points[3, 0, i], points[3, 1, i], points[3, 2, i] = (
            front_x + link[4, i],
            front_y,
            front_z + link[5, i],
        )
        masses[2, i], masses[3, i] = implement_mass, m_p[i]


@njit(cache=True, error_model="numpy")
def inputs(h, c, anchors, fixed, group_masses, inertias, radii, begin, columns, rows, kin, link, held, props, rate,
           heights, flanks) -> int:  # fmt: skip
    """The bond graph's inputs of a stretch from what :func:`drives` left in ``kin``, ``link`` and ``held``: the
    mass properties, the planar d'Alembert loads, the treads' forces, the implement's and payload's accelerations
    and, with ``flanks`` (a graph with the bump flanks' elements), the flanks' inputs from each wheel's effective
    road's rate ``rate`` (m/s) and height ``heights`` (m; WHEELS rows). ``anchors``: the wheel anchors (WHEELS
    order, x, y from the home centre of mass, m), ``fixed`` and ``group_masses``: the rear and front groups'
    centres (m) and masses (kg), ``inertias``: the parts' own, ``radii``: the tyres' (m), ``begin``: the START
    values (its release jump filled in when found). Fills ``rows`` (the graph's inputs, OUTPUTS then FLANKS in
    their ``columns``; -1: not in the graph), the centre of mass's rows of ``kin`` and the mass properties
    ``props`` (rows of :func:`.loads.mass_properties`). Returns 2 if the payload is released on the stretch."""
    n = held.shape[0]
    flags = 0
    artic, request, artic_rate = kin[0], kin[1], kin[9]
    speed, along = kin[10], kin[11]
    lift_length, tilt_length, m_p = kin[6], kin[7], kin[_K.payload_mass]
    commanded, ratio, ratio_cmd, slow = kin[_K.commanded], kin[_K.ratio], kin[_K.ratio_cmd], kin[_K.slow]
    cos, sin = kin[_K.cos], kin[_K.sin]
    lagged = c[C.steer_lag] > 0.0
    cr, cf = c[C.drive_rear], c[C.drive_front]
    axle_front, axle_rear = np.empty(n), speed
    share_r, share_f = cr / (cr + c[C.spin_damping_rear]), cf / (cf + c[C.spin_damping_front])
    for i in range(n):
        axle_front[i] = speed[i] * ratio[i] - slow[i]
    # the mass properties (the parts' centres and masses), the payload's release jump taken out of the smooth path
    points = np.empty((4, 3, n))
    masses = np.empty((4, n))
    parts(link, m_p, c[C.front_x], c[C.front_y], c[C.front_z], c[C.implement_mass], fixed, group_masses, points, masses)
    turns = TURNS
    mass_properties(artic, points, turns, masses, inertias, c[C.pin_x], c[C.pin_y], c[C.axle_inertia], props)
    released = -1
    for i in range(n):
        if not held[i]:
            released = i
            break
    jx, jy, jz = 0.0, 0.0, 0.0
    if released >= 0:
        flags |= 2
        if begin[12] != begin[12]:  # the release's sample, the payload still in
            k = released
            one_points = np.ascontiguousarray(points[:, :, k : k + 1])
            one_masses = np.ascontiguousarray(masses[:, k : k + 1])
            one_masses[3, 0] = c[C.payload_mass]
            one = np.empty((24, 1))
            mass_properties(artic[k : k + 1].copy(), one_points, turns, one_masses, inertias, c[C.pin_x], c[C.pin_y],
                            c[C.axle_inertia], one)  # fmt: skip
            begin[12], begin[13], begin[14] = one[1, 0] - props[1, k], one[2, 0] - props[2, k], one[3, 0] - props[3, k]
        jx, jy, jz = begin[12], begin[13], begin[14]
    for i in range(n):
        for a, jmp in ((0, jx), (1, jy), (2, jz)):
            com = props[1 + a, i]
            smooth = com if held[i] else com + jmp
            kin[12 + a, i] = smooth
            kin[15 + a, i] = com - smooth
    drift = np.empty(n)  # the centre of mass's vertical rate in the frame (m/s)
    backward(kin[14].copy(), h, drift)
    # the planar d'Alembert loads: the path's yaw rate psi' = N / D as the path takes it, N = V sin(alpha) -
    # lf alpha', D = lr cos(alpha) + lf, and its derivative (N' - psi' D') / D, alpha'' the steering drive's (its
    # lag pulls alpha' to the request's rate-limited slope into each stage) or a causal difference without a lag
    artic_accel = np.empty(n)
    if lagged:
        before = begin[0]
        for i in range(n):
            artic_accel[i] = ((request[i] - before) / h - artic_rate[i]) / c[C.steer_lag]
            before = request[i]
    else:
        backward(artic_rate, h, artic_accel)
    turn, turn_rate = np.empty(n), np.empty(n)
    for i in range(n):
        sa, ca = sin[i], cos[i]
        across = c[C.lr] * ca + c[C.lf]
        turn[i] = (speed[i] * sa - c[C.lf] * artic_rate[i]) / across
        turn_rate[i] = (
            along[i] * sa
            + speed[i] * ca * artic_rate[i]
            - c[C.lf] * artic_accel[i]
            + turn[i] * c[C.lr] * sa * artic_rate[i]
        ) / across
    planar = np.empty((5, n))
    planar_loads(props, turns, masses, artic_rate, turn, turn_rate, artic_accel, speed, along, c[C.axle_x], c[C.axle_y],
                 c[C.pin_x], c[C.pin_y], planar)  # fmt: skip
    # the bump flanks: each wheel's road slope along its axle's heading, its rate over its axle's speed (zero below
    # 0.05 m/s, where the rate tells no slope), and that slope's rate along the heading; a wheel rolling along its
    # road's surface spins sqrt(1 + s^2) faster for the same speed along the heading, its axle's drive (through its
    # open differential: the wheels' mean) sees that
    slope, curve = np.zeros((4, n)), np.zeros((4, n))
    rolling_front, rolling_rear = axle_front, axle_rear
    if flanks:
        bend = np.empty(n)
        for w in range(4):
            axle = axle_front if w < 2 else axle_rear
            for i in range(n):
                slope[w, i] = rate[w, i] / axle[i] if abs(axle[i]) > 0.05 else 0.0
            backward(slope[w].copy(), h, bend)
            for i in range(n):
                curve[w, i] = bend[i] / axle[i] if abs(axle[i]) > 0.05 else 0.0
        rolling_front, rolling_rear = np.empty(n), np.empty(n)
        for i in range(n):
            spin_front = math.sqrt(1.0 + slope[0, i] ** 2) + math.sqrt(1.0 + slope[1, i] ** 2)
            spin_rear = math.sqrt(1.0 + slope[2, i] ** 2) + math.sqrt(1.0 + slope[3, i] ** 2)
            rolling_front[i] = axle_front[i] * spin_front / 2
            rolling_rear[i] = axle_rear[i] * spin_rear / 2
    # the treads' force (spinning the wheels up) and the implement's and payload's accelerations in the frame
    accel_front, accel_rear = np.empty(n), np.empty(n)
    backward(np.ascontiguousarray(rolling_front), h, accel_front)
    backward(np.ascontiguousarray(rolling_rear), h, accel_rear)
    rate_lift, a_lift, a_tilt = np.empty(n), np.empty(n), np.empty(n)
    backward(lift_length, h, rate_lift)
    backward(rate_lift, h, a_lift)
    backward(tilt_length, h, rate_lift)
    backward(rate_lift, h, a_tilt)
    out = np.empty(len(columns))
    for i in range(n):
        mass, cx, cy, cz = props[0, i], props[1, i], props[2, i], props[3, i]
        pj_x, pj_y, pj_jxy = props[4, i], props[5, i], props[7, i]
        # the roll-pitch inertia [[jx, jxy], [jxy, jy]] on the principal axes: axes 1 and 2 turned by theta (tan 2
        # theta = 2 jxy / (jx - jy), axis 1 the one nearer roll) with inertias I1, I2, on I elements of the home
        # pose's jx, jy: chassis (wx, wy) = R(theta) diag(k1, k2) (core.wx, core.wy), k_i = sqrt(I_i home / I_i)
        theta = 0.0 if pj_jxy == 0.0 else 0.5 * math.atan(2.0 * pj_jxy / (pj_x - pj_y))
        ct, st = math.cos(theta), math.sin(theta)
        i1 = ct * ct * pj_x + 2.0 * st * ct * pj_jxy + st * st * pj_y
        i2 = st * st * pj_x - 2.0 * st * ct * pj_jxy + ct * ct * pj_y
        k1, k2 = math.sqrt(c[C.home_jx] / i1), math.sqrt(c[C.home_jy] / i2)
        ca, sa = cos[i], sin[i]
        out[0], out[1], out[2] = (
            math.sqrt(c[C.home_mass] / mass),
            math.sqrt(c[C.home_jz] / props[6, i]),
            mass * c[C.gravity],
        )
        out[3], out[4], out[5], out[6] = ct * k1, -st * k2, st * k1, ct * k2
        v = commanded[i]
        out[7], out[8] = axle_front[i] - v * ratio_cmd[i] * share_f, axle_front[i]
        out[9], out[10] = axle_rear[i] - v * share_r, axle_rear[i]
        if flanks:
            out[7] = out[7] + rolling_front[i] - axle_front[i]
            out[9] = out[9] + rolling_rear[i] - axle_rear[i]
        for w in range(4):
            ax, ay = anchors[w, 0], anchors[w, 1]
            if w < 2:  # a front wheel: turned about the hinge
                ax, ay = (c[C.pin_x] + ca * (ax - c[C.pin_x]) - sa * (ay - c[C.pin_y]),
                          c[C.pin_y] + sa * (ax - c[C.pin_x]) + ca * (ay - c[C.pin_y]))  # fmt: skip
            out[11 + 3 * w], out[12 + 3 * w], out[13 + 3 * w] = ax - cx, ay - cy, rate[w, i] + drift[i]
            # the flanks' levers of the pitch (and, on the front axle, roll) rates at the tread sphere's centre
            above = radii[w] + heights[w, i]
            out[46 + w], out[50 + w] = slope[w, i], curve[w, i]
            if w < 2:
                out[54 + w], out[58 + w] = ca * above, -sa * above
            else:
                out[54 + w] = above
        height = c[C.com_height] + cz
        gx, gy = 0.5 * (out[11] + out[14]), 0.5 * (out[12] + out[15])
        rx, ry = 0.5 * (out[17] + out[20]), 0.5 * (out[18] + out[21])
        out[23], out[24] = height - c[C.front_radius], height - c[C.origin_z]
        out[25], out[26], out[27], out[28], out[29] = -sa, ca, ca * height, sa * height, sa * gy + ca * gx
        out[30], out[31] = height - c[C.origin_z], rx
        out[32], out[33], out[34], out[35], out[36] = ca, sa, sa * height, -ca * height, sa * gx - ca * gy
        out[37], out[38] = -height, -ry
        surge, sway, roll, pitch, yaw = planar[0, i], planar[1, i], planar[2, i], planar[3, i], planar[4, i]
        out[41] = 0.0 - c[C.spin_mass_front] * accel_front[i]
        out[42] = 0.0 - c[C.spin_mass_rear] * accel_rear[i]
        for r, row, mk in ((10, 16, c[C.implement_mass]), (8, 20, m_p[i])):  # the implement, then the payload
            ax = link[r, i] * a_lift[i] + link[r + 4, i] * a_tilt[i]
            az = link[r + 1, i] * a_lift[i] + link[r + 5, i] * a_tilt[i]
            dx, dy, dz = props[row, i] - cx, props[row + 1, i] - cy, props[row + 2, i] - cz
            fx, fy, fz = -mk * ca * ax, -mk * sa * ax, -mk * az
            surge, sway = surge + fx, sway + fy
            roll = roll + dy * fz - dz * fy
            pitch = pitch + dz * fx - dx * fz
            yaw = yaw + dx * fy - dy * fx
        out[39], out[40], out[43], out[44], out[45] = surge, sway, roll, pitch, yaw
        for j in range(columns.shape[0]):
            if columns[j] >= 0:
                rows[i, columns[j]] = out[j]
    return flags


@njit(cache=True)
def hub_pose(artic, z, geometry, out) -> None:  # pragma: no cover - compiled
    """Per sample, the rear frame's pose from the wheel centres' heights: rows of ``z`` the wheel centres' heights (m;
    WHEELS order), rows of ``geometry`` fl, fr, the pin, rl, rr (x, y, z from the rear frame's origin at qpos0,
    m); rows of ``out`` the pivot's height (m), roll, pitch and axle roll (rad). Three fixed-point passes."""
    px, py = geometry[2, 0], geometry[2, 1]
    half = 0.5 * (geometry[3, 1] - geometry[4, 1])
    rear_x, rear_z = 0.5 * (geometry[3, 0] + geometry[4, 0]), 0.5 * (geometry[3, 2] + geometry[4, 2])
    hl, hr = geometry[0, 2], geometry[1, 2]
    for i in range(artic.shape[0]):
        c, s = math.cos(artic[i]), math.sin(artic[i])
        dxl, dyl = geometry[0, 0] - px, geometry[0, 1] - py
        dxr, dyr = geometry[1, 0] - px, geometry[1, 1] - py
        xl, yl = px + c * dxl - s * dyl, py + s * dxl + c * dyl
        xr, yr = px + c * dxr - s * dyr, py + s * dxr + c * dyr
        zl, zr, zrl, zrr = z[0, i], z[1, i], z[2, i], z[3, i]
        roll, pitch, axle, z0 = 0.0, 0.0, 0.0, 0.0
        det = -xl * yr + xr * yl
        for _ in range(3):
            cp = math.cos(pitch)
            z0 = 0.5 * (zrl + zrr) + math.sin(pitch) * rear_x - cp * math.cos(roll + axle) * rear_z
            # z_w - z0 - cos(pitch) cos(roll) z_w0 = -x_w sin(pitch) + y_w cos(pitch) sin(roll), w = fl, fr
            bl = zl - z0 - cp * math.cos(roll) * hl
            br = zr - z0 - cp * math.cos(roll) * hr
            pitch = math.asin(min(max((bl * yr - br * yl) / det, -1.0), 1.0))
            roll = math.asin(min(max((-xl * br + xr * bl) / det / math.cos(pitch), -1.0), 1.0))
            axle = math.asin(min(max((zrl - zrr) / (2.0 * half * math.cos(pitch)), -1.0), 1.0)) - roll
        out[0, i], out[1, i], out[2, i], out[3, i] = z0, roll, pitch, axle
