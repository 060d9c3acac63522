"""The reduced bond-graph wheel loader (seed 000) against hand calculations and the full MuJoCo loader."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

import bondbench.fullbody.loader.model as full_model
import bondbench.reduced.loader.operator as reduced_operator
from bondbench.fullbody.loader import FullLoader
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import ModelFileError, SimulationError
from bondbench.mjcf.loader.names import SIGNALS
from bondbench.mjcf.loader.operator import Operator, operate
from bondbench.mjcf.names import WHEELS, names_of
from bondbench.mjcf.terrain import Bump, terrain_height
from bondbench.reduced.loader import ReducedLoader
from bondbench.reduced.loader.envelope import Profiles, effective_road
from bondbench.reduced.loader.params import LoaderParams


@pytest.fixture(scope="module")
def reduced() -> ReducedLoader:
    return ReducedLoader.from_mjcf()


@pytest.fixture(scope="module")
def full() -> FullLoader:
    return FullLoader.from_mjcf()


RAMP = 0.5  # s: an operator moves a lever over half a second (a step would ring the full model's servos)


def levers(lift=(), tilt=(), unload: float | None = None, speed: float = 0.0):
    """Operator inputs: levers ramped to +-1 on the given (start, end, sign) intervals, release at ``unload`` s."""

    def inputs(t: np.ndarray) -> dict[str, np.ndarray]:
        t = np.asarray(t, float)
        out = {"steer": np.zeros_like(t), "speed": np.full_like(t, speed)}
        for name, spans in (("lift_lever", lift), ("tilt_lever", tilt)):
            ramp = lambda a, b: np.clip(np.minimum(t - a, b - t) / RAMP, 0.0, 1.0)  # noqa: E731
            out[name] = sum((sign * ramp(a, b) for a, b, sign in spans), np.zeros_like(t))
        out["unload"] = np.zeros_like(t) if unload is None else (t >= unload).astype(float)
        return out

    return inputs


def test_counts_and_signals(reduced):
    counts = reduced.counts()
    # heave, roll, pitch and axle-roll momenta; four tyre springs and the axle spring
    assert counts["states"] == 9
    assert counts["equations"] == counts["state_equations"] + counts["output_equations"]
    r = reduced.simulate(levers(), 0.5)
    assert list(r.signals) == names_of(SIGNALS)
    assert r.model == "reduced" and len(r.t) == 51
    assert set(r.poses) == {"rear_frame", *(f"wheel_{w}" for w in WHEELS)}
    # at rest from equilibrium nothing moves
    assert max(np.abs(r.signals[k]).max() for k in ("heave", "roll", "pitch", "tyre_defl_fl")) < 1e-9


@pytest.mark.parametrize("degrees", [-40, -20, 0, 20, 40])
def test_anchors_match_full_model_wheels(reduced, full, degrees):
    """Table I turns each half by alpha/2 about the centre of mass; the real halves turn about the
    articulation pin P. In axes turned by alpha/2 from the rear frame, origin at P, a front wheel truly sits at
    R(alpha/2)(w - P) and Table I puts it at R(alpha/2)(w - G) - (P - G) (G: centre of mass): the difference
    is (R(+-alpha/2) - I)(P - G), of length 2|P - G| sin(|alpha|/4) ~ |P - G| |alpha|/2 for every wheel, the
    small-angle error the paper accepts (zero when straight)."""
    alpha = math.radians(degrees)
    m = full.model
    d = mujoco.MjData(m)
    d.qpos[m.jnt_qposadr[m.joint("artic").id]] = alpha
    mujoco.mj_kinematics(m, d)
    p = reduced.params
    pin = d.site("artic_pin").xpos[:2] - np.array(p.com[:2])
    turn = lambda a, v: np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) @ v  # noqa: E731
    bound = 2 * np.linalg.norm(pin) * math.sin(abs(alpha) / 4)
    table = reduced.anchors(alpha)
    for w in WHEELS:
        true = turn(-alpha / 2, d.site(f"wheel_{w}").xpos[:2] - np.array(p.com[:2]) - pin)
        error = np.array(table[w]) - pin - true
        sign = 1.0 if w[0] == "f" else -1.0
        assert error == pytest.approx(turn(sign * alpha / 2, pin) - pin, abs=1e-9)
        assert np.linalg.norm(error) == pytest.approx(bound, abs=1e-9)
    assert bound <= 0.6 * abs(alpha) / 2 + 1e-12  # |P - G| = 0.59 m here: <= 0.21 m at 40 deg
    if degrees == 0:
        assert all(np.allclose(table[w], p.anchors[w], atol=1e-12) for w in WHEELS)


def test_static_tyre_loads_match_full_model(reduced, full):
    red, ful = reduced.static(), full.static()
    weight = reduced.params.mass * reduced.params.gravity
    assert sum(red[f"tyre_load_{w}"] for w in WHEELS) == pytest.approx(weight, rel=1e-9)
    for w in WHEELS:
        assert red[f"tyre_load_{w}"] == pytest.approx(ful[f"tyre_load_{w}"], rel=0.02)
        assert red[f"tyre_compression_{w}"] == pytest.approx(red[f"tyre_load_{w}"] / 8.0e5, rel=1e-9)
    # hand calculation: front share = weight * (x_G - x_rear) / wheelbase, G the centre of mass at qpos0 (the
    # cylinders' sag under load moves the payload by a few mm: 0.1 %)
    a = reduced.params.anchors
    front = weight * -a["rl"][0] / (a["fl"][0] - a["rl"][0])
    assert red["tyre_load_fl"] + red["tyre_load_fr"] == pytest.approx(front, rel=1e-3)


def test_lift_and_dump_cycle_matches_full_model(reduced, full):
    # lift 4 s, dump 2.3 s (just short of the tilt stroke's end stop, where the full model's piston rings on
    # impact), roll back 1 s
    cycle = levers(lift=[(0.0, 4.0, 1.0)], tilt=[(5.0, 7.3, -1.0), (8.5, 9.5, 1.0)])
    red, ful = reduced.simulate(cycle, 10.5), full.simulate(cycle, 10.5)
    assert np.allclose(red.t, ful.t)
    for name in ("boom_angle", "bucket_angle"):
        assert np.abs(red.signals[name] - ful.signals[name]).max() < math.radians(0.5), name
    gap = np.hypot(red.signals["load_x"] - ful.signals["load_x"], red.signals["load_z"] - ful.signals["load_z"])
    assert gap.max() < 0.01
    # and the cycle did something: boom up ~30 deg, bucket dumped well past horizontal
    assert np.ptp(red.signals["boom_angle"]) > math.radians(25)
    assert red.signals["bucket_angle"].min() < -0.4


def test_bump_under_one_rear_wheel_rolls_the_axle():
    """Figs. 12-13: opposite rear suspension displacements, the pivot moving with the wheels' average; Fig. 14:
    no axle roll from the machine's own weight."""
    bump = Bump(x=1.5, y=1.1, length=1.0, width=0.6, height=0.08)
    model = ReducedLoader.from_mjcf(bumps=[bump])
    assert abs(model.x_eq[model.system.state_names.index("axle.k")]) < 1e-12  # own weight: no axle roll
    r = model.simulate(levers(speed=1.0), 4.0)
    s, p = r.signals, model.params
    assert terrain_height([bump], *r.poses["wheel_rl"][:, :2].T).max() > 0.07
    assert terrain_height([bump], *r.poses["wheel_rr"][:, :2].T).max() == 0.0
    hub = {w: r.poses[f"wheel_{w}"][:, 2] - p.wheel_z[w] for w in ("rl", "rr")}  # rear hub rise (m)
    pivot = r.poses["rear_frame"][:, 2] - p.rear_frame_origin[2]  # the axle pivot: rear-frame origin
    assert np.abs(pivot).max() > 0.01
    # exact but for the road input: the integrated road rate differs from the sampled height by the boundary
    # term of Simpson's rule on central differences, <= dt/6 * max rate (dt = 0.01 s, rate = pi H V / L)
    road = r.stats.timestep_s / 6 * math.pi * bump.height * 1.0 / bump.length
    assert np.allclose(pivot, 0.5 * (hub["rl"] + hub["rr"]), atol=road)
    # suspension displacement: chassis point above the wheel minus the wheel, the chassis rolling about x
    b = p.axle.half_track
    susp = {"rl": pivot + b * s["roll"] - hub["rl"], "rr": pivot - b * s["roll"] - hub["rr"]}
    assert np.abs(susp["rl"]).max() > 0.02
    assert np.allclose(susp["rl"], -susp["rr"], atol=2 * road)
    assert np.allclose(susp["rl"], -b * s["axle_roll"], atol=road)


def test_own_weight_with_the_machine_articulated():
    """Turned by 20 deg the front half carries its weight off-centre: the front tyres share it unevenly, but the
    oscillating axle passes (almost) no roll moment, so the rear tyres stay equal (Fig. 14)."""
    model = ReducedLoader.from_mjcf()
    u = model.u_home.copy()
    inp = {n: j for j, n in enumerate(model.system.inputs)}
    half = math.radians(20) / 2
    u[inp["cos_half_artic"]], u[inp["sin_half_artic"]] = math.cos(half), math.sin(half)
    for name in ("implement", "payload"):
        x, y = u[inp[f"{name}_x"]], u[inp[f"{name}_y"]]
        u[inp[f"{name}_x"]], u[inp[f"{name}_y"]] = x * math.cos(half) - y * math.sin(half), x * math.sin(half)
    x = model.system.equilibrium(u)
    y = model.system.output_values(x, u)
    load = {w: y[model._out[f"tyre_{w}.force"]] for w in WHEELS}
    assert abs(load["fl"] - load["fr"]) > 0.05 * load["fl"]
    assert abs(load["rl"] - load["rr"]) < 0.002 * load["rl"]


def test_raise_then_unload_pitches_and_settles(reduced):
    """Fig. 19: raise the loaded bucket, release the payload a few seconds in: the chassis pitches, settles at
    another angle, and the front and rear tyre deformations differ (front unloads, rear loads)."""
    r = reduced.simulate(levers(lift=[(0.0, 3.0, 1.0)], unload=5.0), 16.0)
    s = r.signals
    before, after = s["t"] < 5.0, s["t"] > 14.0
    pitch_before, pitch_after = s["pitch"][before][-1], s["pitch"][after].mean()
    assert pitch_before - pitch_after > 0.01  # nose up after the release
    assert np.ptp(s["pitch"][after]) < 0.02 * abs(pitch_after - pitch_before)  # settled
    swing = s["pitch"][(s["t"] > 5.0) & (s["t"] < 7.0)]
    assert swing.min() < pitch_after - 0.05 * abs(pitch_after - pitch_before)  # overshoot: the initial pitching
    front, rear = s["tyre_defl_fl"][-1], s["tyre_defl_rl"][-1]
    assert front < -0.02 and rear > 0.01
    # hand calculation of the final loads: weights without the payload, moments about the rear axle
    p = reduced.params
    a = p.anchors
    link = p.linkage.solve(s["lift_cyl_len"][-1:], s["tilt_cyl_len"][-1:])
    implement_x = p.front_origin[0] + link["implement_x"][0]
    w_impl = (p.linkage.boom_mass + p.linkage.bucket_mass) * p.gravity
    moment = p.frame_mass * p.gravity * (p.frame_com[0] - a["rl"][0]) + w_impl * (implement_x - a["rl"][0])
    front_load = moment / (a["fl"][0] - a["rl"][0])
    assert s["tyre_load_fl"][-1] + s["tyre_load_fr"][-1] == pytest.approx(front_load, rel=0.01)


LAW = Operator(
    steer_gain=2.0,
    steer_rate=0.5,
    artic_limit=0.6,
    lift_speed=0.2,
    tilt_speed=0.3,
    k_load=0.25,
    payload_rated_mass=4000.0,
    payload_mass=2000.0,
    lift_stroke=(-0.1, 1.0),
    tilt_stroke=(-0.5, 0.1),
)


def test_operator_law_rate_limits_and_clips_the_articulation_request():
    """By hand: steer 0.25 asks 2 x 0.25 = 0.5 rad, reached at 0.5 rad/s from 0.1 rad: 0.05 rad per 0.1 s step,
    so 0.15, 0.20, ... 0.50 after 8 steps; steer 1 asks 2 rad, clipped to 0.6; back to -0.1 (asks -0.2) it ramps
    down at the same rate."""
    steer = np.array([0.25] * 10 + [1.0] * 4 + [-0.1] * 18)
    zero = np.zeros_like(steer)
    cmd = operate(LAW, {"steer": steer, "lift_lever": zero, "tilt_lever": zero, "unload": zero}, 0.1, artic0=0.1)
    ramp = [0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.5, 0.5, 0.55, 0.6, 0.6, 0.6]
    down = [0.6 - 0.05 * k for k in range(1, 17)] + [-0.2, -0.2]
    np.testing.assert_allclose(cmd.artic, ramp + down, atol=1e-12)


def test_operator_law_slows_the_pistons_with_the_load_until_released_for_good():
    """By hand: lift 0.5 x 0.2 x (1 - 0.25 x 2000 / 4000) = 0.0875 m/s held, 0.1 m/s once released (and still
    after ``unload`` drops back: a released payload stays released); the levers clip at +-1."""
    n = 6
    lift = np.array([0.5, 0.5, 0.5, 0.5, 3.0, -3.0])
    tilt = np.array([-0.5, 1.0, -1.0, 0.0, 1.0, -1.0])
    unload = np.array([0.0, 0.49, 0.5, 0.0, 0.0, 1.0])
    cmd = operate(LAW, {"steer": np.zeros(n), "lift_lever": lift, "tilt_lever": tilt, "unload": unload}, 0.01)
    np.testing.assert_array_equal(cmd.held, [True, True, False, False, False, False])
    np.testing.assert_allclose(cmd.lift_velocity, [0.0875, 0.0875, 0.1, 0.1, 0.2, -0.2], rtol=1e-15)
    np.testing.assert_allclose(cmd.tilt_velocity, [-0.13125, 0.2625, -0.3, 0.0, 0.3, -0.3], rtol=1e-15)
    assert LAW.slow_down(2000.0) == pytest.approx(0.875, rel=1e-15) and LAW.slow_down(0.0) == 1.0


def test_both_models_read_one_operator_and_call_the_one_law(reduced, full, monkeypatch):
    """The same Operator from the MJCF in both; each model's commands come from the shared ``operate`` with its
    own step: the reduced model's stage grid (half its RK4 step) and the full model's timestep."""
    assert reduced.params.operator == full.op
    assert reduced.params.operator.artic_limit == pytest.approx(math.radians(40), abs=1e-4)
    assert reduced_operator.operate is operate and full_model.operate is operate
    steps = []

    def spy(op, u, h, artic0=0.0):
        steps.append(h)
        return operate(op, u, h, artic0)

    monkeypatch.setattr(reduced_operator, "operate", spy)
    monkeypatch.setattr(full_model, "operate", spy)
    red = reduced.simulate(levers(lift=[(0.0, 0.3, 1.0)]), 0.3)
    ful = full.simulate(levers(lift=[(0.0, 0.3, 1.0)]), 0.3)
    assert steps == [red.stats.timestep_s / 2, ful.stats.timestep_s]


def test_reduced_kinematics_integrate_the_law_to_the_stroke_end(reduced):
    """Full lift lever, empty bucket: the extension e_k = v k h follows the lever (v = lift_speed), the drive's
    first-order lag (gain g = 1 - exp(-h / tau) per step) trails a ramp by h / g, and the length stops at the
    stroke end; the articulation request reaches the limit."""
    p, h = reduced.params, 0.005
    t = np.arange(0.0, 8.0, h)
    one = np.ones_like(t)
    k = reduced_operator.kinematics(p, {"steer": one, "lift_lever": one, "tilt_lever": 0 * t, "unload": one}, h)
    length0, (_, top) = p.linkage.lift_length0, p.operator.lift_stroke
    trail = h / (1.0 - math.exp(-h / p.drives.lift_lag))
    ramp = (t > 1.0) & (t < 2.0)
    expected = length0 + p.operator.lift_speed * (t[ramp] - trail)
    np.testing.assert_allclose(k.lift_length[ramp], expected, atol=1e-9)
    assert k.lift_length[-1] == pytest.approx(length0 + top, abs=1e-9)
    assert k.artic.max() == pytest.approx(p.operator.artic_limit, abs=1e-6)
    assert not k.held.any()


def test_reduced_model_rejects_a_numeric_outside_the_contract_range(tmp_path, bad_scene):
    path = bad_scene(tmp_path, ('name="k_load" data="0.3"', 'name="k_load" data="1.5"'))
    with pytest.raises(ModelFileError, match=r"custom numeric 'k_load' must be in \[0, 1\)"):
        LoaderParams.from_mjcf(path)


def test_missing_names_are_listed_in_one_error(tmp_path):
    spec = mujoco.MjSpec.from_file(str(model_path("loader", "scene.xml")))
    spec.delete(spec.site("bucket_lip"))
    spec.delete(spec.joint("axle_roll"))
    spec.delete(spec.numeric("steer_rate"))
    spec.delete(spec.key("home"))
    spec.body("boom").name = "arm"
    broken = tmp_path / "broken.xml"
    broken.write_text(spec.to_xml())
    with pytest.raises(ModelFileError) as err:
        ReducedLoader.from_mjcf(broken)
    message = str(err.value)
    assert str(broken) in message
    for name in ("body 'boom'", "joint 'axle_roll'", "numeric 'steer_rate'", "site 'bucket_lip'"):
        assert name in message


def test_nonfinite_state_stops_with_time_and_state():
    params = dataclasses.replace(LoaderParams.from_mjcf(), tyre_stiffness=-2e7)  # a bad parameter: unstable
    with pytest.raises(SimulationError, match=r"state '.+' became .+ at t = [0-9.]+ s"):
        ReducedLoader(params).simulate(levers(lift=[(0.0, 10.0, 1.0)]), 10.0)


def test_envelope_equals_the_point_road_on_a_long_bump_and_spreads_a_short_one(reduced):
    """A sphere rides a bump much longer than its contact patch at the bump's height; a short one it feels
    sooner and longer, on gentler flanks, up to its crest. Over a block the first touch is where the corner
    enters the sphere at its static height, and on a top lower than the static compression d0 the floor still
    pushes as well (the full model's separate floor and bump contacts): the hub rises by (d0 + H) / 2."""
    p = reduced.params
    radius, d0 = p.tyre_radius["fl"], reduced.compression["fl"]
    x = np.linspace(-30.0, 30.0, 6001)
    y = np.zeros_like(x)
    long = Bump(x=0.0, y=0.0, length=40.0, width=2.0, height=0.3)
    eff, point = effective_road(Profiles.of([long]), x, y, radius, d0), terrain_height([long], x, y)
    high = point > d0 + 0.05  # the floor no longer touched
    assert high.sum() > 2000
    assert np.abs(eff - point)[high].max() < 1e-3
    short = Bump(x=0.0, y=0.0, length=0.4, width=2.0, height=0.15)
    eff, point = effective_road(Profiles.of([short]), x, y, radius, d0), terrain_height([short], x, y)
    assert eff.max() == pytest.approx(short.height, abs=1e-3)  # it rests on the crest
    slope = np.abs(np.gradient(eff, x)).max()
    assert 0.5 * np.abs(np.gradient(point, x)).max() > slope > 0.05  # gentler than the bump's flanks
    assert np.ptp(x[eff > 1e-6]) > 2 * np.ptp(x[point > 0])  # felt over more than twice the bump's length
    assert np.allclose(eff, eff[::-1], atol=1e-6)  # symmetric bump, symmetric envelope
    for height, top in ((0.15, 0.15), (0.05, 0.5 * (d0 + 0.05))):
        block = Bump(x=0.0, y=0.0, length=2.0, width=2.0, height=height, shape="block")
        reach = 1.0 + math.sqrt(radius**2 - (radius - d0 - height) ** 2)  # centre to corner, horizontally
        at = np.array([-reach - 0.01, -reach + 0.01, 0.0])
        eff = effective_road(Profiles.of([block]), at, np.zeros(3), radius, d0)
        assert abs(eff[0]) < 1e-12 and 1e-6 < eff[1] < 0.01
        assert eff[2] == pytest.approx(top, abs=1e-6)


def test_acceleration_pitches_the_nose_up_and_shifts_load_rearwards(reduced):
    """The d'Alembert force of the prescribed acceleration at the centre of mass height: slow ramp, so the
    tyres carry it quasi-statically, the front losing m a h / wheelbase (hand calculation)."""
    accel = 0.4  # m/s^2 over 5 s

    def inputs(t):
        z = np.zeros_like(t)
        return {"steer": z, "speed": accel * np.clip(t - 1.0, 0.0, 5.0), "lift_lever": z, "tilt_lever": z,
                "unload": z}  # fmt: skip

    r = reduced.simulate(inputs, 5.0)
    s, p = r.signals, reduced.params
    ramp = (r.t > 3.0) & (r.t < 5.0)
    assert s["pitch"][ramp].max() < 0.0 and abs(s["pitch"][r.t < 0.99]).max() < 1e-12
    front = s["tyre_load_fl"] + s["tyre_load_fr"]
    base = p.anchors["fl"][0] - p.anchors["rl"][0]
    transfer = p.mass * accel * reduced.travel_ratio * p.com[2] / base
    assert front[0] - front[ramp].mean() == pytest.approx(transfer, rel=0.05)


def test_linkage_rates_and_holding_pushes_are_the_poses_derivatives(reduced):
    """The closed-form derivatives of the load and implement points by each cylinder length are central
    differences of the solved poses (1 um), and the holding pushes are the weights' virtual work on them."""
    lk = reduced.params.linkage
    lift = lk.lift_length0 + np.linspace(0.0, 0.3, 40)
    tilt = lk.tilt_length0 + np.linspace(0.0, -0.4, 40)
    rows = lk.solve_with_rates(lift, tilt)
    step = 1e-6
    for j, (dl, dt) in enumerate(((step, 0.0), (0.0, step))):
        up, down = lk.solve(lift + dl, tilt + dt), lk.solve(lift - dl, tilt - dt)
        for r, name in enumerate(("load_x", "load_z", "implement_x", "implement_z")):
            np.testing.assert_allclose(rows[8 + 4 * j + r], (up[name] - down[name]) / (2 * step), atol=1e-6, rtol=0)
    mass, g = 2000.0, 9.81
    push_lift, push_tilt = lk.holding_forces(lift, tilt, np.full(40, mass), g)
    implement = (lk.boom_mass + lk.bucket_mass) * g
    np.testing.assert_allclose(push_lift, mass * g * rows[9] + implement * rows[11], rtol=1e-12)
    np.testing.assert_allclose(push_tilt, mass * g * rows[13] + implement * rows[15], rtol=1e-12)
    assert push_lift.min() > 0.0  # holding the boom up pushes the lift cylinders
