"""The full quarter-car's stepping loop, compiled: :meth:`FullQuarterCar.simulate`'s steps (road plate driven,
samples recorded) in one numba kernel on MuJoCo's C API (:mod:`bondbench.fullbody.capi`), cached to disk.

Before every step the road plate gets its position, velocity and mean-acceleration force; a step that starts a
sample is taken in two parts around the recording (:func:`step_begin`, :func:`step_finish`), the last sample
after an ``mj_forward``. The kernel returns after a sample the caller asked for (a streamed part's end, the last
sample) or after which MuJoCo has warned; the caller emits, checks and resumes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from bondbench.fullbody.capi import (
    STATE_TIME,
    mj_checkAcc,
    mj_checkPos,
    mj_checkVel,
    mj_forward,
    mj_getState,
    mj_RungeKutta,
    mj_step,
    mj_step1,
    mj_step2,
)


@njit(cache=True)
def step_begin(m: int, d: int, rk4: bool) -> None:
    """The first part of one ``mj_step``: positions, velocities and what derives from them (tendon lengths and
    velocities, sites) then hold at the present state. ``mj_step1``; under RK4, which cannot split, ``mj_step``'s
    own sequence: its checks and ``mj_forward`` (the inputs must already be set: its acceleration is the first
    stage)."""
    if rk4:
        mj_checkPos(m, d)
        mj_checkVel(m, d)
        mj_forward(m, d)
    else:
        mj_step1(m, d)


@njit(cache=True)
def step_finish(m: int, d: int, rk4: bool) -> None:
    """The rest of the step :func:`step_begin` began, bit for bit one ``mj_step``: ``mj_step2``; under RK4
    ``mj_checkAcc`` and ``mj_RungeKutta`` of order 4."""
    if rk4:
        mj_checkAcc(m, d)
        mj_RungeKutta(m, d, 4)
    else:
        mj_step2(m, d)


@njit(cache=True)
def run(m, d, n, n_steps, every, rk4, road, views, rec, time_rec, stop):
    """Take steps ``n, n+1, ...`` of one run; returns the step after which it stopped (see the module).

    ``m``, ``d``: mjModel*, mjData* (:func:`~bondbench.fullbody.capi.address`); ``road``: (qpos address, dof
    address, q, v per step, f per step); ``views``: the data's qpos, qvel, qfrc_applied, ten_length, ten_velocity,
    warning counts and the body, wheel qpos addresses; ``rec``: rows [body qpos, wheel qpos, tendon lengths,
    tendon velocities] per sample, ``time_rec`` their times; ``stop``: per sample, return after it.
    """
    road_q, road_d, q_road, v_road, f_road = road
    qpos, qvel, qfrc, length, velocity, warnings, i_body, i_wheel = views
    nt = length.size
    now = np.empty(1)
    while n <= n_steps:
        qpos[road_q] = q_road[n]
        qvel[road_d] = v_road[n]
        if n < n_steps:
            qfrc[road_d] = f_road[n]
        if n % every:
            mj_step(m, d)  # MuJoCo's warnings are counted: checked at the next sample
            n += 1
            continue
        if n < n_steps:
            step_begin(m, d, rk4)
        else:
            mj_forward(m, d)
        r = n // every
        mj_getState(m, d, now.ctypes.data, STATE_TIME)
        time_rec[r] = now[0]
        row = rec[r]
        row[0], row[1] = qpos[i_body], qpos[i_wheel]
        for t in range(nt):  # element by element: a broadcast assignment compiles slower
            row[2 + t] = length[t]
            row[2 + nt + t] = velocity[t]
        if n < n_steps:
            step_finish(m, d, rk4)
        if stop[r] or warnings.any():
            return n
        n += 1
    return n_steps
