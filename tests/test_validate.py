"""`bondbench validate` end to end on a small scenario file: exit codes, the report and the worst miss."""

import re

from bondbench.compare.cli import main

SCENARIO = """
[[scenario]]
name = "tiny_{name}"
machine = "truck"
duration = 1.2
speed_kmh = 60.0
control = "paper"
[scenario.tolerances]
base_heave = {tol}
susp_defl_rl = 0.01
"""


def write(tmp_path, name: str, tol: float):
    path = tmp_path / f"{name}.toml"
    path.write_text(SCENARIO.format(name=name, tol=tol))
    return path


def test_within_tolerance_exits_0_and_writes_the_report(tmp_path, capsys):
    report = tmp_path / "ok"
    assert main(["validate", "--scenario", str(write(tmp_path, "ok", 0.01)), "--report", str(report)]) == 0
    text = (report / "report.md").read_text()
    assert "| tiny_ok | base_heave |" in text and "**NO**" not in text
    assert (report / "logs" / "tiny_ok.mcap").stat().st_size > 0
    assert not (report / "plots" / "tiny_ok.png").exists() and "Overlay not drawn (`validate --overlays`" in text
    assert "truck_eigenvalues" in text  # the analytical check runs with any truck scenario
    assert (report / "plots" / "truck_peaks_vs_speed.png").stat().st_size > 0  # paper figures: always drawn


def test_overlays_on_request_drawn_by_the_plot_workers(tmp_path, capsys):
    report = tmp_path / "drawn"
    argv = ["validate", "--scenario", str(write(tmp_path, "ok", 0.01)), "--report", str(report), "--overlays"]
    assert main(argv) == 0
    assert (report / "plots" / "tiny_ok.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "![tiny_ok](plots/tiny_ok.png)" in (report / "report.md").read_text()
    assert not list(report.glob("**/*.part"))  # every file whole, moved into place


def test_out_of_tolerance_exits_1_naming_signal_time_and_size(tmp_path, capsys):
    report = tmp_path / "bad"
    assert main(["validate", "--scenario", str(write(tmp_path, "bad", 1e-9)), "--report", str(report)]) == 1
    err = capsys.readouterr().err
    match = re.search(r"FAIL tiny_bad base_heave: NRMSE (\S+)% > 1e-07%, worst miss (\S+) at t = (\S+) s", err)
    assert match, err
    assert float(match.group(2)) > 0 and 0 < float(match.group(3)) <= 1.2
    assert "susp_defl_rl" not in err  # the other signal passed
    assert "| tiny_bad | base_heave |" in (report / "report.md").read_text()


def test_jobs_run_scenarios_at_once_with_the_same_results(tmp_path, capsys):
    files = [str(write(tmp_path, name, 0.01)) for name in ("one", "two")]
    texts = {}
    for jobs in ("1", "2"):
        report = tmp_path / f"jobs{jobs}"
        argv = ["validate", "--scenario", files[0], "--scenario", files[1], "--report", str(report), "--jobs", jobs]
        assert main(argv) == 0
        text = (report / "report.md").read_text()
        texts[jobs] = text[text.index("## Every check") :]  # every NRMSE, worst miss and time: no timing in it
        assert (report / "logs" / "tiny_two.mcap").stat().st_size > 0
    assert texts["1"] == texts["2"] and "| tiny_two | base_heave |" in texts["2"]
    assert "2 scenarios ran at once (`--jobs 2`)" in (tmp_path / "jobs2" / "report.md").read_text()
