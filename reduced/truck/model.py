"""The reduced off-road truck of seed 002 (Gupta & Rastogi) as a bond graph, numbers from the truck MJCF.

Three rigid bodies (base, cab, cargo) with heave, roll and pitch, their anchor points by TFs and 0-junctions
(eqs. 1-24); spring-damper mounts between anchor points; four tyre masses; tyres as C+R driven by the road
velocity (Sf); suspensions with an active force (modulated Se) from the discrete controllers on the rear
wheels (contract: mjcf/truck/README.md). Weight is an Se on every body.

Accelerations are the momentum derivatives of the I elements (the effort sum on each, the RHS of the momentum
states at the sample), divided by the mass or inertia; a point's follow from the rigid-body kinematics of
eqs. 1-8 (vertical: a = a_heave + y*alpha_roll - x*alpha_pitch) and, for the fore-aft and lateral components,
the height of the point above the centre of mass (a_x = z*alpha_pitch, a_y = -z*alpha_roll).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import WHEELS, names_of
from bondbench.mjcf.results import RunStats, SimResult, Sink
from bondbench.mjcf.timing import steps_per
from bondbench.mjcf.truck.control import ACTIVE, laws
from bondbench.mjcf.truck.names import INPUTS, SIGNALS

from ..bondgraph import BondGraph, DiscreteController, System, Trajectory, combine, pid
from ..vehicle import RoadInputs, point_mass, rigid_body_3dof, rk4_road_rates, spring_damper, suspension, tyre
from .params import BODIES, TruckParams

MOMENTA = {"heave": "m", "roll": "J_wx", "pitch": "J_wy"}  # DOF -> its I element in rigid_body_3dof
DT = 0.5e-3  # s, the RK4 step of every run (a sweep's batched runs take it too)
ROAD_RATES = tuple(f"road_rate_{w}" for w in WHEELS)  # the graph's road inputs (m/s), one a tyre


def build_graph(p: TruckParams) -> BondGraph:
    """The truck's bond graph from sub-models: bodies, tyre masses, mounts, suspensions and tyres."""
    g = BondGraph("reduced truck")
    anchors: dict[str, dict[str, tuple[float, float]]] = {b: {} for b in BODIES}
    for name, mount in p.mounts.items():
        for body, x, y in (mount.lower, mount.upper):
            if body in BODIES:
                anchors[body][name] = (x, y)
    for b in BODIES:
        body = p.bodies[b]
        g.add(b, rigid_body_3dof(body.mass, body.jx, body.jy, anchors[b], p.gravity))
    for w in WHEELS:
        g.add(f"tyre_{w}", point_mass(p.bodies[f"tyre_{w}"].mass, p.gravity))
        g.add(f"contact_{w}", tyre(p.tyre_stiffness, p.tyre_damping, road_rate=f"road_rate_{w}"))
        g.bond(f"contact_{w}.hub", f"tyre_{w}.v")

    def port(body: str, mount: str) -> str:
        return f"{body}.{mount}" if body in BODIES else f"{body}.v"

    for name, mount in p.mounts.items():
        wheel = name.rsplit("_", 1)[1]
        active = name.startswith("susp_") and wheel in ACTIVE
        sub = suspension(mount.stiffness, mount.damping, f"f_act_{wheel}") if active else None
        g.add(name, sub or spring_damper(mount.stiffness, mount.damping))
        g.bond(port(mount.lower[0], name), f"{name}.a")
        g.bond(f"{name}.b", port(mount.upper[0], name))
    return g


class ReducedTruck:
    """The reduced truck: compiled bond graph, static equilibrium and the discrete rear controllers."""

    def __init__(self, params: TruckParams, system: type[System] = System) -> None:
        """``system``: the compiled form (a sweep's variants pass the core's ``VariantSystem``: one compile)."""
        self.params = params
        self.system = system(build_graph(params))
        self.u_static = np.zeros(len(self.system.inputs))
        self.x_eq = self.system.equilibrium(self.u_static)
        self.y_eq = self.system.output_values(self.x_eq, self.u_static)
        self._out = {n: j for j, n in enumerate(self.system.outputs)}
        self._state = {n: j for j, n in enumerate(self.system.state_names)}
        self._controllers: dict[str, DiscreteController | None] = {}
        self._cols: _Columns | None = None

    @classmethod
    def from_mjcf(cls, path: str | Path | None = None) -> ReducedTruck:
        """Build from an MJCF file (default: the built-in truck.xml)."""
        return cls(TruckParams.from_mjcf(path))

    def counts(self) -> dict[str, int]:
        """States (I momenta, C displacements), sensors, equations and RHS operations of the bond graph."""
        return self.system.counts()

    # --- analysis ----------------------------------------------------------------------------------
    def linearize(self) -> tuple[np.ndarray, np.ndarray]:
        """A, B (continuous time) at static equilibrium, passive; columns of B follow ``system.inputs``."""
        return self.system.linearize(self.x_eq, self.u_static)

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues (1/s) of the passive linearisation without the structural zeros: the bond graph keeps one
        displacement per mount, so each body on four mounts adds one conserved (pre-stress) combination."""
        lam = self.system.eigenvalues(self.x_eq, self.u_static)
        n_zero = len(self.system.invariants(self.x_eq, self.u_static))
        return lam[np.argsort(np.abs(lam))[n_zero:]]

    def static(self) -> dict[str, float]:
        """Static forces (N, compression +) and deflections (m, from the unstressed length) of every
        suspension (``susp_*``), tyre (``tyre_*``), cab and cargo mount (``cab_mount_*``, ``cargo_mount_*``)."""
        out = {}
        for w in WHEELS:
            for label, sub in (("susp", f"susp_{w}"), ("tyre", f"contact_{w}"), ("cab_mount", f"cab_mount_{w}"),
                               ("cargo_mount", f"cargo_mount_{w}")):  # fmt: skip
                force_key = "tyre_load" if label == "tyre" else f"{label}_force"
                out[f"{force_key}_{w}"] = float(self.y_eq[self._out[f"{sub}.force"]])
                out[f"{label}_defl_{w}"] = float(self.y_eq[self._out[f"{sub}.defl"]])
        return out

    def energy(self, traj: Trajectory) -> np.ndarray:
        """Kinetic + spring energy (J) relative to static equilibrium along ``traj`` (gravity's share cancels)."""
        return self.system.energy(traj.x[:, : self.system.n_energy], self.x_eq)

    # --- simulation --------------------------------------------------------------------------------
    def controller(self, control: str) -> DiscreteController | None:
        """The discrete controllers of mode ``control`` (None when passive), per the truck contract; built once
        per mode (a controller is data: its state lives in the compiled loop)."""
        if control not in self._controllers:
            self._controllers[control] = self._build_controller(control)
        return self._controllers[control]

    def _build_controller(self, control: str) -> DiscreteController | None:
        chosen = laws(control, "reduced truck")
        if not chosen:
            return None
        k = self.params.gains
        parts = []
        for w, law in chosen.items():
            meas = f"susp_{w}.defl"
            # e = r - y with y the deflection from equilibrium and r = 0; the active force is f = -u
            parts.append(pid(*k.of(law), k.ts, meas, f"f_act_{w}", ref=float(self.y_eq[self._out[meas]]), sign=-1.0))
        return combine(*parts)

    def trajectory(self, inputs, duration: float, control: str = "passive", sample_rate: float = 1000.0,
                   dt: float = DT) -> Trajectory:  # fmt: skip
        """Raw states/outputs from static equilibrium (see :meth:`simulate`)."""
        ctrl = self.controller(control)
        return self.system.simulate(self.x_eq, self.system_inputs(inputs), duration, dt, sample_rate, ctrl)

    def system_inputs(self, inputs):
        """The bond graph's inputs from the road ``inputs(t)`` (INPUTS): road rates under the tyres (consistent
        with RK4's quadrature of the road heights) and zero active forces (a controller or a held input drives
        them instead). Roads given as data (a :class:`RoadInputs`) are evaluated in one compiled pass
        (``TrackRates``, the same numbers)."""
        if isinstance(inputs, RoadInputs):
            return inputs.rates(ROAD_RATES, tuple(f"f_act_{w}" for w in ACTIVE))

        def roads(times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # heights and rates, one row a wheel
            given = inputs(times)
            missing = [n for n in INPUTS if n not in given]
            if missing:
                raise BondbenchError(f"reduced truck: inputs lack {', '.join(missing)}")
            rows = np.empty((2, len(WHEELS), len(times)))
            for i, key in enumerate(("road", "road_rate")):
                for j, w in enumerate(WHEELS):
                    rows[i, j] = given[f"{key}_{w}"]  # broadcasts a scalar
            return rows[0], rows[1]

        def system_inputs(t: np.ndarray) -> dict[str, np.ndarray]:
            rates = rk4_road_rates(t, roads)  # every wheel at once
            values = {f"road_rate_{w}": rate for w, rate in zip(WHEELS, rates, strict=True)}
            values.update({f"f_act_{w}": np.zeros_like(t) for w in ACTIVE})
            return values

        return system_inputs

    def stepper(self, inputs, period: float, control: str = "passive", dt: float = DT) -> TruckStepper:
        """A step interface over the road ``inputs(t)``: :meth:`TruckStepper.step` advances whole periods
        ``period`` (s, a multiple of ``dt``); ``control`` runs the contract's controllers inside (``passive``:
        the active forces are the caller's actions)."""
        return TruckStepper(self, inputs, period, control, dt)

    def simulate(self, inputs, duration: float, control: str = "passive", sample_rate: float = 1000.0,
                 dt: float = DT, sink: Sink | None = None, poses: bool = True) -> SimResult:  # fmt: skip
        """Run from static equilibrium with road inputs ``inputs(t)`` (INPUTS) and controller ``control``.

        Returns every TRUCK_SIGNAL at t = k/sample_rate and the world poses of the bodies (none unless
        ``poses``); stats hold the wall time of the compiled integration only. ``sink``, if given, gets the
        whole result once it is done.
        """
        result = self.result(self.trajectory(inputs, duration, control, sample_rate, dt), dt, poses)
        if sink is not None:
            sink(result)
        return result

    def result(self, tr: Trajectory, dt: float, poses: bool = True) -> SimResult:
        """The signals and (if ``poses``) poses of a raw trajectory ``tr`` (see :meth:`simulate`); ``dt``: its RK4
        step (s)."""
        c = self._columns()
        sig: dict[str, np.ndarray] = {"t": tr.t}
        sig.update(zip(c.states, tr.x.T[c.state_cols], strict=True))  # one gather, rows contiguous
        defl = tr.y.T[c.defl_cols]
        defl -= c.defl_eq
        sig.update(zip(c.defls, defl, strict=True))
        sig.update(zip(c.forces, tr.y.T[c.force_cols], strict=True))
        sig.update(self.accelerations(tr))
        signals = {n: sig[n] for n in c.signals}
        stats = RunStats(tr.wall_time_s, tr.steps, tr.rhs_calls, "rk4", dt)
        return SimResult("reduced", tr.t, signals, stats, self._poses(tr) if poses else {})

    def accelerations(self, tr: Trajectory) -> dict[str, np.ndarray]:
        """Body accelerations ``<body>_<dof>_acc`` (m/s^2, rad/s^2) from the momentum derivatives at each sample
        (those the compiled loop recorded, else the RHS at the samples), and the point accelerations
        ``<point>_<axis>_acc`` (m/s^2) from them (module docstring)."""
        c = self._columns()
        dx = tr.dx if tr.dx is not None else self.system.rhs_samples(tr.x, tr.u)
        acc = dx.T[c.momentum_cols]
        acc /= c.inertia
        out = dict(zip(c.accelerations, acc, strict=True))
        for name, point in self.params.points.items():
            x, y, z = point.offset
            heave, roll, pitch = (out[f"{point.body}_{dof}_acc"] for dof in MOMENTA)
            out[f"{name}_x_acc"] = z * pitch
            out[f"{name}_y_acc"] = -z * roll
            out[f"{name}_z_acc"] = heave + y * roll - x * pitch
        return out

    def _columns(self) -> _Columns:
        """Which columns of a trajectory each signal comes from (made once: the graph never changes)."""
        if self._cols is None:
            self._cols = _Columns.of(self)
        return self._cols

    def _poses(self, tr: Trajectory) -> dict[str, np.ndarray]:
        """World poses [x y z qw qx qy qz] of every body at the samples of ``tr`` (one (n, 7) array a body, views of
        one block): the qpos0 place lifted by the heave, the rigid bodies turned by roll (x) then pitch (y)."""
        c = self._columns()
        nb, nr, n = len(c.pose_bodies), len(BODIES), len(tr.t)
        z = tr.x.T[c.heave_cols]
        z += c.pos0[:, 2:]
        half = 0.5 * tr.x.T[c.angle_cols]  # roll then pitch of each rigid body, one a row
        cos, sin = np.cos(half), np.sin(half)
        cr, cp, sr, sp = cos[:nr], cos[nr:], sin[:nr], sin[nr:]
        quat = np.zeros((4, nb, n))
        quat[0, nr:] = 1.0  # the tyres do not turn
        np.multiply(cr, cp, out=quat[0, :nr])
        np.multiply(sr, cp, out=quat[1, :nr])
        np.multiply(cr, sp, out=quat[2, :nr])
        np.multiply(sr, sp, out=quat[3, :nr])
        shape = (nb, n)
        block = np.stack([np.broadcast_to(c.pos0[:, :1], shape), np.broadcast_to(c.pos0[:, 1:2], shape), z, *quat],
                         axis=-1)  # fmt: skip
        return dict(zip(c.pose_bodies, block, strict=True))


@dataclass(frozen=True)
class _Columns:
    """The signals of :meth:`ReducedTruck.result` by kind, with the trajectory columns they come from: body states
    (``x``), deflections (``y``, less their static values ``defl_eq``, a column vector), forces (``y``), body
    accelerations (momentum derivatives over ``inertia``, a column vector); ``signals``: SIGNALS' names; the
    columns of the bodies' poses."""

    states: tuple[str, ...]
    state_cols: np.ndarray
    defls: tuple[str, ...]
    defl_cols: np.ndarray
    defl_eq: np.ndarray
    forces: tuple[str, ...]
    force_cols: np.ndarray
    accelerations: tuple[str, ...]
    momentum_cols: np.ndarray
    inertia: np.ndarray
    signals: tuple[str, ...]
    pose_bodies: tuple[str, ...]  # the rigid bodies (BODIES' order), then the others
    pos0: np.ndarray  # their qpos0 places, (bodies, 3)
    heave_cols: np.ndarray  # their heave (rigid) or z (tyres) states
    angle_cols: np.ndarray  # the rigid bodies' roll states, then their pitch states

    @classmethod
    def of(cls, truck: ReducedTruck) -> _Columns:
        state, out = truck._state, truck._out
        bodies = [(b, dof) for b in BODIES for dof in MOMENTA]
        defls = [(f"{name}_defl_{w}", out[f"{sub}.defl"]) for w in WHEELS
                 for name, sub in (("susp", f"susp_{w}"), ("tyre", f"contact_{w}"))]  # fmt: skip
        forces = [(f"{key}_{w}", out[f"{sub}_{w}.force"]) for w in WHEELS
                  for key, sub in (("susp_force", "susp"), ("tyre_load", "contact"))]  # fmt: skip
        inertia = {"heave": "mass", "roll": "jx", "pitch": "jy"}
        defl_cols = np.array([j for _, j in defls])
        poses = (*BODIES, *(b for b in truck.params.bodies if b not in BODIES))
        return cls(
            tuple(f"{b}_{dof}" for b, dof in bodies),
            np.array([state[f"{b}.{dof}"] for b, dof in bodies]),
            tuple(n for n, _ in defls),
            defl_cols,
            truck.y_eq[defl_cols][:, None],
            tuple(n for n, _ in forces),
            np.array([j for _, j in forces]),
            tuple(f"{b}_{dof}_acc" for b, dof in bodies),
            np.array([state[f"{b}.{MOMENTA[dof]}"] for b, dof in bodies]),
            np.array([[getattr(truck.params.bodies[b], inertia[dof])] for b, dof in bodies]),
            tuple(names_of(SIGNALS)),
            poses,
            np.array([truck.params.bodies[b].pos0 for b in poses], dtype=float),
            np.array([state[f"{b}.heave" if b in BODIES else f"{b}.z"] for b in poses]),
            np.array([state[f"{b}.{dof}"] for dof in ("roll", "pitch") for b in BODIES]),
        )


ACTUATORS: dict[str, str] = {f"susp_act_{w}": f"f_act_{w}" for w in ACTIVE}  # MJCF actuator -> bond-graph input


class TruckStepper:
    """The reduced truck one control period at a time, sample for sample :meth:`ReducedTruck.simulate`.

    ``step(action, n)`` holds ``action`` (MJCF actuator name -> active force, N, compression +) for ``n``
    periods; ``signals()`` gives every signal of ``SIGNALS`` at the present time (as the batch run samples it).
    """

    def __init__(self, truck: ReducedTruck, inputs, period: float, control: str, dt: float) -> None:
        self.truck, self.period, self.dt = truck, period, dt
        self.steps = steps_per(period, dt, "reduced truck: step period")
        self.controller = truck.controller(control)
        self.core = truck.system.stepper(truck.x_eq, dt, self.controller, truck.system_inputs(inputs))
        self.actuators = () if self.controller else tuple(ACTUATORS)

    def reset(self) -> None:
        """Back to static equilibrium at t = 0."""
        self.core.reset()

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self.core.time

    def step(self, action: dict[str, float] | None = None, n: int = 1) -> None:
        """Advance ``n`` periods with ``action`` held (see the class docstring)."""
        unknown = set(action or {}) - set(self.actuators)
        if unknown:
            raise BondbenchError(f"reduced truck: no actuator {sorted(unknown)} to drive (actuators: "
                                 f"{list(self.actuators)})")  # fmt: skip
        self.core.step({ACTUATORS[k]: v for k, v in (action or {}).items()}, n * self.steps)

    def _now(self) -> Trajectory:
        """The present state as a one-sample trajectory."""
        system = self.truck.system
        u = self.core.input_values()
        x = self.core.state
        y = system.output_values(x, u)
        t = np.array([self.core.time])
        return Trajectory(t, x[None], y[None], u[None], 0.0, 0, 0, self.dt, system.state_names, system.outputs,
                          system.inputs, system.rhs(x, u)[None])  # fmt: skip

    def signals(self) -> dict[str, float]:
        """Every signal of ``SIGNALS`` (units there) at the present time."""
        return {name: float(v[0]) for name, v in self.truck.result(self._now(), self.dt).signals.items()}

    def poses(self) -> dict[str, np.ndarray]:
        """World pose [x, y, z, qw, qx, qy, qz] of each body of the batch run's poses at the present time."""
        return {name: pose[0] for name, pose in self.truck._poses(self._now()).items()}
