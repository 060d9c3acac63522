"""The full loader's stepping loop and recorder, compiled: :meth:`FullLoader.simulate`'s steps (each step's
controls, the payload's release) and its samples' raw state in numba kernels on MuJoCo's C API
(:mod:`bondbench.fullbody.capi`), cached to disk; the signals are computed from the raw arrays afterwards
(vectorised, in :class:`~bondbench.fullbody.loader.model._Recorder`).

A sample (:func:`sample`) copies the time, the articulation and axle-roll angles, the recorded sites' positions,
the frames' centre of mass height, orientations and position, the bodies' poses (when kept) and each tyre's
vertical contact load (:func:`tyre_loads`: ``mj_contactForce`` per tyre contact, in MuJoCo's contact order, turned
to world z through the contact frame). :func:`run` returns after a sample the caller asked for (a streamed part's
end, every sample under an observer) or at whose step MuJoCo has warned (then before recording it); the caller
checks, emits and resumes.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from bondbench.fullbody.capi import STATE_TIME, mj_contactForce, mj_getState, mj_step


@intrinsic
def _fma(typingctx, a, b, c):
    """``a * b + c`` rounded once (LLVM's ``llvm.fma``, in hardware where the CPU has it), for float64s."""

    def codegen(context, builder, signature, args):
        f64 = ir.DoubleType()
        fma = builder.module.declare_intrinsic("llvm.fma", [f64], ir.FunctionType(f64, [f64, f64, f64]))
        return builder.call(fma, args)

    return types.float64(types.float64, types.float64, types.float64), codegen


@njit(cache=True)
def tyre_loads(m, d, ncon, frame, geom, wheel_of, force, out):
    """Vertical (world z) contact force on each tyre (N) into ``out``: every contact of a tyre, in MuJoCo's order,
    its force on geom2 (``mj_contactForce``, contact frame) along world z, signed for the tyre; the projection is
    the sum of products in axis order, each product added by a fused multiply-add (as ``np.vecdot`` takes it on a
    CPU with FMA, the former driver's; the same numbers on every CPU). ``ncon``, ``frame``,
    ``geom``: :class:`~bondbench.fullbody.capi.Contacts`; ``wheel_of``: geom id -> wheel index (-1: no tyre);
    ``force``: (6,) scratch."""
    out[:] = 0.0
    for c in range(ncon[0]):
        first, second = geom[c, 0], geom[c, 1]
        wheel = wheel_of[first] if wheel_of[first] >= 0 else wheel_of[second]
        if wheel < 0:
            continue
        mj_contactForce(m, d, c, force.ctypes.data)
        z = _fma(frame[c, 8], force[2], _fma(frame[c, 5], force[1], frame[c, 2] * force[0]))
        out[wheel] += z if wheel_of[second] >= 0 else -z


@njit(cache=True)
def sample(m, d, i, views, index, record):
    """Record the present state as sample ``i``. ``views``: the data's qpos, site_xpos, xipos, xmat, xpos, xquat
    and its :class:`~bondbench.fullbody.capi.Contacts` (ncon, frame, geom); ``index``: qpos addresses (artic,
    axle_roll), site ids, pose body ids, rear and front frame body ids, geom -> wheel; ``record``: the
    recorder's arrays (time, q, site positions, com z, rotations, front position, poses (0 rows: none), loads)."""
    qpos, site_xpos, xipos, xmat, xpos, xquat, ncon, frame, geom = views
    qadr, sites, bodies, rf, ff, wheel_of = index
    r_t, r_q, r_site, r_com_z, r_rot, r_front, r_pose, r_loads = record
    now = np.empty(1)
    mj_getState(m, d, now.ctypes.data, STATE_TIME)
    r_t[i] = now[0]
    for j in range(qadr.size):
        r_q[i, j] = qpos[qadr[j]]
    for j in range(sites.size):
        for a in range(3):
            r_site[i, j, a] = site_xpos[sites[j], a]
    r_com_z[i] = xipos[rf, 2]
    for a in range(9):
        r_rot[i, 0, a // 3, a % 3] = xmat[rf, a]
        r_rot[i, 1, a // 3, a % 3] = xmat[ff, a]
    for a in range(3):
        r_front[i, a] = xpos[ff, a]
    if r_pose.shape[0]:
        for j in range(bodies.size):
            for a in range(3):
                r_pose[i, j, a] = xpos[bodies[j], a]
            for a in range(4):
                r_pose[i, j, 3 + a] = xquat[bodies[j], a]
    tyre_loads(m, d, ncon, frame, geom, wheel_of, np.empty(6), r_loads[i])


@njit(cache=True)
def run(m, d, k, plan, controls, held, warnings, views, index, record, stop):
    """Take steps ``k, k+1, ...`` of one run, each with its row of ``controls`` in ``ctrl`` and the payload's
    weld (equality ``hold``) switched off from step ``release`` on, recording a sample after every
    ``per_sample``-th step; returns the number of steps taken when it stopped (see the module).

    ``m``, ``d``: mjModel*, mjData* (:func:`~bondbench.fullbody.capi.address`); ``plan``: (nsteps, per_sample,
    release, hold); ``held``: the data's ctrl and eq_active; ``warnings``: its warning counts; ``views``,
    ``index``, ``record``: as :func:`sample`; ``stop``: per sample, return after it.
    """
    nsteps, per_sample, release, hold = plan
    ctrl, eq_active = held
    while k < nsteps:
        if k == release:
            eq_active[hold] = 0
        for a in range(ctrl.size):
            ctrl[a] = controls[k, a]
        mj_step(m, d)
        k += 1
        if k % per_sample == 0:
            if warnings.any():  # every warning since the previous sample: the caller raises
                return k
            i = k // per_sample
            sample(m, d, i, views, index, record)
            if stop[i]:
                return k
    return k
