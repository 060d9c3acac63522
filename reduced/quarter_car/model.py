"""The reduced quarter-car as a bond graph built from core elements, numbers from the quarter-car MJCF.

Two 1-junctions carry the upward velocities of the sprung mass (``body``) and the wheel (``wheel``), each with
its I and its weight as an Se. The suspension and the tyre are a C and an R on a 1-junction (common
compression rate) hung from a 0-junction between their two ends: suspension wheel -> body, tyre road -> wheel,
the road velocity an Sf. Both springs are positive in compression; their efforts push their two ends apart. The
MJCF's suspension motor, if the scene has one, is a modulated Se on the suspension's 1-junction: its effort, the
motor's gain times gear times its ctrl (the input named as the actuator), adds to the spring's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bondbench.mjcf.names import TIME, evaluate_inputs, names_of
from bondbench.mjcf.quarter_car.names import INPUTS, SIGNALS
from bondbench.mjcf.results import RunStats, SimResult, Sink

from ..bondgraph import BondGraph, System, Trajectory
from ..vehicle import RoadInputs, rk4_road_rates
from .params import QuarterCarParams

DT = 0.5e-3  # s: RK4 step; the fastest pole (wheel hop, about 74 1/s) needs dt < 2.7/74 = 36 ms


def build_graph(p: QuarterCarParams) -> BondGraph:
    """The quarter-car's bond graph: 2 I, 2 C, 2 R, 2 Se (weights), 1 Sf (road velocity ``road_rate``) and the
    active force's Se (input: the actuator's ctrl) when the scene has the actuator."""
    g = BondGraph("reduced quarter_car")
    for name, mass in (("body", p.sprung_mass), ("wheel", p.unsprung_mass)):
        v = g.one(f"{name}.v")
        g.bond(v, g.i(f"{name}.m", mass))
        g.bond(v, g.se(f"{name}.weight", mass * p.gravity))  # power into the source while moving up
        g.sensor(f"{name}.z", v)
    for name, k, c, lower, upper in (
        ("susp", p.susp_stiffness, p.susp_damping, "wheel.v", "body.v"),
        ("tyre", p.tyre_stiffness, p.tyre_damping, g.sf("road", "road_rate"), "wheel.v"),
    ):
        ends, rate = g.zero(f"{name}.ends"), g.one(f"{name}.s")
        g.bond(lower, ends)  # compression rate = v_lower - v_upper
        g.bond(ends, upper)
        g.bond(ends, rate)
        g.bond(rate, g.c(f"{name}.k", k))
        g.bond(rate, g.r(f"{name}.c", c))
        if name == "susp" and p.actuator is not None:
            a = p.actuator
            g.bond(rate, g.se("susp.active", "gain * ctrl", params={"gain": a.gain}, signals={"ctrl": a.name}))
        g.output(f"{name}.force", ends, "effort")  # N, compression +
        g.output(f"{name}.defl", f"{name}.k", "state")  # m, compression from the unstressed length
    return g


class ReducedQuarterCar:
    """The compiled quarter-car bond graph at its static equilibrium; run with :meth:`simulate`."""

    def __init__(self, params: QuarterCarParams, system: type[System] = System) -> None:
        """``system``: the compiled form (a batch of variants passes the core's ``VariantSystem``)."""
        self.params = params
        self.system = system(build_graph(params))
        self.u_static = np.zeros(len(self.system.inputs))
        self.x_eq = self.system.equilibrium(self.u_static)
        self.y_eq = self.system.output_values(self.x_eq, self.u_static)
        self._out = {n: j for j, n in enumerate(self.system.outputs)}
        self._state = {n: j for j, n in enumerate(self.system.state_names)}

    @classmethod
    def from_mjcf(cls, path: str | Path | None = None) -> ReducedQuarterCar:
        """Build from a quarter-car scene (default: the built-in ``scene.xml``)."""
        return cls(QuarterCarParams.from_mjcf(path))

    def counts(self) -> dict[str, int]:
        """States (I momenta, C displacements), sensors, equations and RHS operations of the bond graph."""
        return self.system.counts()

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues (1/s) of the linearisation at static equilibrium (road held), by ``numpy.sort_complex``."""
        return np.sort_complex(self.system.eigenvalues(self.x_eq, self.u_static))

    def static(self) -> dict[str, float]:
        """Static suspension and tyre deflection (m, compression from the unstressed length) and force (N)."""
        y = {n: float(self.y_eq[j]) for n, j in self._out.items()}
        return {"susp_defl": y["susp.defl"], "susp_force": y["susp.force"],
                "tyre_defl": y["tyre.defl"], "tyre_load": y["tyre.force"]}  # fmt: skip

    def trajectory(self, inputs, duration: float, sample_rate: float = 1000.0, dt: float = DT) -> Trajectory:
        """Raw states and outputs from static equilibrium (see :meth:`simulate`)."""
        return self.system.simulate(self.x_eq, self.system_inputs(inputs), duration, dt, sample_rate)

    def system_inputs(self, inputs):
        """The bond graph's inputs from the scenario's ``road`` and ``road_rate``: ``road_rate`` (m/s) and the
        actuator's ctrl (zero). A road given as data (a :class:`RoadInputs`) is evaluated in one compiled pass
        (``TrackRates``, the same numbers)."""
        actuator = self.params.actuator
        if isinstance(inputs, RoadInputs):
            return inputs.rates(("road_rate",), (actuator.name,) if actuator is not None else ())

        def roads(times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            given = evaluate_inputs(inputs, times, INPUTS, "reduced quarter_car")
            return given["road"], given["road_rate"]

        def system_inputs(t: np.ndarray) -> dict[str, np.ndarray]:
            out = {"road_rate": rk4_road_rates(t, roads)}
            if actuator is not None:
                out[actuator.name] = np.zeros_like(t)  # passive unless a stepper holds the actuator's ctrl
            return out

        return system_inputs

    def simulate(self, inputs, duration: float, sample_rate: float = 1000.0, dt: float = DT,
                 sink: Sink | None = None, poses: bool = True) -> SimResult:  # fmt: skip
        """Run from static equilibrium with ``inputs(t)`` giving ``road`` (m) and ``road_rate`` (m/s).

        Returns every signal of ``SIGNALS`` at t = k/sample_rate (displacements from equilibrium, forces
        total) and the bodies' world poses (none unless ``poses``); stats hold the wall time of the compiled
        integration only. ``sink``, if given, gets the whole result once it is done.
        """
        result = self.result(self.trajectory(inputs, duration, sample_rate, dt), poses)
        if sink is not None:
            sink(result)
        return result

    def result(self, tr: Trajectory, poses: bool = True) -> SimResult:
        """The signals and (if ``poses``) poses of a raw trajectory (see :meth:`simulate`)."""
        signals = {TIME.name: tr.t, **self.signals_of(tr.x, tr.y)}
        stats = RunStats(tr.wall_time_s, tr.steps, tr.rhs_calls, "rk4", tr.dt)
        return SimResult("reduced", tr.t, signals, stats, self.poses_of(signals) if poses else {})

    def signals_of(self, x: np.ndarray, y: np.ndarray) -> dict[str, np.ndarray]:
        """Every signal of ``SIGNALS`` but time from states ``x`` and outputs ``y`` (one sample or one a row)."""
        sig = self.heaves(x)
        for name, force in (("susp", "susp_force"), ("tyre", "tyre_load")):
            defl = self._out[f"{name}.defl"]
            sig[f"{name}_defl"] = y[..., defl] - self.y_eq[defl]
            sig[force] = np.array(y[..., self._out[f"{name}.force"]])
        return {n: sig[n] for n in names_of(SIGNALS) if n != TIME.name}

    def heaves(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """``body_heave`` and ``wheel_heave`` (m, up +, from equilibrium) of states ``x`` (one sample or rows)."""
        state = self._state
        return {f"{b}_heave": x[..., state[f"{b}.z"]] - self.x_eq[state[f"{b}.z"]] for b in self.params.pos0}

    def poses_of(self, signals: dict[str, np.ndarray], out: dict[str, np.ndarray] | None = None) -> dict:
        """World poses [x y z qw qx qy qz] of the bodies (one a row, or (7,) for one sample) from their heaves in
        ``signals``: the qpos0 place displaced by the heave; ``out``: arrays to fill in place."""
        poses = out if out is not None else {}
        for name, pos0 in self.params.pos0.items():
            heave = signals[f"{name}_heave"]
            pose = poses.get(name)
            if pose is None:
                pose = poses[name] = np.zeros((*np.shape(heave), 7))
                pose[..., :3] = pos0
                pose[..., 3] = 1.0
            pose[..., 2] = pos0[2] + heave
        return poses
