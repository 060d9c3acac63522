"""Many full-truck variants on the vertical rig closed loop: the 1 kHz rear controllers between ``mujoco.rollout``
chunks of one control period, threaded over variants.

Each chunk (one control period, or the least common period of the controller and the output samples) starts as
:meth:`FullTruck.simulate` starts it, variant by variant here: road plates set to their exact position and
velocity, ``mj_step1``, the controllers (:class:`~bondbench.fullbody.truck.control.RearControl`) set ``ctrl``,
the sample is recorded, ``mj_step2``. The chunk's other steps, with ``ctrl`` and the road force held, run for
every variant in one ``mujoco.rollout`` call over threads: ``mj_step`` from the same full physics state with the
same inputs (on one thread, each variant's own ``mj_step`` instead). The rig has no constraint rows (its tyres
are tendons), so nothing else carries over between steps and each variant's signals equal its own
:meth:`FullTruck.simulate` bit for bit (tests/test_sweep_truck.py).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import mujoco
import mujoco.rollout
import numpy as np

from bondbench.fullbody.engine import PhysicsError, check, step
from bondbench.fullbody.truck.control import RearControl
from bondbench.fullbody.truck.model import (
    FullTruck,
    _Plan,
    _Record,
    _rig_road_heights,
    _RoadDrive,
    _site_accelerations,
    _span,
    _stats,
)
from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import Inputs
from bondbench.mjcf.results import SimResult
from bondbench.mjcf.truck.control import laws

STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS
CONTROL = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_QFRC_APPLIED  # per-step inputs of a rollout


class _Variant:
    """One variant's run: its scene, time grid, road drive, controllers, record and a MjData for the chunk starts."""

    def __init__(self, truck: FullTruck, inputs: Inputs, duration: float, control: str, sample_rate: float) -> None:
        if truck.rig != "vertical":
            raise BondbenchError(f"{truck.origin}: the closed-loop rollout runs the vertical rig only")
        active = laws(control, "full truck")
        truck._check_step_stability()
        self.truck, self.scene = truck, truck._scene(None)
        self.model = self.scene.model
        self.plan = _Plan.of(self.model, duration, sample_rate, truck.gains.ts if active else None, None)
        self.drive = _RoadDrive.of(self.scene, self.plan, inputs, None)
        self.ctrl = RearControl(truck.gains, control)
        self.inputs = inputs
        self.record = _Record(self.model, self.plan.n_out + 1)
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:] = self.scene.qpos_eq
        self.data.time = self.plan.t_chunk[0]
        lay = self.scene.layout
        self.susp_eq = {w: self.scene.length_eq[lay.susp[w]] for w in self.ctrl.loops}
        self.road_q, self.road_v, self.sites = _span(lay.road_qpos), _span(lay.road_dof), list(lay.point.values())
        self.name = f"{truck.origin.name} ({truck.rig})"
        # RK4 (as in the driver) computes the chunk start with mj_forward and steps the whole chunk after it
        self.split = self.model.opt.integrator != mujoco.mjtIntegrator.mjINT_RK4

    @property
    def rolled(self) -> int:
        """Steps of each chunk that the rollout takes (the others are taken by :meth:`start_chunk`)."""
        return self.plan.chunk - 1 if self.split else self.plan.chunk

    def key(self) -> tuple:
        """Variants with equal keys step on one grid with equally sized models (one rollout call)."""
        p, m = self.plan, self.model
        return (p.dt, p.chunk, p.n_chunks, p.out_every, p.ctrl_every, self.split, m.nq, m.nv, m.nu, m.na, m.ntendon)

    def start_chunk(self, k: int, state: np.ndarray | None = None, control: np.ndarray | None = None) -> None:
        """The first step of chunk ``k`` as the driver takes it, from ``state`` (None: the variant's own data);
        leaves the state after it in ``state`` and the held inputs in ``control`` (ctrl, qfrc_applied)."""
        model, data, lay, plan, drive = self.model, self.data, self.scene.layout, self.plan, self.drive
        if k > 0 and state is not None:
            mujoco.mj_setState(model, data, state, STATE)
        data.qpos[self.road_q] = drive.q[k]
        data.qvel[self.road_v] = drive.v[k]
        last = k == plan.n_chunks
        if not last:
            data.qfrc_applied[self.road_v] = drive.f[k]
        j = k - plan.n_pre
        sample = j >= 0 and j % plan.out_every == 0
        act = j >= 0 and plan.ctrl_every and j % plan.ctrl_every == 0
        split = self.split and not last
        if split:
            mujoco.mj_step1(model, data)
        else:
            mujoco.mj_forward(model, data)
        if act:
            for w in self.ctrl.loops:
                data.ctrl[lay.actuator[w]] = self.ctrl.force(w, self.susp_eq[w] - data.ten_length[lay.susp[w]])
        i = j // plan.out_every
        rec = self.record
        if sample:
            rec.take(data, i)
            if not split:  # the forward gave the sample's acceleration
                _site_accelerations(model, data, self.sites, rec.point[i])
                rec.point_taken[i] = True
        if last:
            return
        if split:
            mujoco.mj_step2(model, data)
            if state is not None:  # on its own data the rest of the chunk's step() checks mj_step2's warnings too
                check(model, data, self.name)
            if sample:  # mj_step2 computed the sample's acceleration and constraint forces
                rec.constraint[i] = data.qfrc_constraint
                rec.qacc[i] = data.qacc
                # as the driver: at the sample's velocities again, mj_step1's com frames and site positions and
                # the sample's qacc give its site accelerations
                moved = data.qvel.copy()
                data.qvel[:] = rec.qvel[i]
                _site_accelerations(model, data, self.sites, rec.point[i])
                rec.point_taken[i] = True
                data.qvel[:] = moved
        if state is not None:
            mujoco.mj_getState(model, data, state, STATE)
            control[: model.nu] = data.ctrl
            control[model.nu :] = data.qfrc_applied

    def result(self, wall: float, poses: bool) -> SimResult:
        """The run's SimResult as :meth:`FullTruck.simulate` builds it (poses only if ``poses``)."""
        plan, truck, rec = self.plan, self.truck, self.record
        signals = truck._signals(self.scene, rec, _rig_road_heights(self.inputs, plan.t_out))
        drawn = truck._poses(self.scene, rec.qpos) if poses else {}
        return SimResult("fullbody", plan.t_out, signals, _stats(self.model, plan, wall), drawn)


def simulate_many(
    trucks: Sequence[FullTruck],
    inputs: Sequence[Inputs],
    duration: float,
    control: str = "passive",
    sample_rate: float = 500.0,
    threads: int = 2,
    poses: bool = False,
) -> list[SimResult | BondbenchError]:
    """Run every vertical-rig variant ``trucks[i]`` over its road ``inputs[i]`` (as :meth:`FullTruck.simulate`
    takes them) with the controllers of ``control``; ``threads``: rollout threads over variants (1: no rollout
    pool, each variant steps the rest of its chunks on its own data: a worker process of a sweep).

    Returns
    -------
    Per variant its :class:`SimResult` (equal to ``trucks[i].simulate(...)`` bit for bit, without poses unless
    ``poses``; ``wall_time_s`` is the group's wall time shared evenly) or the error that variant raised.
    """
    out: list[SimResult | BondbenchError | None] = [None] * len(trucks)
    groups: dict[tuple, list[tuple[int, _Variant]]] = {}
    for i, (truck, given) in enumerate(zip(trucks, inputs, strict=True)):
        try:
            variant = _Variant(truck, given, duration, control, sample_rate)
        except BondbenchError as err:
            out[i] = err
            continue
        groups.setdefault(variant.key(), []).append((i, variant))
    for members in groups.values():
        start = time.perf_counter()
        done = _run_group([v for _, v in members], threads)
        wall = (time.perf_counter() - start) / len(members)
        for (i, variant), error in zip(members, done, strict=True):
            out[i] = error or variant.result(wall, poses)
    return out


def _run_group(variants: list[_Variant], threads: int) -> list[BondbenchError | None]:
    """Step a group chunk by chunk; a variant that fails is dropped from the later chunks with its error."""
    first = variants[0]
    model, plan = first.model, first.plan
    n = len(variants)
    state = np.empty((n, mujoco.mj_stateSize(model, STATE)))
    control = np.empty((n, model.nu + model.nv))
    errors: list[BondbenchError | None] = [None] * n
    live = list(range(n))
    if threads <= 1:  # no pool to wake three thousand times: each variant's own data steps the rest of its chunk
        for k in range(plan.n_chunks + 1):
            for i in list(live):
                v = variants[i]
                try:
                    v.start_chunk(k)
                    if k < plan.n_chunks and v.rolled:
                        step(v.model, v.data, v.rolled, v.name)
                    elif k < plan.n_chunks:
                        check(v.model, v.data, v.name)
                except BondbenchError as err:
                    errors[i] = err
                    live.remove(i)
        return errors
    datas = [mujoco.MjData(model) for _ in range(threads)]
    with mujoco.rollout.Rollout(nthread=threads) as roller:
        for k in range(plan.n_chunks + 1):
            for i in list(live):
                try:
                    variants[i].start_chunk(k, state[i], control[i])
                except BondbenchError as err:
                    errors[i] = err
                    live.remove(i)
            if k == plan.n_chunks or first.rolled == 0 or not live:
                continue
            models = [variants[i].model for i in live]
            rest = np.repeat(control[live][:, None, :], first.rolled, axis=1)
            size = -(-len(live) // len(datas))  # one task per thread: a chunk's few steps cannot carry more
            states, _ = roller.rollout(models, datas, state[live], rest, control_spec=int(CONTROL), chunk_size=size)
            state[live] = states[:, -1, :]
            finite = np.isfinite(states).all(axis=(1, 2))
            for i, ok in zip(list(live), finite, strict=True):
                if not ok:
                    v = variants[i]
                    errors[i] = PhysicsError(f"{v.name}: the state became non-finite in the chunk from t = "
                                             f"{plan.t_chunk[k]:.6g} s")  # fmt: skip
                    live.remove(i)
    return errors
