"""The reduced wheel loader of seed 000 (Romero et al.) as a bond graph, every number from the loader MJCF.

One rigid chassis (heave, roll, pitch) on four tyres, the wheel anchors repositioned by the articulation angle
(Table I), the oscillating rear axle as opposite rear deflections, and the bucket handled without mechanism
dynamics: the operator model gives the articulation and the cylinder lengths, the planar linkage is solved
kinematically and the payload's weight enters the chassis at the load point (Fig. 18) until it is released.
Planar motion (x, y, yaw) follows from articulated-steering kinematics and the commanded speed; the d'Alembert
forces of that prescribed motion and of the implement's enter as effort sources. Each tyre rides the effective
road of a sphere of its radius on the terrain (``loader_envelope``). The kinematics are evaluated once per run
on the integrator's stage grid and fed to the compiled bond graph as inputs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import LOADER_INPUTS, WHEELS, evaluate_inputs, signal_names
from bondbench.mjcf.results import RunStats, SimResult
from bondbench.mjcf.terrain import Bump, terrain_height

from .bondgraph import System
from .loader_envelope import Profiles
from .loader_graph import build_graph, table_one
from .loader_operator import commands
from .loader_params import LoaderParams
from .loader_path import path, road

DT_MAX = 0.01  # s: RK4 step; the fastest pole (axle limit, ~200 1/s) allows 13 ms; 0.3 % from a 2.5 ms run
LINKAGE_EVERY = 8  # samples of changing cylinder lengths between exact linkage solutions
JACOBIAN_STEP = 1e-4  # m of cylinder length: central differences of the load and implement points
POINTS = ("load_x", "load_z", "implement_x", "implement_z")  # front-frame points that move with the cylinders
Inputs = Callable[[np.ndarray], dict[str, np.ndarray]]


class ReducedLoader:
    """The reduced loader: compiled bond graph at static equilibrium, with the operator and path kinematics."""

    def __init__(self, params: LoaderParams, bumps: Sequence[Bump] = ()) -> None:
        self.params = params
        self.bumps = tuple(bumps)
        self.profiles = Profiles.of(self.bumps)
        self.system = System(build_graph(params))
        self._out = {n: j for j, n in enumerate(self.system.outputs)}
        self._state = {n: j for j, n in enumerate(self.system.state_names)}
        lk = params.linkage
        home = self._linkage(np.array([lk.lift_length0]), np.array([lk.tilt_length0]), np.ones(1, bool))
        self.u_home = self.system.input_vector(self._linkage_inputs(np.zeros(1), home, np.ones(1, bool), index=0))
        self.x_eq = self._equilibrium()
        self.y_eq = self.system.output_values(self.x_eq, self.u_home)
        self.compression = {w: float(self.y_eq[self._out[f"tyre_{w}.defl"]]) for w in WHEELS}
        # the drives turn the wheels at speed / loaded radius (README "Operator model"); a sphere in contact rolls
        # on the point half-way down its penetration: the machine travels this much faster than commanded
        radius = np.array([params.tyre_radius[w] for w in WHEELS])
        depth = np.array([self.compression[w] for w in WHEELS])
        self.travel_ratio = float(np.mean(radius - 0.5 * depth) / np.mean(radius - depth))

    @classmethod
    def from_mjcf(cls, path: str | Path | None = None, bumps: Sequence[Bump] = ()) -> ReducedLoader:
        """Build from a loader MJCF (default: the built-in ``mjcf/loader/scene.xml``) on terrain ``bumps``."""
        return cls(LoaderParams.from_mjcf(path), bumps)

    # --- structure and statics ---------------------------------------------------------------------
    def counts(self) -> dict[str, int]:
        """States (I momenta, C displacements), sensors, equations and RHS operations of the bond graph."""
        return self.system.counts()

    def anchors(self, alpha: float) -> dict[str, tuple[float, float]]:
        """Table I: wheel anchor (x, y) from the centre of mass (m, chassis axes) at articulation ``alpha`` (rad)."""
        out = {}
        for w, anchor in self.params.anchors.items():
            t = table_one(anchor)
            turn = t["beta"] + t["sy"] * 0.5 * alpha
            out[w] = (t["sx"] * t["d"] * math.cos(turn), t["sy"] * t["d"] * math.sin(turn))
        return out

    def static(self) -> dict[str, float]:
        """Static tyre loads ``tyre_load_*`` (N) and compressions ``tyre_compression_*`` (m), payload held."""
        out = {f"tyre_load_{w}": float(self.y_eq[self._out[f"tyre_{w}.force"]]) for w in WHEELS}
        out.update({f"tyre_compression_{w}": float(self.y_eq[self._out[f"tyre_{w}.defl"]]) for w in WHEELS})
        return out

    def _equilibrium(self) -> np.ndarray:
        """Static equilibrium, payload held in the home pose, with the roll, pitch and axle sensors set to the
        orientation the tyre compressions give (the weights' lever arms depend on it)."""
        ne = self.system.n_energy
        x = self.system.equilibrium(self.u_home)
        for _ in range(3):  # the lever arms hardly depend on the orientation: a few fixed-point passes
            start = self._orient(x)
            start[:ne] = 0.0  # Newton from rest again, so its tolerance stays relative to the weights
            x = self.system.equilibrium(self.u_home, start)
        return self._orient(x)

    def _orient(self, x: np.ndarray) -> np.ndarray:
        """Set the chassis roll/pitch and axle-angle sensors from the tyre and axle spring states."""
        p, s = self.params, self._state
        x = x.copy()
        axle = x[s["axle.k"]]
        rows, rhs = [], []
        for w, (ax, ay) in p.anchors.items():
            rows.append([1.0, ay, -ax])
            side = 0.0 if w[0] == "f" else (p.axle.half_track if w[1] == "l" else -p.axle.half_track)
            rhs.append(-x[s[f"tyre_{w}.k"]] - side * axle)
        _, roll, pitch = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]
        x[s["chassis.roll"]], x[s["chassis.pitch"]], x[s["axle.angle"]] = roll, pitch, axle
        return x

    # --- simulation --------------------------------------------------------------------------------
    def _linkage(self, lift: np.ndarray, tilt: np.ndarray, held: np.ndarray) -> dict[str, np.ndarray]:
        """Linkage solution for commanded cylinder lengths (m): each cylinder shortened by its holding force over
        its stiffness (but not past its end stops), then solved. Adds ``lift_cyl_len`` and ``tilt_cyl_len`` (m,
        as loaded) and the derivatives ``<point>_per_lift`` and ``<point>_per_tilt`` of the POINTS by the lengths.

        The pose changes only where a length does, and smoothly: it is solved on every LINKAGE_EVERY-th sample
        of change (and both sides of a release) and interpolated between (error ~1e-6 m at 0.3 m/s pistons).
        """
        p, lk = self.params, self.params.linkage
        change = np.ones(len(lift), bool)
        change[1:] = (lift[1:] != lift[:-1]) | (tilt[1:] != tilt[:-1]) | (held[1:] != held[:-1])
        first, run = np.flatnonzero(change), np.cumsum(change) - 1
        mass = p.payload_mass * held[first]
        steps = np.flatnonzero(np.diff(mass))
        at = np.arange(0, len(first), LINKAGE_EVERY)
        at = np.unique(np.concatenate([at, [len(first) - 1], steps, steps + 1]))
        l1, l2 = lift[first[at]], tilt[first[at]]
        f1, f2 = lk.holding_forces(l1, l2, mass[at], p.gravity)
        op = p.operator
        l1 = np.clip(l1 - f1 / op.lift_stiffness, *(lk.lift_length0 + np.array(op.lift_stroke)))  # end stops
        l2 = np.clip(l2 - f2 / op.tilt_stiffness, *(lk.tilt_length0 + np.array(op.tilt_stroke)))
        solved = {**lk.solve(l1, l2), "lift_cyl_len": l1, "tilt_cyl_len": l2}
        for name, (d1, d2) in (("lift", (JACOBIAN_STEP, 0.0)), ("tilt", (0.0, JACOBIAN_STEP))):
            up, down = lk.solve(l1 + d1, l2 + d2), lk.solve(l1 - d1, l2 - d2)
            solved.update({f"{k}_per_{name}": (up[k] - down[k]) / (2.0 * JACOBIAN_STEP) for k in POINTS})
        if len(at) == len(first):
            return {k: v[run] for k, v in solved.items()}
        idx = np.arange(len(first))
        return {k: np.interp(idx, at, v)[run] for k, v in solved.items()}

    def _linkage_inputs(self, artic, link: dict, held, index=None) -> dict[str, np.ndarray]:
        """Bond-graph inputs from the linkage: the implement's centre of mass and the load point from the
        chassis' centre of mass in chassis axes (the front half turned by alpha/2, as Table I turns its
        anchors), the implement's and the payload's weights (N, the payload's zero once released); road rates
        and inertial moments zero."""
        p = self.params
        fx, fy, fz = p.front_origin
        c, s = np.cos(0.5 * artic), np.sin(0.5 * artic)
        values = {"cos_half_artic": c, "sin_half_artic": s, "payload_weight": p.payload_mass * p.gravity * held,
                  "implement_weight": np.full_like(artic, self._implement_mass * p.gravity),
                  "roll_moment": np.zeros_like(artic), "pitch_moment": np.zeros_like(artic)}  # fmt: skip
        for name, key in (("implement", "implement"), ("payload", "load")):
            x = fx + link[f"{key}_x"]
            values.update(
                {f"{name}_x": c * x - s * fy, f"{name}_y": s * x + c * fy, f"{name}_z": fz + link[f"{key}_z"]}
            )
        values.update({f"road_rate_{w}": np.zeros_like(artic) for w in WHEELS})
        return {k: float(v[index]) for k, v in values.items()} if index is not None else values

    def simulate(self, inputs: Inputs, duration: float, sample_rate: float = 100.0) -> SimResult:
        """Run from static equilibrium under operator ``inputs(t)`` (names of ``LOADER_INPUTS``).

        Returns every LOADER_SIGNAL at t = k/sample_rate (displacements from equilibrium) and the world poses of
        ``rear_frame`` and the wheels. ``stats.wall_time_s`` covers the whole call: kinematics, integration and
        signals. A non-finite state raises :class:`~bondbench.mjcf.errors.SimulationError` (time and state).
        """
        start = time.perf_counter()
        if not (duration > 0 and sample_rate > 0):
            raise BondbenchError(
                f"reduced loader: duration and sample_rate must be > 0 (got {duration}, {sample_rate})"
            )
        period = 1.0 / sample_rate
        dt = period / math.ceil(period / DT_MAX - 1e-9)
        grid: dict[str, object] = {}

        def system_inputs(t: np.ndarray) -> dict[str, np.ndarray]:
            h = 0.5 * dt
            u = evaluate_inputs(inputs, t, LOADER_INPUTS, "reduced loader")
            cmd = commands(self.params, u, h)
            link = self._linkage(cmd.lift_length, cmd.tilt_length, cmd.held)
            track = path(self.params, self.travel_ratio * u["speed"], cmd.artic, h)
            height, rate = road(self.profiles, track, h, self.params.tyre_radius, self.compression)
            grid.update(cmd=cmd, link=link, track=track, height=height)
            values = self._linkage_inputs(cmd.artic, link, cmd.held)
            values.update(self._inertial(values, cmd, link, track, self.travel_ratio * u["speed"], h))
            values.update({f"road_rate_{w}": rate[w] for w in WHEELS})
            return values

        tr = self.system.simulate(self.x_eq, system_inputs, duration, dt, sample_rate)
        every = 2 * round(period / dt)
        pick = lambda a: a[::every][: len(tr.t)]  # noqa: E731
        cmd, link, track = grid["cmd"], grid["link"], grid["track"]
        artic = pick(cmd.artic)
        sig = self._chassis_signals(tr.x, artic)
        sig.update(t=tr.t, yaw=pick(track.yaw), x=pick(track.x), y=pick(track.y), artic=artic)
        sig["axle_roll"] = tr.x[:, self._state["axle.k"]].copy()
        for name in ("boom_angle", "bucket_angle", "load_x", "load_z", "lift_cyl_len", "tilt_cyl_len"):
            sig[name] = pick(link[name])
        ground = {w: terrain_height(self.bumps, *(pick(v) for v in track.wheels[w])) for w in WHEELS}
        for w in WHEELS:
            # README: settled hub height above the terrain under the hub minus the current one; the hub rides
            # the effective road less the spring's extra compression
            defl = self._out[f"tyre_{w}.defl"]
            sig[f"tyre_defl_{w}"] = tr.y[:, defl] - self.y_eq[defl] + ground[w] - pick(grid["height"][w])
            sig[f"tyre_load_{w}"] = tr.y[:, self._out[f"tyre_{w}.force"]].copy()
        poses = self._poses(tr.x, sig, track, ground, pick)
        signals = {n: sig[n] for n in signal_names("loader")}
        stats = RunStats(time.perf_counter() - start, tr.steps, tr.rhs_calls, "rk4", dt)
        return SimResult("reduced", tr.t, signals, stats, poses)

    @property
    def _implement_mass(self) -> float:
        return self.params.linkage.boom_mass + self.params.linkage.bucket_mass

    def _inertial(self, values: dict, cmd, link: dict, track, speed: np.ndarray, h: float) -> dict[str, np.ndarray]:
        """d'Alembert loads of the prescribed motion on the grid (step ``h`` s): the implement's and the payload's
        weights (N) with their vertical accelerations, and the roll and pitch moments (N m) of the machine's
        planar acceleration and of the implement's horizontal one, each at its height above the ground, where
        the tyres react it. Accelerations by central differences; the implement's from the cylinder
        accelerations through the linkage's derivatives (the velocity-squared terms are neglected)."""
        p = self.params
        c, s = values["cos_half_artic"], values["sin_half_artic"]
        along, across = np.gradient(speed, h), speed * np.gradient(track.yaw, h)  # rear-frame axes (m/s^2)
        held = cmd.held.astype(float)
        mass = p.mass - p.payload_mass * (1.0 - held)
        height = p.com[2]  # the centre of mass above the ground (m)
        roll = mass * (c * across - s * along) * height
        pitch = -mass * (c * along + s * across) * height
        accel = {n: np.gradient(np.gradient(length, h), h) for n, length in (("lift", cmd.lift_length),
                                                                              ("tilt", cmd.tilt_length))}  # fmt: skip
        out = {}
        for name, key, m in (
            ("implement", "implement", self._implement_mass),
            ("payload", "load", p.payload_mass * held),
        ):
            ax, az = (sum(link[f"{key}_{k}_per_{n}"] * a for n, a in accel.items()) for k in ("x", "z"))
            lever = m * (values[f"{name}_z"] + height)
            roll = roll + lever * s * ax
            pitch = pitch - lever * c * ax
            out[f"{name}_weight"] = m * (p.gravity + az)
        return {**out, "roll_moment": roll, "pitch_moment": pitch}

    def _rear_frame(self, x: np.ndarray, artic: np.ndarray, point: tuple[float, float]):
        """Rear frame from the chassis states: the vertical displacement from equilibrium (m) of its ``point``
        ((x, y) from the centre of mass at alpha = 0), and its absolute roll and pitch (rad). The rear half is
        turned by -alpha/2 from the chassis axes."""
        s, eq = self._state, self.x_eq
        heave, roll, pitch = (x[:, s[f"chassis.{n}"]] for n in ("heave", "roll", "pitch"))
        c, sn = np.cos(0.5 * artic), np.sin(0.5 * artic)
        px, py = c * point[0] + sn * point[1], -sn * point[0] + c * point[1]
        rise = heave - eq[s["chassis.heave"]] + (roll - eq[s["chassis.roll"]]) * py
        rise -= (pitch - eq[s["chassis.pitch"]]) * px
        return rise, c * roll - sn * pitch, sn * roll + c * pitch

    def _chassis_signals(self, x: np.ndarray, artic: np.ndarray) -> dict[str, np.ndarray]:
        """Rear-frame heave (its centre of mass), roll and pitch from equilibrium."""
        s, eq = self._state, self.x_eq
        heave, roll, pitch = self._rear_frame(x, artic, self.params.rear_frame_com)
        return {"heave": heave, "roll": roll - eq[s["chassis.roll"]], "pitch": pitch - eq[s["chassis.pitch"]]}

    def _poses(self, x: np.ndarray, sig: dict, track, height: dict, pick) -> dict[str, np.ndarray]:
        """World poses [x, y, z, qw, qx, qy, qz] of ``rear_frame`` and the wheels (spin not modelled)."""
        p = self.params
        n = len(sig["t"])
        ox, oy, oz = p.rear_frame_origin
        rise, roll, pitch = self._rear_frame(x, sig["artic"], (ox - p.com[0], oy - p.com[1]))
        rear = np.zeros((n, 7))
        rear[:, 0], rear[:, 1], rear[:, 2] = sig["x"], sig["y"], oz + rise
        rear[:, 3:] = _quat(sig["yaw"], pitch, roll)
        out = {"rear_frame": rear}
        for w in WHEELS:
            pose = np.zeros((n, 7))
            wx, wy = track.wheels[w]
            pose[:, 0], pose[:, 1] = pick(wx), pick(wy)
            pose[:, 2] = p.wheel_z[w] + height[w] - sig[f"tyre_defl_{w}"]
            heading = sig["yaw"] + (sig["artic"] if w[0] == "f" else 0.0)
            pose[:, 3], pose[:, 6] = np.cos(0.5 * heading), np.sin(0.5 * heading)
            out[f"wheel_{w}"] = pose
        return out


def _quat(yaw: np.ndarray, pitch: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """Quaternions (w, x, y, z) of Rz(yaw) Ry(pitch) Rx(roll), one row per sample."""
    cy, sy = np.cos(0.5 * yaw), np.sin(0.5 * yaw)
    cp, sp = np.cos(0.5 * pitch), np.sin(0.5 * pitch)
    cr, sr = np.cos(0.5 * roll), np.sin(0.5 * roll)
    return np.column_stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])  # fmt: skip
