"""The quarter-car in MuJoCo on the vertical rig of ``mjcf/quarter_car/scene.xml``.

Every run starts at rest at the static equilibrium with road = 0 (Newton on the inverse-dynamics residual)
and reports every displacement from it; any MuJoCo warning raises
:class:`~bondbench.fullbody.engine.PhysicsError`. The road plate is driven kinematically: before every step it
gets its exact position and velocity and a force that gives it the step's mean acceleration (the plate is so
heavy that the tyre force cannot move it). The steps run in a compiled loop on MuJoCo's C API
(:mod:`bondbench.fullbody.quarter_car.loop`).
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from bondbench.fullbody import rollout
from bondbench.fullbody.bare import BareRun
from bondbench.fullbody.capi import address
from bondbench.fullbody.engine import apply_setting, check, compile_spec, integrator_name, load_spec
from bondbench.fullbody.quarter_car import loop
from bondbench.fullbody.statics import static_equilibrium
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import BondbenchError, ModelFileError
from bondbench.mjcf.names import evaluate_inputs, names_of
from bondbench.mjcf.quarter_car.contract import Actuator, suspension_actuator
from bondbench.mjcf.quarter_car.names import INPUTS, SIGNALS
from bondbench.mjcf.results import RunStats, SimResult, Sink
from bondbench.mjcf.timing import steps_per, stream_parts

BODIES = ("body", "wheel")  # the machine's bodies (the scene adds the road plate)
LINEARISATION_STEP = 1e-5  # s, Euler step of the discrete map behind eigenvalues()
EQUILIBRIUM_TOL = 1e-9  # residual force tolerance, relative to the weight


@dataclass(frozen=True)
class _Layout:
    """Where the contract's names live in the compiled scene (qpos/dof addresses, tendon ids)."""

    qpos: dict[str, int]  # body -> qpos address of its heave joint
    road_qpos: int
    road_dof: int
    free_dofs: np.ndarray  # every DOF but the driven road plate
    susp: int
    tyre: int
    actuator: Actuator | None  # the active suspension force (None: a passive scene)

    @classmethod
    def of(cls, model: mujoco.MjModel, origin: str | Path) -> _Layout:
        def get(kind: str, name: str):
            try:
                return getattr(model, kind)(name)
            except KeyError:
                raise ModelFileError(f"{origin}: missing {kind} '{name}' (quarter-car contract)") from None

        road = get("joint", "road_z")
        return cls(
            qpos={b: int(get("joint", f"{b}_heave").qposadr[0]) for b in BODIES},
            road_qpos=int(road.qposadr[0]),
            road_dof=int(road.dofadr[0]),
            free_dofs=np.setdiff1d(np.arange(model.nv), [int(road.dofadr[0])]),
            susp=get("tendon", "susp").id,
            tyre=get("tendon", "tyre").id,
            actuator=suspension_actuator(model, origin),
        )


class FullQuarterCar:
    """The quarter-car scene in MuJoCo; build with :meth:`from_mjcf`, run with :meth:`simulate`."""

    def __init__(self, model: mujoco.MjModel, origin: Path) -> None:
        self.model, self.origin = model, origin
        self.layout = _Layout.of(model, origin)
        self.weight = float(sum(model.body(b).mass[0] for b in BODIES)) * float(-model.opt.gravity[2])
        data = mujoco.MjData(model)
        static_equilibrium(model, data, self.layout.free_dofs, EQUILIBRIUM_TOL * self.weight, name=str(origin))
        mujoco.mj_forward(model, data)
        self.qpos_eq = data.qpos.copy()
        self.length_eq = data.ten_length.copy()
        mujoco.mj_resetData(model, data)
        mujoco.mj_kinematics(model, data)
        self.xpos0 = {b: data.body(b).xpos.copy() for b in BODIES}  # m, world, at qpos0

    @classmethod
    def from_mjcf(
        cls, path: str | Path | None = None, integrator: str | None = None, timestep: float | None = None
    ) -> FullQuarterCar:
        """Load a quarter-car scene (default: the built-in ``scene.xml``).

        Parameters
        ----------
        path: a quarter-car scene MJCF; ``integrator`` (``euler``, ``implicit``, ``implicitfast``, ``rk4``) and
        ``timestep`` (s) override the MJCF's ``<option>``.

        Raises
        ------
        BondbenchError for an unknown integrator or a bad timestep; ModelFileError for a missing, broken or
        contract-breaking MJCF.
        """
        origin = Path(path) if path is not None else model_path("quarter_car", "scene.xml")
        spec = load_spec(origin)
        apply_setting(spec, integrator, timestep)
        return cls(compile_spec(spec, origin), origin)

    @property
    def integrator_name(self) -> str:
        """The integrator in use: ``euler``, ``implicit``, ``implicitfast`` or ``rk4``."""
        return integrator_name(self.model)

    def counts(self) -> dict[str, int]:
        """Size of the model: DOFs (nv, the road plate included), driven DOFs, bodies (world excluded),
        tendons, actuators."""
        model = self.model
        return {
            "dof": int(model.nv),
            "driven_dof": 1,
            "bodies": int(model.nbody - 1),
            "tendons": int(model.ntendon),
            "actuators": int(model.nu),
        }

    def static(self) -> dict[str, float]:
        """Static suspension and tyre deflection (m, compression from the spring's rest length) and force (N)."""
        model, lay = self.model, self.layout
        out = {}
        for name, tid, force in (("susp", lay.susp, "susp_force"), ("tyre", lay.tyre, "tyre_load")):
            defl = float(model.tendon_lengthspring[tid, 0] - self.length_eq[tid])
            out[f"{name}_defl"] = defl
            out[force] = float(model.tendon_stiffness[tid]) * defl
        return out

    def eigenvalues(self) -> np.ndarray:
        """Continuous-time eigenvalues (1/s) linearised at equilibrium, road held, by ``numpy.sort_complex``.

        From ``mujoco.mjd_transitionFD`` of one semi-implicit Euler step (``LINEARISATION_STEP`` s, implicit
        damping off), whose velocity rows are exactly ``v' = v + dt (K q + D v)``: the continuous matrix
        ``[[0, I], [K, D]]`` follows without integrator error, restricted to the free DOFs.
        """
        model = copy.deepcopy(self.model)
        model.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_EULERDAMP
        model.opt.timestep = LINEARISATION_STEP
        data = mujoco.MjData(model)
        data.qpos[:] = self.qpos_eq
        mujoco.mj_forward(model, data)
        nv = model.nv
        a = np.zeros((2 * nv + model.na, 2 * nv + model.na))
        mujoco.mjd_transitionFD(model, data, 1e-6, True, a, None, None, None)
        free = self.layout.free_dofs
        stiff = a[np.ix_(nv + free, free)] / LINEARISATION_STEP
        damp = (a[np.ix_(nv + free, nv + free)] - np.eye(free.size)) / LINEARISATION_STEP
        n = free.size
        cont = np.block([[np.zeros((n, n)), np.eye(n)], [stiff, damp]])
        return np.sort_complex(np.linalg.eigvals(cont))

    def simulate(self, inputs, duration: float, sample_rate: float = 1000.0, sink: Sink | None = None,
                 poses: bool = True) -> SimResult:  # fmt: skip
        """Run from static equilibrium; signals sampled at ``t = k / sample_rate``, k = 0..N.

        Parameters
        ----------
        inputs: ``inputs(t)`` gives ``road`` (m) and ``road_rate`` (m/s), vectorised over ``t`` (s);
        duration (s); sample_rate (Hz): its period must be a whole number of timesteps; sink: called with
        consecutive parts of the result as the run goes (``mjcf.timing.stream_parts``; their stats the run's,
        with the wall time so far), the result being their join; poses: False leaves ``SimResult.poses``
        empty (they are for the 3D view).

        Returns
        -------
        SimResult (model ``"fullbody"``) with every signal of ``SIGNALS``, the bodies' world poses and the
        RunStats of the stepping loop.

        Raises
        ------
        BondbenchError for bad arguments or inputs; PhysicsError if MuJoCo warns or the state diverges.
        """
        if not (duration > 0.0 and sample_rate > 0.0):
            raise BondbenchError(f"simulate: need duration > 0 and sample_rate > 0 (got {duration}, {sample_rate})")
        model, lay = self.model, self.layout
        dt = float(model.opt.timestep)
        every = steps_per(1.0 / sample_rate, dt, "sample period 1/sample_rate")
        n_out = round(duration * sample_rate)
        n_steps = n_out * every
        t_step = np.arange(n_steps + 1) * dt
        road = evaluate_inputs(inputs, t_step, INPUTS, "full quarter_car")
        q_road, v_road = road["road"], road["road_rate"]
        mass = model.body_mass[model.dof_bodyid[lay.road_dof]] + model.dof_armature[lay.road_dof]
        f_road = mass * np.diff(v_road) / dt

        data = mujoco.MjData(model)
        data.qpos[:] = self.qpos_eq
        rec = np.empty((n_out + 1, 2 + 2 * model.ntendon))  # body, wheel qpos; tendon lengths, velocities
        time_rec = np.empty(n_out + 1)
        parts: list[SimResult] = []
        ends = {stop - 1: start for start, stop in stream_parts(n_out + 1, sample_rate)} if sink else {}
        stop = np.zeros(n_out + 1, dtype=bool)  # samples after which the kernel returns: parts' ends, the last
        stop[list(ends) or -1] = True
        rk4 = model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
        road = (lay.road_qpos, lay.road_dof, q_road, v_road, f_road)
        warnings = data.warning.number
        views = (data.qpos, data.qvel, data.qfrc_applied, data.ten_length, data.ten_velocity, warnings,
                 lay.qpos["body"], lay.qpos["wheel"])  # fmt: skip
        m, d = address(model), address(data)
        spent, n = 0.0, 0
        start = time.perf_counter()
        while n <= n_steps:
            n = loop.run(m, d, n, n_steps, every, rk4, road, views, rec, time_rec, stop)
            r = n // every
            if r in ends:
                paused = time.perf_counter()
                first = ends[r]
                parts.append(self._result(rec[first : r + 1], time_rec[first : r + 1], paused - start - spent,
                                          n_steps, duration, sample_rate, first, poses))  # fmt: skip
                sink(parts[-1])
                spent += time.perf_counter() - paused
            if np.count_nonzero(warnings):  # every warning since the previous sample
                check(model, data, self.origin.name)
            n += 1
        wall = time.perf_counter() - start - spent
        if sink is not None:
            return SimResult.joined(parts, self._stats(wall, n_steps))
        return self._result(rec, time_rec, wall, n_steps, duration, sample_rate, poses=poses)

    def bare_run(self, inputs, duration: float, sample_rate: float = 1000.0) -> BareRun:
        """The MuJoCo steps of :meth:`simulate`'s run (same arguments) from its start state, bare: the plate where
        it starts and held (the rig has no contacts, so a step costs what it costs in the run)."""
        dt = float(self.model.opt.timestep)
        n_steps = round(duration * sample_rate) * steps_per(1.0 / sample_rate, dt, "sample period 1/sample_rate")
        road = evaluate_inputs(inputs, np.zeros(1), INPUTS, "full quarter_car")
        data = mujoco.MjData(self.model)
        data.qpos[:] = self.qpos_eq
        data.qpos[self.layout.road_qpos], data.qvel[self.layout.road_dof] = road["road"][0], road["road_rate"][0]
        return BareRun.of(self.model, data, n_steps)

    def _stats(self, wall: float, n_steps: int) -> RunStats:
        model = self.model
        return RunStats(
            wall_time_s=wall,
            steps=n_steps,
            rhs_calls=n_steps * (4 if model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 else 1),
            integrator=self.integrator_name,
            timestep_s=float(model.opt.timestep),
        )

    def _result(self, rec: np.ndarray, time_rec: np.ndarray, wall: float, n_steps: int, duration: float,
                sample_rate: float, first: int = 0, poses: bool = True) -> SimResult:  # fmt: skip
        """The signals (and the poses if ``poses``) of recorded samples ``first, first + 1, ...``: rows [body
        qpos, wheel qpos, tendon lengths, tendon velocities]."""
        name = self.origin.name
        stats = self._stats(wall, n_steps)
        sig = {"t": np.arange(first, first + len(rec)) / sample_rate, **self.signals_of(rec)}
        if not np.allclose(time_rec, sig["t"], rtol=0.0, atol=1e-9 * max(duration, 1.0)):
            raise BondbenchError(f"{name}: sample times drifted from k/sample_rate")  # a timestep bookkeeping bug
        signals = {n: sig[n] for n in names_of(SIGNALS)}
        return SimResult("fullbody", sig["t"], signals, stats, self._poses(sig) if poses else {})

    def signals_of(self, rec: np.ndarray, active: float = 0.0) -> dict[str, np.ndarray]:
        """Every signal of ``SIGNALS`` but time from recorded rows [body qpos, wheel qpos, tendon lengths,
        tendon velocities]; ``active``: the actuator's force on the suspension (N, compression +), zero in a
        passive run."""
        model, lay = self.model, self.layout
        nt = model.ntendon
        length, velocity = rec[:, 2 : 2 + nt], rec[:, 2 + nt :]
        sig = {
            "body_heave": rec[:, 0] - self.qpos_eq[lay.qpos["body"]],
            "wheel_heave": rec[:, 1] - self.qpos_eq[lay.qpos["wheel"]],
        }
        for label, tid, force in (("susp", lay.susp, "susp_force"), ("tyre", lay.tyre, "tyre_load")):
            spring = model.tendon_stiffness[tid] * (model.tendon_lengthspring[tid, 0] - length[:, tid])
            sig[f"{label}_defl"] = self.length_eq[tid] - length[:, tid]
            sig[force] = spring - model.tendon_damping[tid] * velocity[:, tid]
        if active:
            sig["susp_force"] = sig["susp_force"] + active
        return sig

    # --- open loop on mujoco.rollout (fullbody/rollout.py) ----------------------------------------------
    def rollout_sensors(self) -> list[tuple[str, str]]:
        """The sensors whose rows make the recorded samples of :meth:`simulate` (same order)."""
        tendons = [self.model.tendon(i).name for i in range(self.model.ntendon)]
        return [("jointpos", "body_heave"), ("jointpos", "wheel_heave"), *(("tendonpos", t) for t in tendons),
                *(("tendonvel", t) for t in tendons)]  # fmt: skip

    def rollout_model(self) -> mujoco.MjModel:
        """This model (same file, integrator and timestep) with :meth:`rollout_sensors` added."""
        spec = load_spec(self.origin)
        spec.option.integrator = int(self.model.opt.integrator)
        spec.option.timestep = float(self.model.opt.timestep)
        rollout.with_sensors(spec, self.rollout_sensors())
        return compile_spec(spec, self.origin)

    def open_loop(self, model: mujoco.MjModel, inputs, duration: float, sample_rate: float):
        """(initial full physics state, qfrc_applied per step, steps per sample) of the rig driven open loop.

        The plate starts at the road's height and rate and gets the same force per step as in :meth:`simulate`,
        but its position and velocity are not reset to the road before each step: it integrates them.
        """
        lay = self.layout
        dt = float(model.opt.timestep)
        every = steps_per(1.0 / sample_rate, dt, "sample period 1/sample_rate")
        n_steps = round(duration * sample_rate) * every
        road = evaluate_inputs(inputs, np.arange(n_steps + 1) * dt, INPUTS, "full quarter_car")
        mass = model.body_mass[model.dof_bodyid[lay.road_dof]] + model.dof_armature[lay.road_dof]
        control = np.zeros((n_steps + 1, model.nv))
        control[:-1, lay.road_dof] = mass * np.diff(road["road_rate"]) / dt
        data = mujoco.MjData(model)
        data.qpos[:] = self.qpos_eq
        data.qpos[lay.road_qpos], data.qvel[lay.road_dof] = road["road"][0], road["road_rate"][0]
        return rollout.initial_state(model, data), control, every

    def from_rollout(self, sensordata: np.ndarray, every: int, wall: float, duration: float,
                     sample_rate: float) -> SimResult:  # fmt: skip
        """The :class:`SimResult` of one variant's rollout sensordata (one row per step, n_steps + 1 rows)."""
        rec = np.ascontiguousarray(sensordata[::every])
        t = np.arange(len(rec)) / sample_rate
        return self._result(rec, t, wall, len(sensordata) - 1, duration, sample_rate)

    def _poses(self, sig: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """World poses [x y z qw qx qy qz] of the bodies: their qpos0 place displaced by the heave."""
        poses = {}
        for b in BODIES:
            pose = np.zeros((len(sig["t"]), 7))
            pose[:, :3] = self.xpos0[b]
            pose[:, 2] += sig[f"{b}_heave"]
            pose[:, 3] = 1.0
            poses[b] = pose
        return poses
