"""The full multibody wheel loader: load the MJCF, apply operator inputs, step MuJoCo, read the signals."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from bondbench.fullbody import capi
from bondbench.fullbody.bare import BareRun
from bondbench.fullbody.engine import check, step
from bondbench.fullbody.loader import loop
from bondbench.fullbody.loader.build import TYRE_AXES, build_model, tyre_geom, tyre_joint
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import BondbenchError, ModelFileError
from bondbench.mjcf.loader.names import INPUTS, SIGNALS
from bondbench.mjcf.loader.operator import Commands, Operator, operate
from bondbench.mjcf.names import WHEELS, Inputs, evaluate_inputs, names_of
from bondbench.mjcf.results import RunStats, SimResult, Sink
from bondbench.mjcf.terrain import Bump, terrain_height
from bondbench.mjcf.timing import steps_per, stream_parts

DEFAULT_SCENE = model_path("loader", "scene.xml")
SETTLE_TIME = 3.0  # s with the controls at rest and the tyre damping raised by SETTLE_DAMPING, then FINAL_SETTLE
# s as modelled: under the discrete integrator the joint damping enters the effective metric of the constraint
# solve, so the equilibrium moves slightly (0.1 mm) when the damping returns; 2.5 s is ~4 decay times of the
# slowest tyre mode (zeta 0.13 at ~2 Hz) for the state to get there
FINAL_SETTLE = 2.5
SETTLE_DAMPING = 8.0  # tyre modes (zeta ~0.13 as modelled) become about critically damped while settling
POSE_BODIES = ("rear_frame", "front_frame", "rear_axle", "boom", "bucket", *(f"wheel_{w}" for w in WHEELS), "payload")
Observer = Callable[[mujoco.MjModel, mujoco.MjData], None]


@dataclass(frozen=True)
class _Settled:
    qpos: np.ndarray
    qvel: np.ndarray
    act: np.ndarray
    com_z: float  # rear-frame centre of mass height (m)
    euler: np.ndarray  # rear frame roll, pitch, yaw (rad)
    hub_height: np.ndarray  # wheel centre above the ground, per wheel (m)


class FullLoader:
    """The MuJoCo wheel loader; signals are those of ``bondbench.mjcf.names.LOADER_SIGNALS``."""

    def __init__(self, model: mujoco.MjModel, bumps: Sequence[Bump], origin: str | Path) -> None:
        self.model = model
        self.bumps = tuple(bumps)
        self.origin = str(origin)
        self.op = Operator.from_model(model, origin)
        m = model
        self._wheel_sites = [m.site(f"wheel_{w}").id for w in WHEELS]
        self._geom_wheel = [-1] * m.ngeom  # geom id -> index of its wheel in WHEELS (-1: no tyre)
        for i, w in enumerate(WHEELS):
            self._geom_wheel[m.geom(tyre_geom(w)).id] = i
        self._act = {name: m.actuator(name).id for name in ("steer", "drive_front", "drive_rear", "lift", "tilt")}
        self._hold = m.equality("payload_hold").id
        self._body = {name: m.body(name).id for name in POSE_BODIES}
        self._site = {
            name: m.site(name).id
            for name in ("axle_pivot", "boom_pivot", "bucket_pin", "bucket_lip", "payload")
            + ("lift_cyl_base", "boom_lift_pin", "tilt_cyl_base", "crank_tilt_pin")
        }
        self._qadr = {name: m.jnt_qposadr[m.joint(name).id] for name in ("artic", "axle_roll")}
        self._tyre_dofs = [m.joint(tyre_joint(a, w)).dofadr[0] for w in WHEELS for a in TYRE_AXES]
        data = mujoco.MjData(m)
        mujoco.mj_forward(m, data)
        pos = lambda s: data.site_xpos[m.site(s).id]  # noqa: E731
        self.lr = float(pos("artic_pin")[0] - pos("axle_pivot")[0])  # articulation to rear axle (m)
        self.lf = float(pos("wheel_fl")[0] - pos("artic_pin")[0])  # articulation to front axle (m)
        self._settled: _Settled | None = None

    @classmethod
    def from_mjcf(
        cls, path: str | Path | None = None, timestep: float | None = None, bumps: Sequence[Bump] = ()
    ) -> FullLoader:
        """Load a loader scene (default: the built-in ``mjcf/loader/scene.xml``) with terrain ``bumps``.

        Raises :class:`~bondbench.mjcf.errors.ModelFileError` if the file is missing, does not compile or lacks
        a name of the contract (mjcf/loader/README.md).
        """
        path = Path(path) if path is not None else DEFAULT_SCENE
        model = build_model(path, timestep, bumps)
        try:
            return cls(model, bumps, path)
        except KeyError as err:
            raise ModelFileError(f"{path}: missing element {err}") from None

    # ------------------------------------------------------------------ settled state
    def _settle(self) -> _Settled:
        """Settle with the controls at rest: first with the tyre springs' damping raised (fast decay), then as
        modelled."""
        if self._settled is None:
            m = self.model
            d = mujoco.MjData(m)
            if m.nkey:
                mujoco.mj_resetDataKeyframe(m, d, 0)
            d.ctrl[:] = 0.0
            damping = m.dof_damping[self._tyre_dofs].copy()
            m.dof_damping[self._tyre_dofs] = damping * SETTLE_DAMPING
            try:
                step(m, d, int(round(SETTLE_TIME / m.opt.timestep)), self.origin)
            finally:
                m.dof_damping[self._tyre_dofs] = damping
            step(m, d, int(round(FINAL_SETTLE / m.opt.timestep)), self.origin)
            self._recentre(d)
            rf = self._body["rear_frame"]
            self._settled = _Settled(
                qpos=d.qpos.copy(),
                qvel=d.qvel.copy(),
                act=d.act.copy(),
                com_z=float(d.xipos[rf, 2]),
                euler=_euler(d.xmat[rf].reshape(3, 3)),
                hub_height=self._hub_height(d),
            )
        return self._settled

    def _recentre(self, d: mujoco.MjData) -> None:
        """Move the settled machine on level ground back to the keyframe's place: the rear axle pivot at its
        keyframe (x, y). Released from the keyframe (0.74 m, level) the machine rises 20 mm to its rest height and
        pitches 13.7 mrad; the wheels end turned with the frame (their spin relative to it back to 0.04 mrad), so
        their treads roll R * pitch forward, 10.4 mm, and the fore-aft tyre springs take the pitched axis' share of the
        load, 0.3 mm more: 10.7 mm that the keyframe's pose causes, at a place no force holds (level ground, the
        drives at zero speed are dampers), so an artefact of the start, not of the machine.
        Every free joint moves by the same horizontal shift: the same rest state, elsewhere on the same ground.
        Left as settled if a tyre touches anything but the floor at either place (the shift would change its
        support)."""
        m = self.model
        mujoco.mj_forward(m, d)  # positions and contacts of the state itself, not of the step before it
        home = mujoco.MjData(m)
        if m.nkey:
            mujoco.mj_resetDataKeyframe(m, home, 0)
        mujoco.mj_kinematics(m, home)
        pivot = self._site["axle_pivot"]
        shift = home.site_xpos[pivot, :2] - d.site_xpos[pivot, :2]
        free = [m.jnt_qposadr[j] for j in np.flatnonzero(m.jnt_type == mujoco.mjtJoint.mjJNT_FREE)]
        on_floor = self._on_floor(d)
        for adr in free:
            d.qpos[adr : adr + 2] += shift
        mujoco.mj_forward(m, d)
        if not (on_floor and self._on_floor(d)):
            for adr in free:
                d.qpos[adr : adr + 2] -= shift
            mujoco.mj_forward(m, d)

    def _on_floor(self, d: mujoco.MjData) -> bool:
        """Whether every tyre contact of ``d`` is with the floor."""
        floor = self.model.geom("floor").id
        return all(
            floor in (c.geom1, c.geom2)
            for c in d.contact[: d.ncon]
            if self._geom_wheel[c.geom1] >= 0 or self._geom_wheel[c.geom2] >= 0
        )

    def _hub_height(self, d: mujoco.MjData) -> np.ndarray:
        p = d.site_xpos[self._wheel_sites]
        return p[:, 2] - terrain_height(self.bumps, p[:, 0], p[:, 1])

    def _settled_data(self) -> mujoco.MjData:
        s = self._settle()
        d = mujoco.MjData(self.model)
        d.qpos[:] = s.qpos
        d.qvel[:] = s.qvel
        d.act[:] = s.act
        mujoco.mj_forward(self.model, d)
        return d

    def _tyre_loads(self, d: mujoco.MjData) -> np.ndarray:
        """Vertical (world z) contact force on each tyre (N): every contact of a tyre, in MuJoCo's order
        (:func:`~bondbench.fullbody.loader.loop.tyre_loads`)."""
        rec = _Recorder(self, d, 1, poses=False)
        rec.sample()
        return rec.loads[0].copy()

    # ------------------------------------------------------------------ public API
    def counts(self) -> dict[str, int]:
        """Model size at rest: degrees of freedom, bodies, and constraint rows by kind (equality, limits, contacts)."""
        d = self._settled_data()
        return {
            "dof": int(self.model.nv),
            "bodies": int(self.model.nbody - 1),
            "equality_rows": int(d.ne),
            "limit_rows": int(d.nl),
            "contacts": int(d.ncon),
            "constraint_rows": int(d.nefc),
        }

    def static(self) -> dict[str, float]:
        """Settled state: tyre loads ``tyre_load_*`` (N), ``total_weight`` (N), whole-machine centre of mass
        ``com_x`` (m, world), the axle centres ``front_axle_x``/``rear_axle_x`` (m, world), the settled
        ``axle_roll``, ``roll``, ``pitch`` (rad) and ``tyre_compression_*`` (m): unloaded tyre radius minus the
        hub height above the ground."""
        m = self.model
        d = self._settled_data()
        s = self._settle()
        loads = self._tyre_loads(d)
        mass = m.body_mass[1:]
        com_x = float(mass @ d.xipos[1:, 0] / mass.sum())
        wheels = d.site_xpos[self._wheel_sites]
        out = {f"tyre_load_{w}": float(v) for w, v in zip(WHEELS, loads, strict=True)}
        for w, h in zip(WHEELS, s.hub_height, strict=True):
            out[f"tyre_compression_{w}"] = float(m.geom_size[m.geom(tyre_geom(w)).id, 0] - h)
        out.update(
            total_weight=float(mass.sum() * -m.opt.gravity[2]),
            com_x=com_x,
            front_axle_x=float(wheels[:2, 0].mean()),
            rear_axle_x=float(wheels[2:, 0].mean()),
            axle_roll=float(s.qpos[self._qadr["axle_roll"]]),
            roll=float(s.euler[0]),
            pitch=float(s.euler[1]),
        )
        return out

    def simulate(
        self,
        inputs: Inputs,
        duration: float,
        sample_rate: float = 100.0,
        observer: Observer | None = None,
        sink: Sink | None = None,
        poses: bool = True,
    ) -> SimResult:
        """Run from the settled state for ``duration`` s under ``inputs`` (names of ``INPUTS``).

        Samples at ``sample_rate`` Hz, which must divide the physics rate; ``observer(model, data)``, if given,
        is called at every sample (for diagnostics beyond the signals); ``sink``, if given, with consecutive parts
        of the result as the run goes (``mjcf.timing.stream_parts``; their stats the run's, with the wall time
        so far), the result being their join; ``poses`` False leaves ``SimResult.poses`` empty (they are for the
        3D view). Raises :class:`~bondbench.mjcf.errors.BondbenchError` on bad inputs and ``PhysicsError`` if
        MuJoCo diverges.
        """
        m = self.model
        if not sample_rate > 0:
            raise BondbenchError(f"{self.origin}: duration and sample_rate must be > 0")
        per_sample = steps_per(1.0 / sample_rate, m.opt.timestep, f"{self.origin}: sample period 1/sample_rate")
        ctrl, release = self.open_loop(inputs, duration)
        nsteps = len(ctrl)
        d = self._settled_data()
        n_out = nsteps // per_sample + 1
        rec = _Recorder(self, d, n_out, poses)
        parts: list[SimResult] = []
        ends = {stop: start for start, stop in stream_parts(n_out, sample_rate)} if sink else {}
        stop = np.zeros(n_out, dtype=bool)  # samples after which the kernel returns: parts' ends, or all
        stop[[end - 1 for end in ends] if observer is None else slice(None)] = True
        plan = (nsteps, per_sample, release, self._hold)
        warnings, taken, spent, k = d.warning.number, 0, 0.0, 0
        wall = time.perf_counter()
        rec.sample()
        while True:
            if rec.i > taken:  # a new sample: emit the part it ends, show it to the observer
                taken = rec.i
                if taken in ends:
                    paused = time.perf_counter()
                    parts.append(rec.result(self._stats(paused - wall - spent, nsteps), ends[taken]))
                    sink(parts[-1])
                    spent += time.perf_counter() - paused
                if observer is not None and taken > 1:
                    observer(m, d)
            if k == nsteps:
                break
            k = loop.run(rec.m, rec.d, k, plan, ctrl, (d.ctrl, d.eq_active), warnings, rec.views, rec.index,
                         rec.record, stop)  # fmt: skip
            if np.count_nonzero(warnings):  # MuJoCo's warnings are counted: every one since the previous sample
                check(m, d, self.origin)
            rec.i = k // per_sample + 1
        check(m, d, self.origin)
        stats = self._stats(time.perf_counter() - wall - spent, nsteps)
        return SimResult.joined(parts, stats) if sink else rec.result(stats)

    def open_loop(self, inputs: Inputs, duration: float) -> tuple[np.ndarray, int]:
        """The actuator controls at every step of a run of ``duration`` s under operator ``inputs`` (one row a
        step, from the settled state) and the first step with the payload released (the step count if never)."""
        m = self.model
        dt = m.opt.timestep
        if not duration > 0:
            raise BondbenchError(f"{self.origin}: duration and sample_rate must be > 0")
        nsteps = int(round(duration / dt))
        u = evaluate_inputs(inputs, np.arange(nsteps) * dt, INPUTS, "loader inputs")
        s = self._settle()
        cmd = operate(self.op, u, dt, artic0=float(s.qpos[self._qadr["artic"]]))
        release = nsteps if cmd.held.all() else int(np.argmin(cmd.held))
        return self._controls(cmd, u["speed"], float(s.hub_height.mean())), release

    def bare_run(self, inputs: Inputs, duration: float) -> BareRun:
        """The MuJoCo steps of :meth:`simulate`'s run from the settled state, bare: its controls and the payload's
        hold at every step (``ctrl``, ``eq_active``) in one rollout."""
        ctrl, release = self.open_loop(inputs, duration)
        d = self._settled_data()
        spec = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_EQ_ACTIVE
        eq = np.tile(d.eq_active.astype(float), (len(ctrl), 1))
        eq[release:, self._hold] = 0.0
        return BareRun.of(self.model, d, len(ctrl), np.hstack([ctrl, eq]), int(spec))

    def _stats(self, wall: float, nsteps: int) -> RunStats:
        integrator = mujoco.mjtIntegrator(self.model.opt.integrator).name.removeprefix("mjINT_").lower()
        return RunStats(
            wall_time_s=wall,
            steps=nsteps,
            rhs_calls=nsteps * (4 if integrator == "rk4" else 1),
            integrator=integrator,
            timestep_s=self.model.opt.timestep,
        )

    def _controls(self, cmd: Commands, speed: np.ndarray, rolling_radius: float) -> np.ndarray:
        """Actuator controls at every step (rows) from the operator's commands and the travel ``speed`` (m/s): the
        steering servo takes the articulation request, the cylinders the piston velocities, and each axle's drive
        turns its wheels at its own speed for that articulation over ``rolling_radius`` (m)."""
        # the front axle centre runs on radius (lr + lf cos a) / sin a, the rear on (lf + lr cos a) / sin a
        front_ratio = (self.lr + self.lf * np.cos(cmd.artic)) / (self.lf + self.lr * np.cos(cmd.artic))
        ctrl = np.zeros((len(speed), self.model.nu))
        ctrl[:, self._act["steer"]] = cmd.artic
        ctrl[:, self._act["drive_rear"]] = speed / rolling_radius
        ctrl[:, self._act["drive_front"]] = speed * front_ratio / rolling_radius
        ctrl[:, self._act["lift"]] = cmd.lift_velocity
        ctrl[:, self._act["tilt"]] = cmd.tilt_velocity
        return ctrl


def _euler(r: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (rad, last axis) of rotation matrices ``r`` (..., 3, 3) = Rz(yaw) Ry(pitch) Rx(roll)."""
    return np.stack([np.arctan2(r[..., 2, 1], r[..., 2, 2]), np.arcsin(np.clip(-r[..., 2, 0], -1, 1)),
                     np.arctan2(r[..., 1, 0], r[..., 0, 0])], axis=-1)  # fmt: skip


class _Recorder:
    """Stores the raw state at the sample instants; :meth:`result` turns it into the signals (vectorised)."""

    SITES = ("axle_pivot", "boom_pivot", "bucket_pin", "bucket_lip", "payload", "lift_cyl_base", "boom_lift_pin")
    SITES += ("tilt_cyl_base", "crank_tilt_pin")

    def __init__(self, loader: FullLoader, data: mujoco.MjData, n: int, poses: bool = True) -> None:
        self.loader = loader
        self.data = data
        self.sites = [loader._site[name] for name in self.SITES] + loader._wheel_sites
        self.bodies = list(loader._body.values())
        self.rf, self.ff = loader._body["rear_frame"], loader._body["front_frame"]
        self.t = np.zeros(n)
        self.q = np.zeros((n, 2))  # artic, axle_roll
        self.site_pos = np.zeros((n, len(self.sites), 3))
        self.com_z = np.zeros(n)
        self.rot = np.zeros((n, 2, 3, 3))  # rear frame, front frame
        self.front_pos = np.zeros((n, 3))
        self.pose = np.zeros((n if poses else 0, len(self.bodies), 7))
        self.poses = poses
        self.loads = np.zeros((n, len(WHEELS)))
        self.yaw = np.zeros(n)  # rad, from the settled heading (wrapped)
        self.qadr = [loader._qadr["artic"], loader._qadr["axle_roll"]]
        self.i = 0
        try:
            con = capi.contacts(data)
        except capi.CApiError as err:
            raise BondbenchError(f"{loader.origin}: {err} (do the tyres touch the ground?)") from None
        d = data
        self.m, self.d = capi.address(loader.model), capi.address(d)
        self.views = (d.qpos, d.site_xpos, d.xipos, d.xmat, d.xpos, d.xquat, con.ncon, con.frame, con.geom)
        self.index = (np.array(self.qadr, dtype=np.int64), np.array(self.sites, dtype=np.int64),
                      np.array(self.bodies, dtype=np.int64), self.rf, self.ff,
                      np.array(loader._geom_wheel, dtype=np.int64))  # fmt: skip
        self.record = (self.t, self.q, self.site_pos, self.com_z, self.rot, self.front_pos, self.pose, self.loads)

    def sample(self) -> None:
        """Record the data's present state as the next sample (:func:`~bondbench.fullbody.loader.loop.sample`)."""
        loop.sample(self.m, self.d, self.i, self.views, self.index, self.record)
        self.i += 1

    def result(self, stats: RunStats, start: int = 0) -> SimResult:
        """The signals and poses of the samples ``start`` to the last one taken."""
        ld, n, i0 = self.loader, self.i, start
        s = ld._settle()
        site = {name: self.site_pos[i0:n, j] for j, name in enumerate(self.SITES)}
        wheels = self.site_pos[i0:n, len(self.SITES) :]
        rot_f = self.rot[i0:n, 1]
        euler = _euler(self.rot[i0:n, 0]) - s.euler
        self.yaw[i0:n] = euler[:, 2]  # unwrapped over every sample so far

        def local(p: np.ndarray) -> np.ndarray:  # world points -> front frame
            return np.einsum("nji,nj->ni", rot_f, p - self.front_pos[i0:n])

        def plane_angle(v: np.ndarray) -> np.ndarray:
            return np.arctan2(v[:, 2], v[:, 0])

        pivot, pin, lip = local(site["boom_pivot"]), local(site["bucket_pin"]), local(site["bucket_lip"])
        boom = plane_angle(pin - pivot)
        load = local(site["payload"])
        hub = wheels[..., 2] - terrain_height(ld.bumps, wheels[..., 0], wheels[..., 1])
        sig = {
            "t": self.t[i0:n].copy(),
            "heave": self.com_z[i0:n] - s.com_z,
            "roll": euler[:, 0],
            "pitch": euler[:, 1],
            "yaw": np.unwrap(self.yaw[:n])[i0:],
            "x": site["axle_pivot"][:, 0].copy(),
            "y": site["axle_pivot"][:, 1].copy(),
            "axle_roll": self.q[i0:n, 1].copy(),
            "artic": self.q[i0:n, 0].copy(),
            "boom_angle": boom,
            "bucket_angle": np.angle(np.exp(1j * (plane_angle(lip - pin) - boom))),
            "lift_cyl_len": np.linalg.norm(site["boom_lift_pin"] - site["lift_cyl_base"], axis=1),
            "tilt_cyl_len": np.linalg.norm(site["crank_tilt_pin"] - site["tilt_cyl_base"], axis=1),
            "load_x": load[:, 0],
            "load_z": load[:, 2],
        }
        for j, w in enumerate(WHEELS):
            sig[f"tyre_defl_{w}"] = s.hub_height[j] - hub[:, j]
        for j, w in enumerate(WHEELS):
            sig[f"tyre_load_{w}"] = self.loads[i0:n, j].copy()
        signals = {name: sig[name] for name in names_of(SIGNALS)}
        poses = {name: self.pose[i0:n, j].copy() for j, name in enumerate(ld._body)} if self.poses else {}
        return SimResult(model="fullbody", t=signals["t"], signals=signals, stats=stats, poses=poses)
