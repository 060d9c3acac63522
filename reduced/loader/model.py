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
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.loader.names import INPUTS, SIGNALS
from bondbench.mjcf.names import WHEELS, Inputs, evaluate_inputs, names_of
from bondbench.mjcf.results import RunStats, SimResult, Sink
from bondbench.mjcf.terrain import Bump, terrain_height

from ..bondgraph import System
from .envelope import Profiles
from .graph import build_graph, table_one
from .linkage import POSE
from .loads import LOADS, LoadConstants, backward, loads
from .operator import Kinematics, Start, kinematics
from .params import LoaderParams
from .steering import path, road

DT_MAX = 0.01  # s: RK4 step; the fastest pole (axle limit, ~200 1/s) allows 13 ms; 0.3 % from a 2.5 ms run
# the tread's sphere rides the terrain on near-rigid contacts (the tyre's compression is its vertical spring, in
# series): the effective road is the resting sphere's envelope, no static penetration
RIGID_CONTACT = dict.fromkeys(WHEELS, 0.0)


class ReducedLoader:
    """The reduced loader: compiled bond graph at static equilibrium, with the operator and path kinematics."""

    def __init__(self, params: LoaderParams, bumps: Sequence[Bump] = ()) -> None:
        self.params = params
        self.bumps = tuple(bumps)
        self.profiles = Profiles.of(self.bumps)
        self.system = System(self._graph())
        self._out = {n: j for j, n in enumerate(self.system.outputs)}
        self._state = {n: j for j, n in enumerate(self.system.state_names)}
        lk, op = params.linkage, params.operator
        self._lift_stops = tuple(lk.lift_length0 + np.array(op.lift_stroke))  # loaded lengths' end stops (m)
        self._tilt_stops = tuple(lk.tilt_length0 + np.array(op.tilt_stroke))
        self._load_constants = LoadConstants(
            *params.front_origin,
            mass=params.mass,
            payload_mass=params.payload_mass,
            implement_mass=self._implement_mass,
            com_height=params.com[2],
            gravity=params.gravity,
        )
        self.u_home = self.system.input_vector(self._home_inputs())
        self.x_eq = self._equilibrium()
        self.y_eq = self.system.output_values(self.x_eq, self.u_home)
        self.compression = {w: float(self.y_eq[self._out[f"tyre_{w}.defl"]]) for w in WHEELS}
        # the drives turn the wheels at speed / loaded radius (README "Operator model"); the tread's sphere, on
        # near-rigid contacts, rolls on its full radius R (the compression is the tread's vertical spring): the
        # machine travels R / (R - d0) faster than commanded
        radius = np.array([params.tyre_radius[w] for w in WHEELS])
        depth = np.array([self.compression[w] for w in WHEELS])
        self.travel_ratio = float(np.mean(radius) / np.mean(radius - depth))

    VARIANT = "paper"
    REAR_TURN = 0.5  # the rear frame is turned by -REAR_TURN * alpha from the chassis axes (Table I: alpha/2)

    def _graph(self):
        """The bond graph of this variant (seed 000 as published)."""
        return build_graph(self.params)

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

    def _home_inputs(self) -> dict[str, float]:
        """Bond-graph inputs at rest in the home pose, the payload held."""
        lk = self.params.linkage
        zero = np.zeros(1)
        cmd = Kinematics(zero, np.array([lk.lift_length0]), np.array([lk.tilt_length0]), np.ones(1, bool))
        link, _, _ = self._linkage(cmd.lift_length, cmd.tilt_length, cmd.held)
        values = {**self._loads(cmd, link, zero, zero, 1.0), **{f"road_rate_{w}": zero for w in WHEELS}}
        return {k: float(v[0]) for k, v in values.items()}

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
    def _linkage(self, lift: np.ndarray, tilt: np.ndarray, held: np.ndarray) -> tuple[np.ndarray, ...]:
        """Linkage solution for commanded cylinder lengths (m) on every sample: each cylinder shortened by its
        holding force over its stiffness (but not past its end stops), then solved. Returns the rows POSE and RATES
        of :meth:`Linkage.solve_with_rates` and the lift and tilt cylinder lengths as loaded (m)
        (:meth:`Linkage.loaded`)."""
        p = self.params
        stiffness = (p.drives.lift_stiffness, p.drives.tilt_stiffness)
        return p.linkage.loaded(lift, tilt, p.payload_mass * held, p.gravity, stiffness, self._lift_stops,
                                self._tilt_stops)  # fmt: skip

    def _loads(self, cmd: Kinematics, link: np.ndarray, yaw: np.ndarray, speed: np.ndarray, h: float) -> dict:
        """The bond graph's inputs LOADS (name -> array) on the grid (step ``h`` s) from the operator commands, the
        linkage rows, the heading (rad) and the speed (m/s) (see :func:`.loads.loads`)."""
        out = np.empty((len(LOADS), len(speed)))
        loads(cmd.artic, speed, yaw, cmd.lift_length, cmd.tilt_length, cmd.held, link, self._load_constants,
              h, out)  # fmt: skip
        return dict(zip(LOADS, out, strict=True))

    def simulate(self, inputs: Inputs, duration: float, sample_rate: float = 100.0, sink: Sink | None = None,
                 poses: bool = True) -> SimResult:  # fmt: skip
        """Run from static equilibrium under operator ``inputs(t)`` (names of ``INPUTS``).

        Returns every LOADER_SIGNAL at t = k/sample_rate (displacements from equilibrium) and the world poses of
        ``rear_frame`` and the wheels (none unless ``poses``). ``stats.wall_time_s`` is the compiled integration
        loop's, as every model's (the whole call is timed by its caller: ``compare.timing``). ``sink``, if given,
        gets the whole result once it is done. A non-finite state raises
        :class:`~bondbench.mjcf.errors.SimulationError` (time and state).
        """
        if not (duration > 0 and sample_rate > 0):
            raise BondbenchError(
                f"reduced loader: duration and sample_rate must be > 0 (got {duration}, {sample_rate})"
            )
        dt = self.step_for(1.0 / sample_rate)
        plan = self.system.plan(duration, dt, sample_rate)  # the grid (its stage times read-only)
        grid: dict[str, object] = {}
        rows = self._stage_rows(evaluate_inputs(inputs, plan.stage_t, INPUTS, "reduced loader"), 0.5 * dt, grid)
        self.system.check_inputs(rows, plan.stage_t)
        self.system.check_timestep(dt, self.x_eq, rows[0])
        begin = time.perf_counter()
        x, y, error = self.system.advance(self.x_eq.copy(), rows, dt, plan.nsteps, plan.sample_every)
        wall = time.perf_counter() - begin
        if error is not None:
            raise error
        t = plan.t.copy()
        signals, bodies = self._signals_at(t, x, y, grid, np.arange(len(t)) * (2 * plan.sample_every), poses)
        stats = RunStats(wall, plan.nsteps, 4 * plan.nsteps, "rk4", dt)
        result = SimResult("reduced", t, signals, stats, bodies)
        if sink is not None:
            sink(result)
        return result

    @staticmethod
    def step_for(period: float) -> float:
        """The RK4 step (s) for samples every ``period`` s: the largest whole fraction of it up to DT_MAX."""
        return period / math.ceil(period / DT_MAX - 1e-9)

    def _stage_rows(self, u: dict[str, np.ndarray], h: float, grid: dict) -> np.ndarray:
        """:meth:`_stage_inputs` as the compiled loop takes them: a row a stage, the system's input order."""
        values = self._stage_inputs(u, h, grid)
        rows = np.empty((len(u["steer"]), len(self.system.inputs)))
        for j, name in enumerate(self.system.inputs):
            rows[:, j] = values[name]
        return rows

    def _stage_inputs(self, u: dict[str, np.ndarray], h: float, grid: dict) -> dict[str, np.ndarray]:
        """The bond graph's inputs on a stretch of the stage grid (step ``h`` s) from the operator inputs ``u``
        (INPUTS arrays); ``grid`` keeps the kinematics for the signals, and its ``"start"`` (a dict, absent from
        t = 0) says where a step interface's stretch starts: ``kinematics`` (:class:`.operator.Start`), ``path``
        (see :func:`.steering.path`), ``road`` (:func:`.steering.road`), ``artic_before`` (:meth:`_artic_rate`) and
        what a variant keeps. Every value on the stretch is causal
        (from its stage and the ones before), so stretches give what one call on the whole run gives."""
        start = grid.get("start") or {}
        cmd = kinematics(self.params, u, h, start.get("kinematics", Start()))
        link, lift, tilt = self._linkage(cmd.lift_length, cmd.tilt_length, cmd.held)
        grid["turning"] = turning = self._turning(cmd, h, start.get("artic_before"))
        speed = self._travel_speed(self.travel_ratio * u["speed"], cmd, h, grid)
        track = path(self.params, speed, cmd.artic, turning, h, start.get("path"))
        height, rate = road(self.profiles, track, h, self.params.tyre_radius, RIGID_CONTACT, start.get("road"))
        grid.update(cmd=cmd, link=link, lift=lift, tilt=tilt, track=track, height=height, speed=speed)
        return self._grid_inputs(cmd, link, track, speed, rate, h, grid)

    def _signals_at(self, t: np.ndarray, x: np.ndarray, y: np.ndarray, grid: dict, ends: np.ndarray,
                    poses: bool = True) -> tuple[dict, dict]:  # fmt: skip
        """:meth:`_signals` at the stages ``ends`` (indices into the stage grid's arrays)."""
        return self._signals(t, x, y, grid, lambda a: a[ends], poses)

    def _signals(self, t: np.ndarray, x: np.ndarray, y: np.ndarray, grid: dict, pick, poses: bool = True):
        """Every signal of SIGNALS and the poses (``poses`` False: none, {}) at the samples ``t`` (s) from the states
        ``x`` and outputs ``y`` (a row each) and the stage-grid kinematics in ``grid``, ``pick`` taking the samples'
        stages of an array: :meth:`_grid_signals`, then :meth:`_state_signals`."""
        sig, ground, height, shift = self._grid_signals(t, grid, pick)
        hubs = self._state_signals(sig, x, y, ground, height, shift, sig)
        signals = {n: sig[n] for n in names_of(SIGNALS)}
        return signals, (self._poses(x, sig, grid["track"], ground, pick, shift, hubs) if poses else {})

    def _grid_signals(self, t: np.ndarray, grid: dict, pick) -> tuple[dict, dict, dict, tuple]:
        """What the samples ``t`` (s) read of the stage grid alone (no state): the kinematic signals (t, path,
        articulation, linkage, cylinder lengths), the terrain height under each wheel (m), the effective road's
        height (m) and the centre of mass's shift (:meth:`_com_shift`), ``pick`` taking the samples' stages."""
        cmd, link, track = grid["cmd"], grid["link"], grid["track"]
        artic = pick(cmd.artic)
        shift = tuple(pick(v) for v in self._com_shift(grid, len(cmd.artic)))
        grid["shift"] = shift
        sig = dict(t=t, yaw=pick(track.yaw), x=pick(track.x), y=pick(track.y), artic=artic)
        for name in ("boom_angle", "bucket_angle", "load_x", "load_z"):
            sig[name] = pick(link[POSE.index(name)])
        sig["lift_cyl_len"], sig["tilt_cyl_len"] = pick(grid["lift"]), pick(grid["tilt"])
        ground = (
            {w: terrain_height(self.bumps, *(pick(v) for v in track.wheels[w])) for w in WHEELS}
            if self.bumps
            else dict.fromkeys(WHEELS, np.zeros(len(t)))
        )
        return sig, ground, {w: pick(grid["height"][w]) for w in WHEELS}, shift

    def _state_signals(self, kin: dict, x: np.ndarray, y: np.ndarray, ground: dict, height: dict, shift: tuple,
                       out: dict) -> dict:  # fmt: skip
        """The signals of the states ``x`` and outputs ``y`` (a row each) into ``out``: tyre deflections and loads,
        the rear frame's heave, roll and pitch and the axle's roll, with ``kin``, ``ground``, ``height`` and
        ``shift`` of :meth:`_grid_signals` at the same samples. Returns the wheel centres' heights from equilibrium
        (m)."""
        for w in WHEELS:
            # README: settled hub height above the terrain under the hub minus the current one; the hub rides
            # the effective road less the spring's extra compression
            defl = self._out[f"tyre_{w}.defl"]
            out[f"tyre_defl_{w}"] = y[:, defl] - self.y_eq[defl] + ground[w] - height[w]
            out[f"tyre_load_{w}"] = y[:, self._out[f"tyre_{w}.force"]].copy()
        hubs = {w: ground[w] - out[f"tyre_defl_{w}"] for w in WHEELS}  # hub heights from equilibrium (m)
        out.update(self._chassis_signals(x, kin["artic"], shift, hubs))
        return hubs

    def _grid_inputs(self, cmd: Kinematics, link: np.ndarray, track, speed: np.ndarray, rate: dict, h: float,
                     grid: dict) -> dict[str, np.ndarray]:  # fmt: skip
        """The bond graph's inputs on the stage grid (step ``h`` s): the loads of :func:`.loads.loads` and the
        road rates (m/s) under the wheels."""
        values = self._loads(cmd, link, track.yaw, speed, h)
        values.update({f"road_rate_{w}": rate[w] for w in WHEELS})
        return values

    @staticmethod
    def _turning(cmd: Kinematics, h: float, before: tuple[float, float] | None) -> np.ndarray:
        """The articulation's rate (rad/s) as the path takes it (:func:`.steering.path`): a causal difference
        (:func:`.loads.backward`) on the grid (step ``h`` s) from ``before``, the articulation two and one stages
        before the first (None: none, the run's start)."""
        rate = np.empty(len(cmd.artic))
        earlier, last = before if before is not None else (math.nan, math.nan)
        backward(np.ascontiguousarray(cmd.artic, float), h, rate, last, earlier)
        return rate

    def _travel_speed(self, commanded: np.ndarray, cmd: Kinematics, h: float, grid: dict) -> np.ndarray:
        """The rear frame's speed along its path (m/s) for the ``commanded`` one (on the stage grid, step ``h`` s):
        the same here (seed 000 prescribes the path)."""
        return commanded

    def _com_shift(self, grid: dict, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """How far (x, y, z, m, chassis axes) the chassis reference point has moved in the frame on the grid: none
        here (seed 000's fixed centre of mass)."""
        zero = np.zeros(n)
        return zero, zero, zero

    @property
    def _implement_mass(self) -> float:
        return self.params.linkage.boom_mass + self.params.linkage.bucket_mass

    def _rear_frame(self, x: np.ndarray, artic: np.ndarray, point: tuple[float, float], shift: tuple, hubs: dict):
        """Rear frame from the chassis states: the vertical displacement from equilibrium (m) of its ``point``
        ((x, y) from the centre of mass at alpha = 0), and its absolute roll and pitch (rad). The rear half is
        turned by -REAR_TURN * alpha from the chassis axes; ``shift`` (x, y, z, m) is how far the chassis
        reference point has moved in the frame since equilibrium. ``hubs`` (the wheel centres' heights from
        equilibrium, m) is not used here: seed 000 reads the pose off the chassis states."""
        s, eq = self._state, self.x_eq
        heave, roll, pitch = (x[:, s[f"chassis.{n}"]] for n in ("heave", "roll", "pitch"))
        c, sn = np.cos(self.REAR_TURN * artic), np.sin(self.REAR_TURN * artic)
        px, py = c * point[0] + sn * point[1], -sn * point[0] + c * point[1]
        rise = heave - eq[s["chassis.heave"]] + (roll - eq[s["chassis.roll"]]) * py - shift[2] - roll * shift[1]
        rise -= (pitch - eq[s["chassis.pitch"]]) * px - pitch * shift[0]
        return rise, c * roll - sn * pitch, sn * roll + c * pitch

    def _chassis_signals(self, x: np.ndarray, artic: np.ndarray, shift: tuple, hubs: dict) -> dict[str, np.ndarray]:
        """Rear-frame heave (its centre of mass), roll and pitch from equilibrium, and the axle's roll."""
        s, eq = self._state, self.x_eq
        heave, roll, pitch = self._rear_frame(x, artic, self.params.rear_frame_com, shift, hubs)
        return {"heave": heave, "roll": roll - eq[s["chassis.roll"]], "pitch": pitch - eq[s["chassis.pitch"]],
                "axle_roll": x[:, s["axle.k"]].copy()}  # fmt: skip

    def _poses(self, x: np.ndarray, sig: dict, track, height: dict, pick, shift: tuple, hubs: dict) -> dict:
        """World poses [x, y, z, qw, qx, qy, qz] of ``rear_frame`` and the wheels (spin not modelled)."""
        p = self.params
        n = len(sig["t"])
        ox, oy, oz = p.rear_frame_origin
        rise, roll, pitch = self._rear_frame(x, sig["artic"], (ox - p.com[0], oy - p.com[1]), shift, hubs)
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
