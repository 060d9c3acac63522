"""The reduced loader's ladder of variants: registry plumbing, sizes, and the extended variant's mass model
against sums computed here from the compiled MJCF."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bondbench.compare.cli import build_parser
from bondbench.compare.machine import Setting
from bondbench.compare.registry import get
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import BondbenchError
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
    # the surge, sway and yaw momenta, each axle's lateral tyre springs (and its fore-aft ones, where the MJCF has them)
    added = 3 + len(extended.mass_model.lateral) + len(extended.mass_model.longitudinal)
    assert paper["states"] == 9 and ext["states"] == 9 + added == 16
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
    from bondbench.compare.registry import builtin

    scenario = builtin()["loader_static"]
    a = machine.simulate(scenario, "reduced", None, Setting(reduced="paper"))[1]
    b = machine.simulate(scenario, "reduced", None, Setting(reduced="extended"))[1]
    assert a["states"] == 9 and b["states"] == 16  # surge, sway, yaw; each axle's lateral and fore-aft springs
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
