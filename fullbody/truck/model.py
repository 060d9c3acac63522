"""The three-body truck of seed 002 in MuJoCo: vertical rig (road plates) or drive-over (bump in contact).

Every run starts at rest at the static equilibrium with road = 0 (Newton on the inverse-dynamics residual),
reports every displacement from it, applies the discrete rear-suspension controllers at ``t_k = k Ts`` through
the actuators ``susp_act_rl/rr``, and raises :class:`~bondbench.fullbody.engine.PhysicsError` on any MuJoCo
warning. The road is driven kinematically: at the start of every chunk (the largest step count that divides
both the control and the output period) each road DOF gets its exact position and velocity, and a force that
gives it the chunk's mean acceleration (the road bodies are so heavy that the tyre forces cannot move them).
The chunks run in a compiled loop on MuJoCo's C API (:mod:`bondbench.fullbody.truck.loop`), controllers inside.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from bondbench.fullbody.bare import BareRun
from bondbench.fullbody.capi import address
from bondbench.fullbody.engine import apply_setting, check, integrator_name, load_spec, step
from bondbench.fullbody.statics import static_equilibrium
from bondbench.fullbody.truck import loop
from bondbench.fullbody.truck.control import RearControl
from bondbench.fullbody.truck.scene import Bump, build_drive, build_rig
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import BondbenchError, ModelFileError, SimulationError
from bondbench.mjcf.files import numeric
from bondbench.mjcf.names import WHEELS, Inputs
from bondbench.mjcf.results import RunStats, SimResult, Sink
from bondbench.mjcf.timing import steps_per, stream_parts
from bondbench.mjcf.truck.control import Gains, laws
from bondbench.mjcf.truck.names import BODIES, POINTS, SCENES, SIGNALS

AXES = ("heave", "roll", "pitch")
POSE_BODIES = BODIES + tuple(f"tyre_{w}" for w in WHEELS)
LINEARISATION_STEP = 1e-5  # s, Euler step of the discrete map behind eigenvalues()
EQUILIBRIUM_TOL = 1e-9  # residual force tolerance, relative to the truck's weight


@dataclass(frozen=True)
class _Layout:
    """Where the contract's names live in one compiled model (qpos/dof addresses, ids)."""

    body_qpos: dict[str, int]  # "<body>_<axis>" -> qpos address
    body_dof: dict[str, int]  # "<body>_<axis>" -> dof address
    point: dict[str, int]  # measuring point (POINTS) -> site id
    tyre_qpos: dict[str, int]
    tyre_dof: dict[str, int]
    susp: dict[str, int]  # wheel -> tendon id
    tyre_tendon: dict[str, int]  # wheel -> tendon id (vertical rig only)
    actuator: dict[str, int]  # "rl"/"rr" -> actuator id
    road_qpos: np.ndarray  # kinematically driven DOFs: rig plates fl fr rl rr, or the drive-over road_x
    road_dof: np.ndarray
    free_dofs: np.ndarray  # every other DOF (the truck)

    @classmethod
    def of(cls, model: mujoco.MjModel, rig: str, origin: str | Path) -> _Layout:
        def get(kind: str, name: str):
            try:
                return getattr(model, kind)(name)
            except KeyError:
                raise ModelFileError(f"{origin}: missing {kind} '{name}' (truck contract)") from None

        body_joint = {f"{b}_{a}": get("joint", f"{b}_{a}") for b in BODIES for a in AXES}
        for site, body in POINTS.items():
            if get("site", site).bodyid[0] != get("body", body).id:
                raise ModelFileError(f"{origin}: site '{site}' must belong to body '{body}' (truck contract)")
        tyre = {w: get("joint", f"tyre_{w}_heave") for w in WHEELS}
        roads = [get("joint", f"road_{w}_z") for w in WHEELS] if rig == "vertical" else [get("joint", "road_x")]
        road_dof = np.array([int(j.dofadr[0]) for j in roads])
        return cls(
            body_qpos={key: int(j.qposadr[0]) for key, j in body_joint.items()},
            body_dof={key: int(j.dofadr[0]) for key, j in body_joint.items()},
            point={site: get("site", site).id for site in POINTS},
            tyre_qpos={w: int(j.qposadr[0]) for w, j in tyre.items()},
            tyre_dof={w: int(j.dofadr[0]) for w, j in tyre.items()},
            susp={w: get("tendon", f"susp_{w}").id for w in WHEELS},
            tyre_tendon={w: get("tendon", f"tyre_{w}").id for w in WHEELS} if rig == "vertical" else {},
            actuator={w: get("actuator", f"susp_act_{w}").id for w in ("rl", "rr")},
            road_qpos=np.array([int(j.qposadr[0]) for j in roads]),
            road_dof=road_dof,
            free_dofs=np.setdiff1d(np.arange(model.nv), road_dof),
        )


@dataclass
class _Scene:
    """One compiled scene with its layout and static equilibrium (qpos, tendon lengths)."""

    model: mujoco.MjModel
    layout: _Layout
    qpos_eq: np.ndarray
    length_eq: np.ndarray


class FullTruck:
    """The truck in MuJoCo; build with :meth:`from_mjcf`, run with :meth:`simulate`."""

    def __init__(self, spec: mujoco.MjSpec, origin: Path, rig: str) -> None:
        self.origin, self.rig, self._spec = origin, rig, spec
        self._scenes: dict[Bump | None, _Scene] = {}
        self._flat = self._scene(None)
        self.model = self._flat.model
        self.gains = Gains.from_model(self.model, origin)
        self._stable_step: bool | None = None

    @classmethod
    def from_mjcf(
        cls,
        path: str | Path | None = None,
        rig: str = "vertical",
        integrator: str | None = None,
        timestep: float | None = None,
    ) -> FullTruck:
        """Load a truck scene (default: the built-in ``scene_rig.xml`` or ``scene.xml`` for ``rig``).

        Parameters
        ----------
        path: a truck scene MJCF; ``rig``: ``"vertical"`` (road plates) or ``"drive"`` (contact drive-over);
        ``integrator`` (``euler``, ``implicit``, ``implicitfast``, ``rk4``) and ``timestep`` (s) override the
        MJCF's ``<option>``.

        Raises
        ------
        BondbenchError for an unknown rig or integrator or a bad timestep; ModelFileError for a missing, broken
        or contract-breaking MJCF.
        """
        if rig not in SCENES:
            raise BondbenchError(f"rig: unknown '{rig}' (valid: {', '.join(SCENES)})")
        origin = Path(path) if path is not None else model_path("truck", SCENES[rig])
        spec = load_spec(origin)
        apply_setting(spec, integrator, timestep)
        return cls(spec, origin, rig)

    # ---- model building ----------------------------------------------------------------------------------

    def _scene(self, bump: Bump | None) -> _Scene:
        if bump in self._scenes:
            return self._scenes[bump]
        spec = self._spec.copy()
        if self.rig == "vertical":
            model = build_rig(spec, self.origin)
        else:
            model = build_drive(spec, bump, self.origin)
        layout = _Layout.of(model, self.rig, self.origin)
        data = mujoco.MjData(model)
        if bump is None:
            self._equilibrium(model, layout, data)
        else:
            data.qpos[:] = self._flat.qpos_eq
        mujoco.mj_forward(model, data)
        scene = _Scene(model, layout, data.qpos.copy(), data.ten_length.copy())
        self._scenes[bump] = scene
        return scene

    def _equilibrium(self, model: mujoco.MjModel, layout: _Layout, data: mujoco.MjData) -> None:
        """Static equilibrium with road = 0: each tyre starts pressed in by its mean share of the weight."""
        weight = truck_weight(model)
        press = weight / len(WHEELS) / numeric(model, "tyre_stiffness", self.origin)
        for w in WHEELS:
            data.qpos[layout.tyre_qpos[w]] -= press
        static_equilibrium(model, data, layout.free_dofs, EQUILIBRIUM_TOL * weight, name=str(self.origin))

    def _check_step_stability(self) -> None:
        """Refuse (SimulationError) an integrator/timestep whose step map grows a mode the passive truck damps.

        MuJoCo warns only once the state blows past its limits; a mildly unstable step (RK4 at 1 ms, Euler at
        0.5 ms on this truck) would otherwise return a finite but meaningless trajectory. Checked once.
        """
        if self._stable_step:
            return
        model, dt = self.model, float(self.model.opt.timestep)
        lam = self.eigenvalues()
        if np.max(lam.real) >= 0.0:
            return  # the model itself is unstable: the stepping loop reports its divergence
        if model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            z = lam * dt
            growth = np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)
        else:
            growth = np.abs(self._step_map_eigenvalues())
        worst = int(np.argmax(growth))
        if growth[worst] > 1.0 + 1e-9:
            fastest = lam[np.argmax(np.abs(lam))]
            raise SimulationError(
                f"{self.origin}: {integrator_name(model)} at timestep {dt:g} s is numerically unstable for this "
                f"truck (a step multiplies a damped mode by {growth[worst]:.4g}; fastest mode {fastest:.4g} 1/s); "
                "use a smaller timestep"
            )
        self._stable_step = True

    def _step_map_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of one step of the model's own (non-RK4) integrator, truck DOFs only."""
        model = self.model
        data = mujoco.MjData(model)
        data.qpos[:] = self._flat.qpos_eq
        mujoco.mj_forward(model, data)
        nx = 2 * model.nv + model.na
        a = np.zeros((nx, nx))
        mujoco.mjd_transitionFD(model, data, 1e-6, True, a, None, None, None)
        free = self._flat.layout.free_dofs
        keep = np.concatenate([free, model.nv + free])
        return np.linalg.eigvals(a[np.ix_(keep, keep)])

    @property
    def integrator_name(self) -> str:
        """The integrator in use: ``euler``, ``implicit``, ``implicitfast`` or ``rk4``."""
        return integrator_name(self.model)

    @property
    def timestep(self) -> float:
        """The simulation step (s)."""
        return float(self.model.opt.timestep)

    # ---- public API --------------------------------------------------------------------------------------

    def counts(self) -> dict[str, int]:
        """Size of the model: DOFs (nv, road DOFs included), driven (road) DOFs, constraint rows at
        equilibrium (the tyre contacts of the drive-over), bodies (world excluded), tendons, actuators."""
        model, scene = self.model, self._flat
        data = mujoco.MjData(model)
        data.qpos[:] = scene.qpos_eq
        mujoco.mj_forward(model, data)
        return {
            "dof": int(model.nv),
            "driven_dof": int(scene.layout.road_dof.size),
            "constraints": int(data.nefc),
            "bodies": int(model.nbody - 1),
            "tendons": int(model.ntendon),
            "actuators": int(model.nu),
        }

    def eigenvalues(self) -> np.ndarray:
        """Continuous-time eigenvalues (1/s) of the passive truck linearised at equilibrium, road held.

        From ``mujoco.mjd_transitionFD`` of one semi-implicit Euler step (``LINEARISATION_STEP`` s, implicit
        damping off), whose velocity rows are exactly ``v' = v + dt (K q + D v)``: the continuous matrix
        ``[[0, I], [K, D]]`` is recovered from them without integrator error, restricted to the truck DOFs
        (the driven road DOFs removed). Sorted by ``numpy.sort_complex``.
        """
        model = copy.deepcopy(self.model)
        model.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_EULERDAMP
        model.opt.timestep = LINEARISATION_STEP
        data = mujoco.MjData(model)
        data.qpos[:] = self._flat.qpos_eq
        mujoco.mj_forward(model, data)
        nv = model.nv
        a = np.zeros((2 * nv + model.na, 2 * nv + model.na))
        mujoco.mjd_transitionFD(model, data, 1e-6, True, a, None, None, None)
        free = self._flat.layout.free_dofs
        stiff = a[np.ix_(nv + free, free)] / LINEARISATION_STEP
        damp = (a[np.ix_(nv + free, nv + free)] - np.eye(free.size)) / LINEARISATION_STEP
        n = free.size
        cont = np.block([[np.zeros((n, n)), np.eye(n)], [stiff, damp]])
        return np.sort_complex(np.linalg.eigvals(cont))

    def simulate(
        self,
        inputs: Inputs | None,
        duration: float,
        control: str = "passive",
        sample_rate: float = 1000.0,
        bump: dict | None = None,
        sink: Sink | None = None,
        poses: bool = True,
    ) -> SimResult:
        """Run one scenario from static equilibrium; signals sampled at ``t = k / sample_rate``, k = 0..N.

        Parameters
        ----------
        inputs: vertical rig: ``inputs(t)`` gives ``road_<w>`` (m) and ``road_rate_<w>`` (m/s), vectorised over
        ``t``; unused by the drive-over. duration (s); control: ``passive``, ``p``, ``pid`` or ``paper``;
        sample_rate (Hz): its period must be a whole number of steps; bump: drive-over only,
        ``{"height": H, "length": L, "speed": V}`` (m, m, m/s); the front tyres' contact points reach the bump
        start at t = 0 (the run starts one tyre radius of travel earlier, at rest, and that lead-in is not
        sampled), the rear ones A/V later.
        sink: called with consecutive parts of the result as the run goes (``mjcf.timing.stream_parts``: each
        under ``STREAM_SECONDS`` of samples; their stats the run's, with the wall time so far); the result is
        their join. poses: False leaves ``SimResult.poses`` empty (they are for the 3D view; a timed run skips them).

        Returns
        -------
        SimResult (model ``"fullbody"``) with every signal of ``SIGNALS``, poses of the truck bodies
        (and ``road`` for the drive-over) and RunStats of the stepping loop.

        Raises
        ------
        BondbenchError for bad arguments or inputs; PhysicsError if MuJoCo warns or the state diverges.
        """
        scene, plan, drive, road = self._prepare(inputs, duration, control, sample_rate, bump)
        model = scene.model
        t_out = plan.t_out
        roads = _rig_road_heights(inputs, t_out) if road is None else _drive_road_heights(model, road, t_out)
        parts: list[SimResult] = []

        def emit(start: int, stop: int, wall: float) -> None:
            rows = record.rows(start, stop)
            signals = self._signals(scene, rows, {w: v[start:stop] for w, v in roads.items()})
            part = SimResult("fullbody", t_out[start:stop], signals, _stats(model, plan, wall),
                             self._poses(scene, rows.qpos) if poses else {})  # fmt: skip
            parts.append(part)
            sink(part)

        record = _Record(model, plan.n_out + 1)
        wall = self._run(scene, plan, drive, RearControl(self.gains, control), record, emit if sink else None)
        stats = _stats(model, plan, wall)
        if sink is not None:
            return SimResult.joined(parts, stats)
        signals = self._signals(scene, record, roads)
        return SimResult("fullbody", t_out, signals, stats, self._poses(scene, record.qpos) if poses else {})

    def _prepare(self, inputs: Inputs | None, duration: float, control: str, sample_rate: float,
                 bump: dict | None) -> tuple[_Scene, _Plan, _RoadDrive, Bump | None]:  # fmt: skip
        """The scene, time grid and road drive of one run (arguments of :meth:`simulate`), checked."""
        active = laws(control, "full truck")
        if not (duration > 0.0 and sample_rate > 0.0):
            raise BondbenchError(f"simulate: need duration > 0 and sample_rate > 0 (got {duration}, {sample_rate})")
        if self.rig == "vertical" and inputs is None:
            raise BondbenchError("simulate: the vertical rig needs inputs (road_<w>, road_rate_<w>)")
        if self.rig == "drive" and bump is None:
            raise BondbenchError("simulate: the drive-over needs bump = {height, length, speed}")
        road = Bump.from_dict(bump) if self.rig == "drive" else None
        self._check_step_stability()
        scene = self._scene(road)
        plan = _Plan.of(scene.model, duration, sample_rate, self.gains.ts if active else None, road)
        return scene, plan, _RoadDrive.of(scene, plan, inputs, road), road

    def bare_run(self, inputs: Inputs | None, duration: float, control: str = "passive", sample_rate: float = 1000.0,
                 bump: dict | None = None) -> BareRun:  # fmt: skip
        """The MuJoCo steps of :meth:`simulate`'s run (same arguments) from its start state, bare: the road where
        it starts and held (the rig has no contacts, so a step costs what it costs in the run)."""
        scene, plan, drive, _ = self._prepare(inputs, duration, control, sample_rate, bump)
        data = mujoco.MjData(scene.model)
        data.qpos[:] = scene.qpos_eq
        data.time = plan.t_chunk[0]
        data.qpos[scene.layout.road_qpos], data.qvel[scene.layout.road_dof] = drive.q[0], drive.v[0]
        return BareRun.of(scene.model, data, plan.n_chunks * plan.chunk)

    def _run(self, scene: _Scene, plan: _Plan, drive: _RoadDrive, ctrl: RearControl, record: _Record,
             emit: Callable[[int, int, float], None] | None = None) -> float:  # fmt: skip
        """Step ``scene`` through ``plan`` with the road driven kinematically and the controllers sampled into
        ``record`` (the compiled loop of :mod:`bondbench.fullbody.truck.loop`); ``emit(start, stop, wall)`` (if
        given) is called once samples ``start:stop`` of a streamed part are recorded. Returns the wall time (s)
        of the stepping loop (emitting excluded)."""
        model, layout = scene.model, scene.layout
        data = mujoco.MjData(model)
        data.qpos[:] = scene.qpos_eq
        data.time = plan.t_chunk[0]
        ends = {stop - 1: start for start, stop in stream_parts(plan.n_out + 1, plan.sample_rate)}
        stop = np.zeros(plan.n_out + 1, dtype=bool)  # samples after which the kernel returns: parts' ends, the last
        stop[list(ends) if emit is not None else -1] = True
        rk4 = model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
        grid = (plan.n_chunks, plan.n_pre, plan.chunk, plan.out_every, plan.ctrl_every, rk4)
        road = (layout.road_qpos, layout.road_dof, drive.q, drive.v, drive.f)
        warnings = data.warning.number
        views = (data.qpos, data.qvel, data.qacc, data.qfrc_applied, data.ctrl, data.ten_length, data.ten_velocity,
                 data.qfrc_constraint, warnings, model.opt.gravity)  # fmt: skip
        wheels = list(ctrl.loops)
        pid, gains, states = ctrl.arrays()
        control = (np.array([layout.actuator[w] for w in wheels], dtype=np.int64),
                   np.array([layout.susp[w] for w in wheels], dtype=np.int64),
                   np.array([scene.length_eq[layout.susp[w]] for w in wheels], dtype=float), pid, gains, ctrl.gains.ts,
                   states)  # fmt: skip
        rec = (record.time, record.qpos, record.qvel, record.qacc, record.length, record.velocity, record.ctrl,
               record.constraint, record.point, record.point_taken)  # fmt: skip
        sites = np.array(list(layout.point.values()), dtype=np.int32)
        name = f"{self.origin.name} ({self.rig})"
        m, d = address(model), address(data)
        spent, k = 0.0, 0
        start = time.perf_counter()
        while k <= plan.n_chunks:
            k = loop.run(m, d, k, grid, road, views, control, rec, sites, stop)
            i = (k - plan.n_pre) // plan.out_every
            if np.count_nonzero(warnings):  # every warning since the previous sample
                check(model, data, name)
            if emit is not None and i in ends:
                paused = time.perf_counter()
                emit(ends[i], i + 1, paused - start - spent)
                spent += time.perf_counter() - paused
            k += 1
        return time.perf_counter() - start - spent

    def stepper(self, inputs: Inputs, period: float, control: str = "passive") -> FullTruckStepper:
        """A step interface on the vertical rig over the road ``inputs(t)``: :meth:`FullTruckStepper.step`
        advances whole periods ``period`` (s, a multiple of the timestep); ``control`` runs the contract's
        controllers (``passive``: the caller's actions drive ``susp_act_rl/rr``)."""
        if self.rig != "vertical":
            raise BondbenchError("stepper: only the vertical rig steps (the drive-over has a lead-in)")
        self._check_step_stability()
        return FullTruckStepper(self, inputs, period, control)

    # ---- signals -----------------------------------------------------------------------------------------

    def _signals(self, scene: _Scene, rec: _Record, roads: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        model, layout, q_eq, len_eq = scene.model, scene.layout, scene.qpos_eq, scene.length_eq
        out = {key: rec.qpos[:, adr] - q_eq[adr] for key, adr in layout.body_qpos.items()}
        active = _active_tendon_force(model, rec.ctrl)
        for w in WHEELS:
            tid = layout.susp[w]
            spring = model.tendon_stiffness[tid] * (model.tendon_lengthspring[tid, 0] - rec.length[:, tid])
            force = spring - model.tendon_damping[tid] * rec.velocity[:, tid]
            if w in layout.actuator:
                force = force + active[:, layout.actuator[w]]
            out[f"susp_defl_{w}"] = len_eq[tid] - rec.length[:, tid]
            out[f"susp_force_{w}"] = force
            out[f"tyre_defl_{w}"] = roads[w] - (rec.qpos[:, layout.tyre_qpos[w]] - q_eq[layout.tyre_qpos[w]])
            if self.rig == "vertical":
                tid = layout.tyre_tendon[w]
                spring = model.tendon_stiffness[tid] * (model.tendon_lengthspring[tid, 0] - rec.length[:, tid])
                out[f"tyre_load_{w}"] = spring - model.tendon_damping[tid] * rec.velocity[:, tid]
            else:
                out[f"tyre_load_{w}"] = rec.constraint[:, layout.tyre_dof[w]].copy()
        out.update(self._accelerations(scene, rec))
        out["t"] = rec.time
        return {s.name: out[s.name] for s in SIGNALS}

    def _accelerations(self, scene: _Scene, rec: _Record) -> dict[str, np.ndarray]:
        """Body accelerations ``<body>_<dof>_acc`` from the sampled ``qacc`` (m/s^2, rad/s^2), and each measuring
        point's ``<point>_<axis>_acc`` (m/s^2, world axes, gravity excluded) from MuJoCo's site acceleration
        (``mj_rnePostConstraint``, ``mj_objectAcceleration``) at the sampled state and ``qacc``."""
        model, layout = scene.model, scene.layout
        out = {f"{key}_acc": rec.qacc[:, dof].copy() for key, dof in layout.body_dof.items()}
        sites = list(layout.point.values())
        data = mujoco.MjData(model)
        for i in np.flatnonzero(~rec.point_taken):  # samples the loop did not take them at: from the record
            data.qpos[:], data.qvel[:] = rec.qpos[i], rec.qvel[i]
            # what the site acceleration reads: positions, com frames and velocities (not the whole forward)
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            mujoco.mj_comVel(model, data)
            data.qacc[:] = rec.qacc[i]
            _site_accelerations(model, data, sites, rec.point[i])
        for j, name in enumerate(layout.point):
            for k, axis in enumerate("xyz"):
                out[f"{name}_{axis}_acc"] = rec.point[:, j, k].copy()
        return out

    def _poses(self, scene: _Scene, qpos_rows: np.ndarray) -> dict[str, np.ndarray]:
        """World poses [x y z qw qx qy qz] of the qpos0 bodies displaced by their motion from equilibrium, one
        row per row of ``qpos_rows``."""
        model, layout = scene.model, scene.layout
        names = POSE_BODIES + (("road",) if self.rig == "drive" else ())
        ids = [model.body(b).id for b in names]
        data = mujoco.MjData(model)
        poses = np.empty((len(names), qpos_rows.shape[0], 7))
        free = layout.free_dofs  # hinge and slide joints only: qpos and dof addresses coincide
        for i, qpos in enumerate(qpos_rows):
            data.qpos[:] = qpos
            data.qpos[free] = model.qpos0[free] + qpos[free] - scene.qpos_eq[free]
            mujoco.mj_kinematics(model, data)
            poses[:, i, :3] = data.xpos[ids]
            poses[:, i, 3:] = data.xquat[ids]
        return dict(zip(names, poses, strict=True))


@dataclass(frozen=True)
class _Plan:
    """The time grid of one run: the model steps ``chunk`` timesteps ``dt`` (s) at a time, the least common
    period of the output samples and the controller; ``n_pre`` chunks of lead-in (drive-over) come before t = 0
    and are not sampled."""

    dt: float
    chunk: int
    n_pre: int
    n_chunks: int
    n_out: int
    out_every: int
    ctrl_every: int  # chunks between controller samples (0: no controller)
    t_chunk: np.ndarray  # s, start of each chunk (negative in the lead-in)
    t_out: np.ndarray  # s, sample times
    sample_rate: float  # Hz

    @classmethod
    def of(cls, model: mujoco.MjModel, duration: float, sample_rate: float, ctrl_period: float | None,
           road: Bump | None) -> _Plan:  # fmt: skip
        dt = float(model.opt.timestep)
        out_steps = steps_per(1.0 / sample_rate, dt, "sample period 1/sample_rate")
        ctrl_steps = steps_per(ctrl_period, dt, "controller period 1/ctrl_rate_hz") if ctrl_period else 0
        chunk = math.gcd(out_steps, ctrl_steps) if ctrl_steps else out_steps
        n_out = round(duration * sample_rate)
        period = round(chunk * dt, 12)  # s; 3 x (1/3 ms) is 1 ms, not 0.999... ms
        n_pre = math.ceil(_tyre_radius(model) / road.speed / period - 1e-9) if road is not None else 0
        n_chunks = n_pre + n_out * out_steps // chunk
        return cls(
            dt=dt,
            chunk=chunk,
            n_pre=n_pre,
            n_chunks=n_chunks,
            n_out=n_out,
            out_every=out_steps // chunk,
            ctrl_every=ctrl_steps // chunk if ctrl_steps else 0,
            t_chunk=(np.arange(n_chunks + 1) - n_pre) * period,
            t_out=np.arange(n_out + 1) / sample_rate,
            sample_rate=sample_rate,
        )

    @property
    def period(self) -> float:
        """Length of one chunk (s)."""
        return round(self.chunk * self.dt, 12)


@dataclass(frozen=True)
class _RoadDrive:
    """The road plates' (or moving road's) position (m), velocity (m/s) at each chunk start and the force (N)
    that gives each chunk its velocity change."""

    q: np.ndarray
    v: np.ndarray
    f: np.ndarray

    @classmethod
    def of(cls, scene: _Scene, plan: _Plan, inputs: Inputs | None, road: Bump | None) -> _RoadDrive:
        if road is None:
            q, v = _rig_road(inputs, plan.t_chunk)
        else:
            v = np.full((plan.n_chunks + 1, 1), -road.speed)
            q = -road.speed * plan.t_chunk[:, None]
        mass = _dof_mass(scene.model, scene.layout.road_dof)
        return cls(q, v, mass * np.diff(v, axis=0) / plan.period)


class _Record:
    """Sampled raw state of one run (one row per output sample)."""

    def __init__(self, model: mujoco.MjModel, n: int) -> None:
        self.point = np.empty((n, len(POINTS), 3))  # measuring points' accelerations (m/s^2, world, no gravity)
        self.point_taken = np.zeros(n, dtype=bool)
        self.time = np.empty(n)
        self.qpos = np.empty((n, model.nq))
        self.qvel = np.empty((n, model.nv))
        self.qacc = np.empty((n, model.nv))
        self.length = np.empty((n, model.ntendon))
        self.velocity = np.empty((n, model.ntendon))
        self.ctrl = np.empty((n, model.nu))
        self.constraint = np.empty((n, model.nv))

    def rows(self, start: int, stop: int) -> _Record:
        """Samples ``start:stop`` (views)."""
        part = object.__new__(_Record)
        for key, value in vars(self).items():
            setattr(part, key, value[start:stop])
        return part

    def take(self, data: mujoco.MjData, i: int) -> None:
        self.time[i] = data.time
        self.qpos[i] = data.qpos
        self.qvel[i] = data.qvel
        self.qacc[i] = data.qacc
        self.length[i] = data.ten_length
        self.velocity[i] = data.ten_velocity
        self.ctrl[i] = data.ctrl
        self.constraint[i] = data.qfrc_constraint


def _site_accelerations(model: mujoco.MjModel, data: mujoco.MjData, sites: list[int], out: np.ndarray) -> None:
    """Each site's linear acceleration (m/s^2, world axes, gravity excluded) into the rows of ``out`` from
    ``data``'s positions, com frames, velocities and ``qacc`` (``mj_rnePostConstraint``, ``mj_objectAcceleration``)."""
    mujoco.mj_rnePostConstraint(model, data)
    acc = np.empty(6)
    for row, site in enumerate(sites):
        mujoco.mj_objectAcceleration(model, data, mujoco.mjtObj.mjOBJ_SITE, site, acc, 0)
        out[row] = acc[3:] + model.opt.gravity  # the world's cacc holds -gravity


def _span(index: np.ndarray) -> slice | np.ndarray:
    """``index`` as a slice where it is contiguous (a cheaper assignment per chunk)."""
    if len(index) and np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        return slice(int(index[0]), int(index[0]) + len(index))
    return index


def _stats(model: mujoco.MjModel, plan: _Plan, wall: float) -> RunStats:
    steps = plan.n_chunks * plan.chunk
    return RunStats(
        wall_time_s=wall,
        steps=steps,
        rhs_calls=steps * (4 if model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 else 1),
        integrator=integrator_name(model),
        timestep_s=plan.dt,
    )


def truck_weight(model: mujoco.MjModel) -> float:
    """Weight (N) of the truck: the bodies of the contract, read from the compiled model."""
    return float(sum(model.body(b).mass[0] for b in POSE_BODIES)) * float(-model.opt.gravity[2])


def _tyre_radius(model: mujoco.MjModel) -> float:
    return max(float(model.geom(f"tyre_{w}").size[0]) for w in WHEELS)


def _dof_mass(model: mujoco.MjModel, dofs: np.ndarray) -> np.ndarray:
    """Diagonal of the joint-space inertia for ``dofs`` (kg): body mass plus armature of a road DOF."""
    return np.array([model.body_mass[model.dof_bodyid[d]] + model.dof_armature[d] for d in dofs])


def _active_tendon_force(model: mujoco.MjModel, ctrl: np.ndarray) -> np.ndarray:
    """Force (N) each motor puts on its tendon for the recorded ``ctrl`` (clamped to ctrlrange if limited)."""
    limited = model.actuator_ctrllimited.astype(bool)
    lo = np.where(limited, model.actuator_ctrlrange[:, 0], -np.inf)
    hi = np.where(limited, model.actuator_ctrlrange[:, 1], np.inf)
    return np.clip(ctrl, lo, hi) * model.actuator_gainprm[:, 0] * model.actuator_gear[:, 0]


def _evaluate(inputs: Inputs, t: np.ndarray) -> dict[str, np.ndarray]:
    values = inputs(t)
    out = {}
    for w in WHEELS:
        for key in (f"road_{w}", f"road_rate_{w}"):
            if key not in values:
                raise BondbenchError(f"inputs: missing '{key}' (truck inputs are road_<w>, road_rate_<w>)")
            v = np.broadcast_to(np.asarray(values[key], dtype=float), t.shape)
            if not np.isfinite(v).all():
                bad = t[~np.isfinite(v)][0]
                raise BondbenchError(f"inputs: '{key}' is not finite at t = {bad:.6g} s")
            out[key] = v
    return out


def _rig_road(inputs: Inputs, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Plate positions and velocities (chunks x 4, order fl fr rl rr) at the chunk starts."""
    v = _evaluate(inputs, t)
    return (
        np.stack([v[f"road_{w}"] for w in WHEELS], axis=1),
        np.stack([v[f"road_rate_{w}"] for w in WHEELS], axis=1),
    )


def _rig_road_heights(inputs: Inputs, t: np.ndarray) -> dict[str, np.ndarray]:
    v = _evaluate(inputs, t)
    return {w: v[f"road_{w}"] for w in WHEELS}


def _drive_road_heights(model: mujoco.MjModel, bump: Bump, t: np.ndarray) -> dict[str, np.ndarray]:
    """Bump height under each tyre's qpos0 contact point (the point-follower road of the reduced model)."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    x = {w: data.site(f"tyre_contact_{w}").xpos[0] for w in WHEELS}
    front = max(x.values())
    return {w: bump.profile(bump.speed * t - (front - x[w])) for w in WHEELS}


class FullTruckStepper:
    """The full truck one period at a time, step for step the loop of :meth:`FullTruck.simulate` on the
    vertical rig: at each period's start the road plates get their position, velocity and mean-acceleration
    force, ``mj_step1``, the controller (or the held action) sets ``ctrl``, ``mj_step2`` and the rest of the
    period. ``signals()`` reads every signal of ``SIGNALS`` at the present time with the present ``ctrl``.
    """

    def __init__(self, truck: FullTruck, inputs: Inputs, period: float, control: str) -> None:
        self.truck, self.inputs, self.control = truck, inputs, control
        self.scene = truck._scene(None)
        self.model = self.scene.model
        self.dt = float(self.model.opt.timestep)
        self.chunk = steps_per(period, self.dt, "full truck: step period")
        self.period = round(self.chunk * self.dt, 12)
        if control != "passive" and self.chunk != steps_per(truck.gains.ts, self.dt, "controller period"):
            raise BondbenchError(f"full truck: the controllers step at their own period {truck.gains.ts:g} s")
        lay = self.scene.layout
        self.actuators = () if laws(control, "full truck") else tuple(self.model.actuator(i).name for i in
                                                                       lay.actuator.values())  # fmt: skip
        self._mass = _dof_mass(self.model, lay.road_dof)
        self._susp_eq = {w: self.scene.length_eq[lay.susp[w]] for w in lay.actuator}
        self._rk4 = self.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
        self._name = f"{truck.origin.name} ({truck.rig})"
        self.data = mujoco.MjData(self.model)
        self.reset()

    def reset(self) -> None:
        """Back to static equilibrium at t = 0, controllers cleared, actions zero."""
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:] = self.scene.qpos_eq
        self._k = 0
        self._ready = False
        self._ctrl = RearControl(self.truck.gains, self.control)

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self._k * self.period

    def _prepare(self) -> None:
        """Road at the period start, positions and velocities (``mj_step1``) and the controllers' forces; once."""
        if self._ready:
            return
        model, data, lay = self.model, self.data, self.scene.layout
        t = np.array([self._k, self._k + 1]) * self.period
        q, v = _rig_road(self.inputs, t)
        data.qpos[lay.road_qpos] = q[0]
        data.qvel[lay.road_dof] = v[0]
        data.qfrc_applied[lay.road_dof] = self._mass * np.diff(v, axis=0)[0] / self.period
        if self._rk4:
            mujoco.mj_forward(model, data)
        else:
            mujoco.mj_step1(model, data)
        for w in self._ctrl.loops:
            data.ctrl[lay.actuator[w]] = self._ctrl.force(w, self._susp_eq[w] - data.ten_length[lay.susp[w]])
        self._ready = True

    def step(self, action: dict[str, float] | None = None, n: int = 1) -> None:
        """Advance ``n`` periods with ``action`` (actuator name -> ctrl, N, compression +) held; a PhysicsError
        on any MuJoCo warning."""
        unknown = set(action or {}) - set(self.actuators)
        if unknown:
            raise BondbenchError(f"full truck: no actuator {sorted(unknown)} to drive (actuators: "
                                 f"{list(self.actuators)})")  # fmt: skip
        model, data = self.model, self.data
        for name, value in (action or {}).items():
            data.ctrl[model.actuator(name).id] = value
        for _ in range(n):
            self._prepare()
            if self._rk4:
                step(model, data, self.chunk, self._name)
            else:
                mujoco.mj_step2(model, data)
                if self.chunk > 1:
                    step(model, data, self.chunk - 1, self._name)
                else:
                    check(model, data, self._name)
            self._k += 1
            self._ready = False

    def signals(self) -> dict[str, float]:
        """Every signal of ``SIGNALS`` (units there) at the present time."""
        self._prepare()
        model, data = self.model, mujoco.MjData(self.model)
        for field in ("qpos", "qvel", "qfrc_applied", "ctrl"):
            getattr(data, field)[:] = getattr(self.data, field)
        data.time = self.data.time
        mujoco.mj_forward(model, data)  # the sample's acceleration and constraint forces, as mj_step2 gets them
        rec = _Record(model, 1)
        rec.take(data, 0)
        roads = _rig_road_heights(self.inputs, np.array([self._k]) / (1.0 / self.period))  # as t_out = k/rate
        return {name: float(v[0]) for name, v in self.truck._signals(self.scene, rec, roads).items()}

    def poses(self) -> dict[str, np.ndarray]:
        """World pose [x, y, z, qw, qx, qy, qz] of each body of the batch run's poses at the present time."""
        return {name: pose[0] for name, pose in self.truck._poses(self.scene, self.data.qpos[None]).items()}
