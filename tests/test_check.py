"""``bondbench check``: the loader contract as data and the checker that lists every problem of a file."""

from __future__ import annotations

import re
from pathlib import Path

import mujoco
import pytest

from bondbench.compare.cli import main
from bondbench.compare.loader import check
from bondbench.mjcf import model_path
from bondbench.mjcf.errors import ModelFileError
from bondbench.mjcf.loader import contract
from bondbench.reduced.loader import params as loader_params

LOADER_DIR = model_path("loader", "")


def line_of(path: Path, needle: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


@pytest.mark.parametrize("machine", ["loader", "compact_loader"])
def test_builtin_loaders_follow_the_contract(machine, capsys):
    assert check.check_file(model_path(machine, "scene.xml")) == []
    assert main(["check", str(model_path(machine, "scene.xml"))]) == 0
    assert "follows the loader contract" in capsys.readouterr().out


def test_contract_is_documented_and_covers_what_the_reduced_model_reads():
    readme = (LOADER_DIR / "README.md").read_text()
    groups = (contract.BODIES, contract.JOINTS, contract.SITES, contract.EQUALITIES, contract.ACTUATORS)
    for items in (*groups, contract.NUMERICS):
        for item in items:
            written = re.sub(r"_(fl|fr|rl|rr)(?=_|$)", "_{fl,fr,rl,rr}", item.name)  # README: wheel_{fl,...}_spin
            assert f"`{item.name}`" in readme or f"`{written}`" in readme, item.name


class Recording:
    """A compiled model or its data whose named accessors (``m.body("boom")``, ``d.site("payload")``, ...) record
    (kind, name) in ``seen``."""

    KINDS = ("body", "joint", "site", "geom", "actuator", "numeric", "equality", "tendon", "key")

    def __init__(self, wrapped, seen: set[tuple[str, str]]) -> None:
        self._wrapped, self._seen = wrapped, seen

    def __getattr__(self, attr: str):
        value = getattr(self._wrapped, attr)
        if attr not in self.KINDS:
            return value

        def named(key):
            if isinstance(key, str):
                self._seen.add((attr, key))
            return value(key)

        return named


def test_every_name_the_reduced_model_reads_is_checked_against_the_contract():
    path = model_path("loader", "scene.xml")
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    seen: set[tuple[str, str]] = set()
    params = loader_params._read(Recording(m, seen), Recording(d, seen), path)
    assert params == loader_params.LoaderParams.from_mjcf(path)  # the recording changed nothing
    checked = {(kind.name.removeprefix("mjOBJ_").lower(), item.name) for kind, items in loader_params.NAMED
               for item in items}  # fmt: skip
    assert {kind for kind, _ in seen} == {"body", "joint", "site", "geom", "actuator", "numeric"}
    assert len(seen) > 30 and seen <= checked, seen - checked


def test_numeric_ranges():
    k_load = next(n for n in contract.NUMERICS if n.name == "k_load")
    assert k_load.accepts(0.0) and k_load.accepts(0.99)
    assert not k_load.accepts(1.0) and not k_load.accepts(-0.1) and not k_load.accepts(float("nan"))
    assert k_load.allowed() == "in [0, 1)"
    rate = next(n for n in contract.NUMERICS if n.name == "steer_rate")
    assert rate.allowed() == "> 0" and not rate.accepts(0.0) and not rate.accepts(float("inf"))


def test_two_missing_sites_are_both_listed(tmp_path, capsys, bad_scene):
    path = bad_scene(tmp_path, ('<site name="boom_pivot" pos="0.5 0 1.4"/>', ""), ('<site name="bucket_lip"', "<site"))
    problems = check.check_file(path)
    assert any("site 'boom_pivot': is missing" in p for p in problems)
    assert any("site 'bucket_lip': is missing" in p for p in problems)
    assert main(["check", str(path)]) == 1
    out, err = capsys.readouterr()
    assert out.count("is missing") == 2
    assert err.strip().count("\n") == 0 and err.startswith("bondbench: error: ") and "problems" in err


def test_every_problem_of_one_file_is_listed_with_its_line(tmp_path, bad_scene):
    path = bad_scene(
        tmp_path,
        ('stiffness="1e4"', 'stiffness="-1e4"'),
        ('range="-0.6981 0.6981" damping="2000"', 'range="0.6981 -0.6981" damping="2000"'),
        ('name="k_load" data="0.3"', 'name="k_load" data="1.5"'),
        ('<numeric name="steer_rate" data="0.35"/>', ""),
        ('<weld name="payload_hold" body1="payload" body2="bucket"/>', ""),
    )
    problems = check.check_file(path)
    loader = tmp_path / "bad_loader.xml"
    axle, artic = line_of(loader, 'name="axle_roll"'), line_of(loader, 'name="artic"')
    expected = (
        f"{loader}:{axle}: joint 'axle_roll': stiffness -10000 must be finite",
        f"{loader}:{artic}: joint 'artic': range [0.6981, -0.6981] is reversed",
        "numeric 'k_load': = 1.5 -, must be in [0, 1)",
        "numeric 'steer_rate': is missing",
        "equality 'payload_hold': is missing",
    )
    for text in expected:
        assert sum(text in p for p in problems) == 1, (text, problems)
    assert len(problems) == len(expected), problems
    assert all("\n" not in p for p in problems)


def test_nan_mass_that_mujoco_reads_as_unset_is_caught(tmp_path, bad_scene):
    path = bad_scene(tmp_path, ('mass="1600"', 'mass="nan"'))
    problems = check.check_file(path)
    line = line_of(tmp_path / "bad_loader.xml", 'mass="nan"')
    assert problems == [
        f"{tmp_path / 'bad_loader.xml'}:{line}: <geom name='rear_rails'>: mass=\"nan\" is not a finite number"
    ]


def test_negative_mass_gives_mujocos_message_and_the_line(tmp_path, bad_scene):
    path = bad_scene(tmp_path, ('mass="1600"', 'mass="-1600"'))
    (problem,) = check.check_file(path)
    line = line_of(tmp_path / "bad_loader.xml", 'mass="-1600"')
    assert "MuJoCo cannot compile it" in problem and "negative" in problem and "'rear_rails'" in problem
    assert problem.endswith(f"(at {tmp_path / 'bad_loader.xml'}:{line})")


def test_malformed_xml_names_the_included_file_and_line(tmp_path, bad_scene):
    path = bad_scene(tmp_path, ("<tendon>", "<tendon"))
    (problem,) = check.check_file(path)
    assert problem.startswith(f"{path}: XML Error")
    assert re.search(rf"{re.escape(str(tmp_path / 'bad_loader.xml'))}:\d+: not well-formed", problem)


def test_linkage_problems(tmp_path, bad_scene):
    path = bad_scene(
        tmp_path,
        ('<site name="crank_tilt_pin" pos="0.32683 0 0.56186"/>', '<site name="crank_tilt_pin" pos="0.36 0 0.56186"/>'),
        ('range="-0.134 1.109"', 'range="-0.134 2.5"'),
        ('<joint name="bell_crank" class="pin"/>', '<joint name="bell_crank" class="pin" type="slide"/>'),
    )
    text = "\n".join(check.check_file(path))
    assert re.search(r"equality 'tilt_rod_crank': sites tilt_cyl_rod and crank_tilt_pin are 0\.033\d* m apart", text)
    assert "joint 'lift_cyl': the linkage cannot assemble at extension" in text
    assert "joint 'bell_crank': must be a hinge joint, not slide" in text
    assert len(text.splitlines()) == 3


def test_wrong_parent_and_target(tmp_path, bad_scene):
    path = bad_scene(
        tmp_path,
        ('<site name="wheel_fl" pos="1.65 1.1 0"/>', ""),
        ('<site name="axle_pivot" pos="0 0 0"/>', '<site name="axle_pivot" pos="0 0 0"/><site name="wheel_fl"/>'),
        ('joint="lift_cyl" kp="2e8"', 'joint="tilt_cyl" kp="2e8"'),
    )
    text = "\n".join(check.check_file(path))
    assert "site 'wheel_fl': must belong to body 'front_frame', not 'rear_frame'" in text
    assert "actuator 'lift': must drive 'lift_cyl', not 'tilt_cyl'" in text


def test_missing_and_unreadable_files_raise(tmp_path, capsys):
    with pytest.raises(ModelFileError, match="no such MJCF file"):
        check.check_file(tmp_path / "none.xml")
    assert main(["check", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bondbench: error: ") and err.count("\n") == 1


PHYSICS = {  # name -> (edit of loader.xml or scene.xml, words the problem must name)
    "timestep": (("loader.xml", 'timestep="0.0025"', 'timestep="-0.0025"'), ["timestep -0.0025 s"]),
    "gravity_up": (("loader.xml", 'gravity="0 0 -9.81"', 'gravity="0 0 9.81"'), ["gravity", "must point down"]),
    "ctrlrange": (
        ("loader.xml", 'ctrlrange="-0.6981 0.6981"', 'ctrlrange="0.6981 -0.6981"'),
        ["actuator 'steer'", "reversed"],
    ),
    "negative_kp": (("loader.xml", 'kp="6e6"', 'kp="-6e6"'), ["actuator 'steer'", "gain -6e+06"]),
    "floor_down": (
        ("scene.xml", '<geom name="floor" size="0 0 0.05"', '<geom name="floor" pos="0 0 -100" size="0 0 0.05"'),
        ["geom 'tyre_", "from the floor"],
    ),
    "short_key": (("scene.xml", '0.96674 0 -0.25577 0"', '0.96674"'), ["key 'home'", "pad it silently"]),
}


@pytest.mark.parametrize("case", list(PHYSICS))
def test_physical_nonsense_that_compiles_is_a_problem(case, tmp_path):
    (file, old, new), words = PHYSICS[case]
    for name in ("loader.xml", "scene.xml"):
        text = (LOADER_DIR / name).read_text()
        if name == file:
            assert old in text, old
            text = text.replace(old, new, 1)
        (tmp_path / name).write_text(text)
    problems = check.check_file(tmp_path / "scene.xml")
    assert problems, case
    assert any(all(w in p for w in words) for p in problems), problems


def test_a_tyre_too_small_or_too_stiff_for_the_machine_is_a_problem(tmp_path, bad_scene):
    path = bad_scene(tmp_path, ('<geom name="tyre_fl" class="tyre"', '<geom name="tyre_fl" class="tyre" size="1e-6"'))
    problems = "\n".join(check.check_file(path))
    assert "geom 'tyre_fl': radius 1e-06 m" in problems and "from the floor" in problems
