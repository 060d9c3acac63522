"""The full loader's settled start: a rest state at the keyframe's place, the same as the reduced model's start.

Released from the keyframe (0.74 m, level) the machine rises to its rest height and pitches; the tyres slip and
roll in that transient and leave it about 11 mm forward, where no force holds it (level ground, the drives at zero
speed are dampers). The settle moves it back horizontally; these tests check that the move changes nothing but
the place and that both models then start where the scenario's bumps were placed from (the keyframe).
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from bondbench.compare.loader import runs
from bondbench.compare.registry import get, read
from bondbench.fullbody.engine import step
from bondbench.fullbody.loader import FullLoader
from bondbench.mjcf.terrain import Bump


def _keyframe_pivot(m: mujoco.MjModel) -> np.ndarray:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_kinematics(m, d)
    return d.site("axle_pivot").xpos.copy()


@pytest.fixture(scope="module")
def settled() -> tuple[FullLoader, FullLoader]:
    """The loader settled as it is, and settled without the move back (its transient's place)."""
    moved = FullLoader.from_mjcf()
    moved._settle()
    left = FullLoader.from_mjcf()
    left._recentre = lambda d: None  # type: ignore[method-assign]
    left._settle()
    return moved, left


def test_settle_ends_at_the_keyframe_place(settled: tuple[FullLoader, FullLoader]) -> None:
    moved, left = settled
    home = _keyframe_pivot(moved.model)
    assert np.allclose(moved._settled_data().site("axle_pivot").xpos[:2], home[:2], atol=1e-9)
    d, m, s = left._settled_data(), left.model, left._settle()
    drift = d.site("axle_pivot").xpos[0] - home[0]
    assert 5e-3 < drift < 20e-3  # the transient's creep (10.7 mm) that the move takes out
    # and its cause: the rear wheels turned with the pitching frame, rolling R (pitch + spin), and the fore-aft
    # tyre spring (the tread's slide, behind the hub when negative) took the pitched axis' share of the load
    q = lambda name: d.qpos[m.jnt_qposadr[m.joint(name).id]]  # noqa: E731
    rolled = s.hub_height[2] * (s.euler[1] + q("wheel_rl_spin")) - q("tyre_long_rl")
    assert drift == pytest.approx(rolled, abs=5e-5)


def test_moved_state_is_the_same_rest_state(settled: tuple[FullLoader, FullLoader]) -> None:
    """Height, attitude, hub heights and tyre loads unchanged by the move; and it stays put, controls at rest."""
    moved, left = settled
    a, b = moved._settle(), left._settle()
    assert a.com_z == pytest.approx(b.com_z, abs=1e-6)  # m: floating point of the moved sums
    assert np.allclose(a.euler, b.euler, atol=1e-7)
    assert np.allclose(a.hub_height, b.hub_height, atol=1e-6)
    da, db = moved._settled_data(), left._settled_data()
    assert np.allclose(moved._tyre_loads(da), left._tyre_loads(db), rtol=1e-6)
    start = da.site("axle_pivot").xpos.copy()
    da.ctrl[:] = 0.0
    step(moved.model, da, int(round(1.0 / moved.model.opt.timestep)), "test")
    assert np.linalg.norm(da.site("axle_pivot").xpos - start) < 5e-5


def test_a_wheel_on_a_bump_is_not_moved() -> None:
    """Standing on a bump, the machine's support depends on its place: the settle leaves it where it came to rest."""
    x, y = runs.wheel_positions()["rl"]
    loader = FullLoader.from_mjcf(bumps=(Bump(x=x + 0.3, y=y, length=1.6, width=0.7, height=0.05),))
    s = loader._settled_data()
    assert not loader._on_floor(s)
    assert abs(s.site("axle_pivot").xpos[0] - _keyframe_pivot(loader.model)[0]) > 1e-3


@pytest.mark.parametrize("name", ["loader_static", "loader_turn", "loader_bump_rear_left"])
def test_both_models_start_at_the_same_place(name: str) -> None:
    """Full and default reduced loader: the rear axle pivot's x and y at t = 0 agree, at the keyframe's place,
    from which the scenario's bumps are placed (``runs.wheel_positions``)."""
    scenarios = {s.name: s for f in get("loader").scenario_files for s in read(f)}
    scenario = dataclasses.replace(scenarios[name], duration=0.1)
    starts = [runs.simulate(scenario, model, poses=False)[0].signals for model in ("fullbody", "reduced")]
    for signal in ("x", "y"):
        assert starts[0][signal][0] == pytest.approx(starts[1][signal][0], abs=1e-6)
    assert starts[0]["x"][0] == pytest.approx(runs.wheel_positions()["rl"][0], abs=1e-6)
