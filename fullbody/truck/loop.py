"""The full truck's stepping loop, compiled: :meth:`FullTruck.simulate`'s chunks (road drive, controllers,
samples) in one numba kernel on MuJoCo's C API (:mod:`bondbench.fullbody.capi`), cached to disk.

Per chunk (the least common period of the controller and the output samples): the driven road DOFs get their
position, velocity and mean-acceleration force; a chunk with neither a sample nor a controller sample takes its
``mj_step``s; otherwise ``mj_step1`` (``mj_forward`` under RK4 and at the last sample), the controllers set
``ctrl`` (:func:`law`, compiled here and interpreted by :class:`~bondbench.fullbody.truck.control.RearControl`),
the sample is recorded, ``mj_step2`` and the chunk's other steps. Each sample's measuring-point accelerations
come from ``mj_rnePostConstraint`` and ``mj_objectAcceleration`` at the sample's state and ``qacc``, as the
Python helpers take them. The kernel returns after a sample that the caller asked for (a streamed part's end, the
last sample) or after which MuJoCo has warned; the caller checks, emits and resumes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from bondbench.fullbody.capi import (
    OBJ_SITE,
    STATE_TIME,
    mj_forward,
    mj_getState,
    mj_objectAcceleration,
    mj_rnePostConstraint,
    mj_step,
    mj_step1,
    mj_step2,
)


def law(pid: bool, kp: float, ki: float, kd: float, ts: float, deflection: float, state) -> float:
    """The contract's law (:mod:`bondbench.mjcf.truck.control`): active force f_k (N, compression +) from the
    deflection y_k (m, compression +) of a P (``pid`` False: kp only) or PID controller with sample period ``ts``
    (s); ``state`` ``[I_{k-1}, e_{k-1}, 1 once e_{k-1} exists]`` (a list or an array row) is updated in place."""
    error = -deflection
    if not pid:
        return -kp * error
    state[0] += error * ts
    derivative = 0.0 if state[2] == 0.0 else (error - state[1]) / ts
    state[1] = error
    state[2] = 1.0
    return -(kp * error + ki * state[0] + kd * derivative)


_law = njit(cache=True)(law)  # here, beside the kernel: numba's disk cache follows the kernel's own file only


@njit(cache=True)
def _points(m, d, sites, gravity, acc, out):
    """Each site's linear acceleration (m/s^2, world axes, gravity excluded) into the rows of ``out``."""
    mj_rnePostConstraint(m, d)
    for row in range(sites.size):
        mj_objectAcceleration(m, d, OBJ_SITE, sites[row], acc.ctypes.data, 0)
        for axis in range(3):
            out[row, axis] = acc[3 + axis] + gravity[axis]  # the world's cacc holds -gravity


@njit(cache=True)
def _copy(out, values):
    """``out[:] = values`` for 1-D arrays (one small function instead of a broadcast per field: a quicker compile)."""
    for n in range(values.size):
        out[n] = values[n]


@njit(cache=True)
def run(m, d, k, grid, road, views, control, record, sites, stop):
    """Step chunks ``k, k+1, ...`` of one run; returns the chunk after which it stopped (see the module).

    ``m``, ``d``: mjModel*, mjData* (:func:`~bondbench.fullbody.capi.address`); ``grid``: (n_chunks, n_pre, chunk,
    out_every, ctrl_every, rk4); ``road``: (qpos, dof addresses, q, v, f per chunk); ``views``: the data's qpos,
    qvel, qacc, qfrc_applied, ctrl, ten_length, ten_velocity, qfrc_constraint, warning counts and the model's
    gravity; ``control``: (actuator ids, tendon ids, equilibrium lengths, PID flags, gains, ts, states);
    ``record``: the ``_Record`` arrays; ``sites``: measuring-point site ids; ``stop``: per sample, return after it.
    """
    n_chunks, n_pre, chunk, out_every, ctrl_every, rk4 = grid
    road_q, road_d, drive_q, drive_v, drive_f = road
    qpos, qvel, qacc, qfrc, ctrl, length, velocity, constraint, warnings, gravity = views
    actuator, tendon, length_eq, pid, gains, ts, state = control
    r_time, r_qpos, r_qvel, r_qacc, r_length, r_velocity, r_ctrl, r_constraint, r_point, r_taken = record
    acc = np.empty(6)
    moved = np.empty(qvel.size)
    now = np.empty(1)
    while k <= n_chunks:
        for a in range(road_q.size):
            qpos[road_q[a]] = drive_q[k, a]
            qvel[road_d[a]] = drive_v[k, a]
            if k < n_chunks:
                qfrc[road_d[a]] = drive_f[k, a]
        j = k - n_pre
        sample = j >= 0 and j % out_every == 0
        act = j >= 0 and ctrl_every > 0 and j % ctrl_every == 0
        if not (sample or act):
            for _ in range(chunk):
                mj_step(m, d)
            k += 1
            continue
        split = k < n_chunks and not rk4
        if split:
            mj_step1(m, d)
        else:
            mj_forward(m, d)
        if act:
            for c in range(actuator.size):
                g = gains[c]
                ctrl[actuator[c]] = _law(pid[c], g[0], g[1], g[2], ts, length_eq[c] - length[tendon[c]], state[c])
        i = j // out_every
        if sample:
            mj_getState(m, d, now.ctypes.data, STATE_TIME)
            r_time[i] = now[0]
            _copy(r_qpos[i], qpos)
            _copy(r_qvel[i], qvel)
            _copy(r_qacc[i], qacc)
            _copy(r_length[i], length)
            _copy(r_velocity[i], velocity)
            _copy(r_ctrl[i], ctrl)
            _copy(r_constraint[i], constraint)
            if not split:  # the forward gave the sample's acceleration
                _points(m, d, sites, gravity, acc, r_point[i])
                r_taken[i] = True
        if split:
            mj_step2(m, d)
            if sample:  # mj_step2 computed the sample's acceleration and constraint forces
                _copy(r_constraint[i], constraint)
                _copy(r_qacc[i], qacc)
                # its integration moved only qpos, qvel and time: at the sample's velocities again, the com frames
                # and site positions of mj_step1 and the sample's qacc give its site accelerations
                _copy(moved, qvel)
                _copy(qvel, r_qvel[i])
                _points(m, d, sites, gravity, acc, r_point[i])
                r_taken[i] = True
                _copy(qvel, moved)
            for _ in range(chunk - 1):
                mj_step(m, d)
        elif k < n_chunks:
            for _ in range(chunk):
                mj_step(m, d)
        if sample and (stop[i] or warnings.any()):
            return k
        k += 1
    return n_chunks
