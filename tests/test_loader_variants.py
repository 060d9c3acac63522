"""The reduced loader's ladder of variants: registry plumbing, sizes, and the extended variant's mass model
against sums computed here from the compiled MJCF."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from test_loader_step_pipeline import _principal

from bondbench.compare.cli import build_parser
from bondbench.compare.loader import runs
from bondbench.compare.machine import Setting
from bondbench.compare.registry import builtin, get
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.loader.names import INPUTS
from bondbench.mjcf.names import evaluate_inputs
from bondbench.reduced.loader import VARIANTS, ExtendedLoader, ReducedLoader


@pytest.fixture(scope="module")
def extended() -> ExtendedLoader:
    return ExtendedLoader.from_mjcf()


def test_the_loader_registers_its_variants_with_extended_first():
    machine = get("loader")
    assert machine.variants == ("extended", "paper") == tuple(VARIANTS)
    assert machine.default_variant == "extended" and machine.variant(None) == "extended"
    assert machine.variant("paper") == "paper"
    with pytest.raises(BondbenchError, match="no reduced variant"):
        machine.variant("nonsense")
    assert get("truck").variants == () and get("truck").variant("paper") is None


@pytest.mark.parametrize("argv", [["run", "loader", "--reduced", "paper"], ["validate", "--reduced", "paper"],
                                  ["bench", "--machine", "loader", "--reduced", "paper"]])  # fmt: skip
def test_reduced_option_on_run_validate_and_bench(argv):
    assert build_parser().parse_args(argv).reduced == "paper"


def test_variants_report_their_sizes(extended):
    paper = ReducedLoader.from_mjcf().counts()
    ext = extended.counts()
    # the surge, sway and yaw momenta, each axle's lateral tyre springs, each wheel's fore-aft tyre spring and its
    # tread's momentum (the wheel's spin inertia at the contact)
    added = 3 + len(extended.mass_model.lateral) + 2 * len(extended.mass_model.treads)
    assert paper["states"] == 9 and ext["states"] == 9 + added == 22
    assert ext["operations"] > 0 and ext["equations"] > paper["equations"]


def test_mass_model_totals_equal_the_compiled_model(extended):
    m = mujoco.MjModel.from_xml_path(str(model_path("loader", "scene.xml")))
    mm = extended.mass_model
    total = mm.rear.mass + mm.front.mass + extended.params.linkage.boom_mass + extended.params.linkage.bucket_mass
    assert total + extended.params.payload_mass == pytest.approx(float(m.body_mass.sum()), rel=1e-12)
    assert extended._home["mass"] == pytest.approx(float(m.body_mass.sum()), rel=1e-12)
    # drive damping: kv (sum_j a_j / R_j)^2 per drive, from the actuators and tendons of the MJCF
    kv = [-m.actuator_biasprm[i][2] for i in range(m.nu) if m.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_TENDON]
    radius = float(m.geom("tyre_fl").size[0])
    assert sum(mm.drive_damping.values()) == pytest.approx(sum(k * (2 * 0.5 / radius) ** 2 for k in kv), rel=1e-12)
    assert mm.drive_damping["front"] == pytest.approx(mm.drive_damping["rear"], rel=1e-12)  # one drive per axle
    # each axle's tyre springs: the sums of its two wheels' tyre_lat_<w> / tyre_long_<w> joints
    for axis, springs in (("lat", mm.lateral), ("long", mm.longitudinal)):
        for axle, (k, c) in springs.items():
            joints = [m.joint(f"tyre_{axis}_{w}") for w in ("fl", "fr", "rl", "rr") if w[0] == axle[0]]
            assert k == pytest.approx(sum(float(m.jnt_stiffness[j.id]) for j in joints), rel=1e-12) and k > 0
            assert c == pytest.approx(sum(float(m.dof_damping[j.dofadr[0]]) for j in joints), rel=1e-12)
    # the wheels' spin at the contacts: the joint-space inertia of each spin joint (MuJoCo's own, armature
    # included) / R^2, and its damping / R^2
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    for axle, (mass, damping) in mm.spin.items():
        dofs = [m.joint(f"wheel_{w}_spin").dofadr[0] for w in ("fl", "fr", "rl", "rr") if w[0] == axle[0]]
        assert mass == pytest.approx(sum(full[i, i] for i in dofs) / radius**2, rel=1e-9)
        assert damping == pytest.approx(sum(float(m.dof_damping[i]) for i in dofs) / radius**2, rel=1e-12)


def test_extended_static_loads_equal_the_paper_variant_at_home(extended):
    paper = ReducedLoader.from_mjcf().static()
    for key, value in extended.static().items():
        assert value == pytest.approx(paper[key], rel=1e-4)


def test_the_loader_simulate_picks_the_variant(monkeypatch):
    machine = get("loader")

    scenario = builtin()["loader_static"]
    a = machine.simulate(scenario, "reduced", None, Setting(reduced="paper"))[1]
    b = machine.simulate(scenario, "reduced", None, Setting(reduced="extended"))[1]
    assert a["states"] == 9 and b["states"] == 22  # surge, sway, yaw; lateral springs; fore-aft springs, treads
    assert np.isfinite(a["operations"])


def test_report_notes_cost_every_variant_on_each_scenario_that_ran():
    from bondbench.compare.api import run

    outcome = run("loader_static")
    lines = get("loader").report_notes([outcome])
    rows = [line for line in lines if line.startswith("| loader_static |")]
    assert [row.split(" | ")[1] for row in rows] == list(VARIANTS)
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[2].endswith("%") and float(cells[2][:-1]) < 5  # loader_static agrees in both variants
        assert int(cells[4]) >= 9 and int(cells[5]) > 0 and float(cells[6]) > 0
    assert get("loader").report_notes([]) == []


@pytest.mark.parametrize("artic", [0.35, 0.6981])
def test_extended_inertia_is_the_mjcf_tensor_of_the_articulated_machine(extended, artic):
    """The extended variant's mass properties at articulation ``artic`` against MuJoCo's own kinematics of the same
    pose (the front half turned by the hinge joint, the payload's free body turned with it about the pin): centre
    of mass and the roll, pitch, yaw and roll-pitch product of inertia; and the graph's principal-axes moduli give
    the chassis that tensor (T^-T diag(I_home) T^-1)."""
    m = mujoco.MjModel.from_xml_path(str(model_path("loader", "scene.xml")))
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    pin = d.site("artic_pin").xpos.copy()
    com0 = m.body_mass[1:] @ d.xipos[1:] / m.body_mass[1:].sum()
    d.qpos[m.jnt_qposadr[m.joint("artic").id]] = artic
    payload = m.jnt_qposadr[m.joint("payload").id]
    c, s = np.cos(artic), np.sin(artic)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    d.qpos[payload : payload + 3] = pin + turn @ (d.qpos[payload : payload + 3] - pin)
    quat = np.empty(4)
    half = np.array([np.cos(artic / 2), 0.0, 0.0, np.sin(artic / 2)])
    mujoco.mju_mulQuat(quat, half, d.qpos[payload + 3 : payload + 7].copy())
    d.qpos[payload + 3 : payload + 7] = quat
    mujoco.mj_kinematics(m, d)
    mass = m.body_mass[1:]
    com = mass @ d.xipos[1:] / mass.sum()
    tensor = np.zeros((3, 3))
    for b in range(1, m.nbody):
        rot, r = d.ximat[b].reshape(3, 3), d.xipos[b] - com
        tensor += rot @ np.diag(m.body_inertia[b]) @ rot.T + m.body_mass[b] * (r @ r * np.eye(3) - np.outer(r, r))
    link, held = extended._rest(extended.params)
    rows = extended._mass_rows(extended.params, np.array([artic]), link, held)
    props = {"com": rows[1:4].T, "jx": rows[4], "jy": rows[5], "jz": rows[6], "jxy": rows[7]}
    np.testing.assert_allclose(props["com"][0], com - com0, atol=1e-5)  # the linkage solved, not read: ~2e-6 m
    axle = extended.params.axle.inertia
    assert props["jx"][0] + axle == pytest.approx(tensor[0, 0], rel=1e-5)
    assert props["jy"][0] == pytest.approx(tensor[1, 1], rel=1e-5)
    assert props["jz"][0] == pytest.approx(tensor[2, 2], rel=1e-5)
    assert props["jxy"][0] == pytest.approx(tensor[0, 1], rel=1e-5)
    assert tensor[0, 1] ** 2 > 0.1 * tensor[0, 0] * tensor[1, 1]  # the coupling the principal axes carry
    moduli = _principal(props["jx"], props["jxy"], props["jy"], extended._home)  # the kernel's (its reference)
    t = np.array([[moduli[f"tilt_{a}_{b}"][0] for b in ("wx", "wy")] for a in ("wx", "wy")])
    inv = np.linalg.inv(t)
    seen = inv.T @ np.diag([extended._home["jx"], extended._home["jy"]]) @ inv
    np.testing.assert_allclose(seen, [[props["jx"][0], props["jxy"][0]], [props["jxy"][0], props["jy"][0]]], rtol=1e-9)


def test_extended_front_axle_speed_is_the_paths(extended):
    """Articulating slows the front axle: its speed along its heading on the integrated path (the front wheels'
    mid-point, differentiated) is the drive lag's V f(alpha) - e while steering at the steering pump's rate."""
    scenario = builtin()["loader_steer_rolling"]
    loader, h = extended, 0.005
    t = np.arange(0.0, 8.0, h)
    grid: dict = {}
    rows = loader._stage_rows(evaluate_inputs(runs.inputs(scenario), t, INPUTS, "test"), h, grid)
    cmd, speed, track = grid["cmd"], grid["speed"], grid["track"]
    front = rows[:, loader.system.inputs.index("axle_speed_front")]
    fx, fy = ((track.wheels["fl"][k] + track.wheels["fr"][k]) / 2 for k in (0, 1))
    heading = track.yaw + cmd.artic
    along = np.gradient(fx, h) * np.cos(heading) + np.gradient(fy, h) * np.sin(heading)
    steering = (t > 1.5) & (t < 3.5)  # the articulation ramps at the pump's rate
    slowed = speed[steering] - front[steering]
    assert slowed.min() > 0.005 and slowed.max() > 0.05  # m/s: the front axle runs behind the rear one
    np.testing.assert_allclose(front[steering], along[steering], atol=2e-3)


def test_extended_steady_turn_ground_forces_are_the_centripetal_force(extended, monkeypatch):
    """In a steady turn at working speed, the horizontal forces the extended variant's ground restraints put on the
    machine (each axle's lateral tyre springs along its axle, its drive line along its heading) add up to the
    machine's mass times its centre of mass's centripetal acceleration about the turn's centre: the crossing of
    the two axles' lines (steady articulated-steering kinematics), omega = V sin(alpha) / (lr cos(alpha) + lf)."""
    scenario = builtin()["loader_artic_30_working_loaded"]
    grabbed = {}
    advance = extended.system.advance  # the compiled loop the batch run calls: (states, outputs, error)

    def grab(*args, **kwargs):
        grabbed["run"] = advance(*args, **kwargs)
        return grabbed["run"]

    monkeypatch.setattr(extended.system, "advance", grab)
    result = extended.simulate(runs.inputs(scenario), scenario.duration, sample_rate=scenario.sample_rate)
    outputs, out = grabbed["run"][1], {name: j for j, name in enumerate(extended.system.outputs)}
    tail = slice(-50, None)  # the last second: steady
    alpha = float(np.mean(result.signals["artic"][tail]))
    speed = float(
        np.mean(np.hypot(np.gradient(result.signals["x"], result.t), np.gradient(result.signals["y"], result.t))[tail])
    )
    p, c, s = extended.params, np.cos(alpha), np.sin(alpha)
    # effort on each restraint's junction opposes the machine there: the machine feels minus it, along the direction
    force = np.zeros(2)
    for name, direction in (("lat_front", (-s, c)), ("lat_rear", (0.0, 1.0)), ("long_front", (c, s)),
                            ("long_rear", (1.0, 0.0))):  # fmt: skip
        force -= float(np.mean(outputs[tail, out[f"{name}.force"]])) * np.array(direction)
    omega = speed * s / (p.lr * c + p.lf)
    # the turn's centre, from the rear axle's centre O on its axle line: distance (lf + lr cos) / sin
    centre = np.array([0.0, (p.lf + p.lr * c) / s])
    link, held = extended._rest(p)
    props = extended._mass_rows(p, np.array([alpha]), link, held)
    com = props[1:3, 0] - (np.array(p.rear_frame_origin[:2]) - np.array(p.com[:2]))  # from O
    expected = props[0, 0] * omega**2 * (centre - com)
    np.testing.assert_allclose(force, expected, rtol=0, atol=0.01 * np.linalg.norm(expected))  # 0.4 % measured
    assert np.linalg.norm(expected) > 1e4  # N: a real centripetal load at 2 m/s
