"""``testbed regress``: verdicts against a baseline, the baseline file, JUnit XML and the
committed baseline of the bundled scenarios."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import pytest

from sim.cli import main
from sim.core.runner import Contact, RunResult
from sim.experiments import regress
from tests import ROOT


def _world(
    speed: float = 0.8,
    max_time: float = 20.0,
    radius: str = "",
    clearance: float = 0.03,
    compare: str = "",
) -> str:
    """A 2.5 m run past one disk that the direct line would clip."""
    return f"""\
[robot]
start = [0, 0]
heading = 0.0
speed = {speed}
{radius}
[goal]
position = [2.5, 0]
[planner]
method = "tangent-graph"
clearance = {clearance}
[[obstacles]]
center = [1.25, 0.05]
radius = 0.3
[sim]
max_time = {max_time}
{compare}
"""


@pytest.fixture
def worlds(tmp_path, monkeypatch):
    """A folder ``worlds/`` with ``tiny.toml`` and its baseline ``worlds/baselines.json``,
    the current folder being its parent."""
    monkeypatch.chdir(tmp_path)
    folder = tmp_path / "worlds"
    folder.mkdir()
    (folder / "tiny.toml").write_text(_world())
    assert _regress("--update") == 0
    return folder


def _regress(*args: str) -> int:
    return main(["regress", "worlds", "--baseline", "worlds/baselines.json", *args])


def _row(printed: str, key: str, method: str = "tangent-graph") -> str:
    (line,) = [row for row in printed.splitlines() if row.split()[:2] == [key, method]]
    return line


# --- the check through the command line --------------------------------------------------


def test_a_clean_run_passes(worlds, capsys):
    capsys.readouterr()
    assert _regress() == 0
    printed = capsys.readouterr().out
    assert printed.splitlines()[0].split() == [
        "scenario", "method", "baseline", "[s]", "new", "[s]", "change", "verdict"
    ]  # fmt: skip
    row = _row(printed, "tiny.toml").split()
    assert row[2] == row[3] and row[4:] == ["+0.00%", "ok"]
    assert printed.splitlines()[-1] == "OK: 1 run, no regression (rel-tol 2.0%)"


def test_a_slower_robot_fails_naming_the_change(worlds, capsys):
    (worlds / "tiny.toml").write_text(_world(speed=0.5))
    capsys.readouterr()
    assert _regress() == 1
    printed = capsys.readouterr().out
    row = _row(printed, "tiny.toml")
    assert "FAIL slower by" in row and "(tolerance 2.0%)" in row
    change = float(row.split()[4].rstrip("%"))
    assert change > 2.0
    assert "1 slower" in printed.splitlines()[-1]
    # A tolerance above the change lets the same run pass.
    assert _regress("--rel-tol", f"{change / 100 + 0.01:.4f}") == 0


def test_a_faster_robot_is_an_improvement_not_a_failure(worlds, capsys):
    (worlds / "tiny.toml").write_text(_world(speed=1.2))
    capsys.readouterr()
    assert _regress("--rel-tol", "0.01") == 0
    printed = capsys.readouterr().out
    row = _row(printed, "tiny.toml")
    assert "faster by" in row and "FAIL" not in row
    assert float(row.split()[4].rstrip("%")) < -1.0
    assert printed.splitlines()[-1].endswith("1 improved")


def test_an_injected_contact_fails_naming_the_obstacle(worlds, capsys):
    # A footprint that understates the robot: the path grazes the disk and the body hits it.
    (worlds / "tiny.toml").write_text(_world(radius="radius = 0.01", clearance=0.0))
    capsys.readouterr()
    assert _regress() == 1
    printed = capsys.readouterr().out
    row = _row(printed, "tiny.toml")
    assert "collided" in row
    assert "FAIL new contact: 1 (baseline 0), first with obstacle 0 at" in row
    assert "1 new contact" in printed.splitlines()[-1]


def test_a_run_that_no_longer_arrives_fails(worlds, capsys):
    (worlds / "tiny.toml").write_text(_world(max_time=1.0))
    capsys.readouterr()
    assert _regress() == 1
    printed = capsys.readouterr().out
    row = _row(printed, "tiny.toml")
    assert row.split()[3] == "timeout"
    assert row.endswith("FAIL no longer arrives: timeout")
    assert "1 not arriving" in printed.splitlines()[-1]


def test_a_scenario_missing_from_the_baseline_fails(worlds, capsys):
    (worlds / "more").mkdir()
    (worlds / "more" / "other.toml").write_text(_world())
    capsys.readouterr()
    assert _regress() == 1
    printed = capsys.readouterr().out
    assert _row(printed, "more/other.toml").endswith(
        "FAIL not in the baseline (record it with --update)"
    )
    assert _row(printed, "tiny.toml").endswith("ok")
    assert printed.splitlines()[-1].startswith("FAIL: 1 of 2 runs regressed: 1 not in baseline")


def test_update_then_regress_passes(worlds, capsys):
    (worlds / "tiny.toml").write_text(_world(speed=0.5))
    assert _regress("--update") == 0
    printed = capsys.readouterr().out
    assert "FAIL" not in printed
    assert "recorded 1 run (1 differs from the old baseline)" in printed
    assert _regress() == 0


# --- the baseline file -----------------------------------------------------------------------


def test_the_baseline_is_sorted_stable_and_records_the_versions(worlds):
    path = worlds / "baselines.json"
    text = path.read_text()
    document = json.loads(text)
    assert text == json.dumps(document, indent=2, sort_keys=True) + "\n"
    assert document["made_with"] == regress.versions()
    assert set(document["made_with"]) == {"numpy", "pybullet", "python"}
    entry = document["runs"]["tiny.toml"]["tangent-graph"]
    assert entry["status"] == "arrived" and entry["contacts"] == 0
    assert entry["arrival_time"] > 2.5 / 0.8
    assert _regress("--update") == 0
    assert path.read_text() == text


def test_other_versions_give_a_warning_not_a_failure(worlds, capsys):
    path = worlds / "baselines.json"
    document = json.loads(path.read_text())
    document["made_with"]["numpy"] = "0.1"
    path.write_text(json.dumps(document))
    capsys.readouterr()
    assert _regress() == 0
    (warning,) = capsys.readouterr().err.splitlines()
    assert warning.startswith("testbed: warning: worlds/baselines.json was made with other")
    assert f"numpy 0.1 -> {regress.versions()['numpy']}" in warning


def test_a_compare_table_runs_each_of_its_methods(worlds, capsys):
    compare = '[compare]\ntargets = [[2.5, 0.4]]\nmethods = ["exact", "shortest-distance"]'
    (worlds / "tiny.toml").write_text(_world(compare=compare))
    assert _regress("--update") == 0
    document = json.loads((worlds / "baselines.json").read_text())
    assert sorted(document["runs"]["tiny.toml"]) == ["exact", "shortest-distance"]
    printed = capsys.readouterr().out
    assert _row(printed, "tiny.toml", "exact") and _row(printed, "tiny.toml", "shortest-distance")


def test_update_of_some_files_keeps_the_others_and_drops_deleted_ones(worlds, capsys):
    (worlds / "other.toml").write_text(_world(speed=0.6))
    (worlds / "gone.toml").write_text(_world())
    assert _regress("--update") == 0
    (worlds / "gone.toml").unlink()
    capsys.readouterr()
    assert _regress() == 0
    assert "has entries that no run checks: gone.toml tangent-graph" in capsys.readouterr().err
    args = ["regress", "worlds/tiny.toml", "--baseline", "worlds/baselines.json", "--update"]
    assert main(args) == 0
    runs = json.loads((worlds / "baselines.json").read_text())["runs"]
    assert sorted(runs) == ["other.toml", "tiny.toml"]


# --- JUnit XML -------------------------------------------------------------------------------


def test_junit_counts_the_runs_and_names_each_failure(worlds, capsys):
    (worlds / "other.toml").write_text(_world())
    assert _regress("--update") == 0
    (worlds / "other.toml").write_text(_world(speed=0.5))
    assert _regress("--junit", "report.xml") == 1
    suites = ET.parse("report.xml").getroot()
    (suite,) = suites.findall("testsuite")
    assert (suites.get("tests"), suites.get("failures")) == ("2", "1")
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("2", "1", "0")
    cases = {(case.get("classname"), case.get("name")): case for case in suite.iter("testcase")}
    assert set(cases) == {("other.toml", "tangent-graph"), ("tiny.toml", "tangent-graph")}
    (failure,) = cases[("other.toml", "tangent-graph")].findall("failure")
    assert failure.get("type") == "slower"
    assert failure.get("message").startswith("slower by")
    assert cases[("tiny.toml", "tangent-graph")].find("failure") is None
    versions = {p.get("name"): p.get("value") for p in suite.iter("property")}
    assert versions == regress.versions()


# --- bad input -------------------------------------------------------------------------------


def _one_line_error(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    return lines[0]


def test_a_malformed_baseline_is_refused_naming_the_entry(worlds, capsys):
    path = worlds / "baselines.json"
    document = json.loads(path.read_text())
    document["runs"]["tiny.toml"]["tangent-graph"]["contacts"] = -1
    path.write_text(json.dumps(document))
    before = path.read_text()
    capsys.readouterr()
    assert _regress("--update") == 2
    assert _one_line_error(capsys) == (
        "testbed: worlds/baselines.json: runs['tiny.toml']['tangent-graph'].contacts: "
        "must be an integer >= 0, got -1"
    )
    assert path.read_text() == before
    path.write_text("{")
    assert _regress() == 2
    assert "worlds/baselines.json: line 1, column 2: invalid JSON" in _one_line_error(capsys)


def test_a_missing_baseline_says_how_to_make_one(worlds, capsys):
    capsys.readouterr()
    assert main(["regress", "worlds", "--baseline", "worlds/none.json"]) == 2
    assert _one_line_error(capsys) == (
        "testbed: worlds/none.json: file not found (record one with 'testbed regress --update')"
    )


def test_a_bad_scenario_stops_everything_before_a_run(worlds, capsys):
    before = (worlds / "baselines.json").read_text()
    (worlds / "broken.toml").write_text(_world().replace("radius = 0.3", "radius = -0.3"))
    capsys.readouterr()
    assert _regress("--update", "--junit", "report.xml") == 2
    assert "not allowed with argument" in _one_line_error(capsys)
    assert _regress("--update") == 2
    assert _one_line_error(capsys) == (
        "testbed: worlds/broken.toml: obstacles[0].radius: must be > 0, got -0.3"
    )
    assert (worlds / "baselines.json").read_text() == before
    assert _regress("--rel-tol", "-1") == 2
    assert "must be finite and >= 0" in _one_line_error(capsys)
    assert main(["regress", "nowhere"]) == 2
    assert _one_line_error(capsys) == "testbed: nowhere: no such file or folder"


# --- verdicts from the library ---------------------------------------------------------------


def _result(status: str, arrival_time: float | None = None, contacts: int = 0) -> RunResult:
    touched = tuple(Contact(1.0, index, (0.0, 0.0, 0.0)) for index in range(contacts))
    return RunResult(
        scenario="s", method="exact", status=status, arrival_time=arrival_time,
        ideal_time=None, planned_length=None, driven_length=0.0, contacts=touched,
        min_clearance=None, max_cross_track_error=None, rms_cross_track_error=None,
        steps=0, wall_time=0.0, realtime_factor=None,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("recorded", "result", "verdict"),
    [
        (regress.Outcome("arrived", 10.0, 0), _result("arrived", 10.19), "ok"),
        (regress.Outcome("arrived", 10.0, 0), _result("arrived", 10.21), "slower"),
        (regress.Outcome("arrived", 10.0, 0), _result("arrived", 9.7), "improved"),
        (regress.Outcome("arrived", 0.0, 0), _result("arrived", 0.1), "slower"),
        (regress.Outcome("collided", None, 1), _result("collided", None, 1), "ok"),
        (regress.Outcome("collided", None, 1), _result("collided", None, 2), "new contact"),
        (regress.Outcome("collided", None, 1), _result("arrived", 12.0), "improved"),
        (regress.Outcome("no_path", None, 0), _result("timeout"), "changed"),
        (regress.Outcome("timeout", None, 0), _result("no_path"), "changed"),
        # A robot that started at its goal and still does: no change, not infinitely slower.
        # (Two zeros that are equal but not one object, as a file and a run give them.)
        (regress.Outcome("arrived", 0.0, 0), _result("arrived", float("0")), "ok"),
        # A status read from a baseline file is an equal string, not the same object.
        (regress.Outcome("".join(["no_", "path"]), None, 0), _result("no_path"), "ok"),
        (regress.Outcome("arrived", 10.0, 0), _result("no_path"), "not arriving"),
        (None, _result("arrived", 10.0), "not in baseline"),
    ],
)
def test_verdicts_at_the_edges(recorded, result, verdict):
    case = regress.Case("s.toml", "exact", scenario=None)
    baseline = regress.Baseline({} if recorded is None else {("s.toml", "exact"): recorded})
    (row,) = regress.compare_with_baseline([case], [result], baseline, rel_tol=0.02)
    assert row.verdict == verdict
    assert row.failed == (verdict in regress.FAILING_VERDICTS)
    assert (row.cause == "") == (verdict == "ok")


# --- the committed baseline ------------------------------------------------------------------


def test_the_committed_baseline_covers_every_bundled_run():
    path = ROOT / "scenarios" / "baselines.json"
    baseline = regress.read_baseline(path)
    cases = regress.cases_for([ROOT / "scenarios"], path.parent)
    assert sorted((case.key, case.method) for case in cases) == sorted(baseline.outcomes)
    assert all(outcome.arrived and outcome.contacts == 0 for outcome in baseline.outcomes.values())
    assert path.read_text() == regress.baseline_json(baseline)


def _compared_row(baseline_time: float, new_time: float, rel_tol: float) -> regress.Row:
    case = regress.Case("s.toml", "exact", scenario=None)
    baseline = regress.Baseline({("s.toml", "exact"): regress.Outcome("arrived", baseline_time, 0)})
    (row,) = regress.compare_with_baseline(
        [case], [_result("arrived", new_time)], baseline, rel_tol=rel_tol
    )
    return row


@pytest.mark.parametrize(
    ("baseline_time", "new_time", "change", "verdict", "cause"),
    [
        # Times whose ratio is exact in binary, so that the change is exact too.
        (8.0, 10.0, 0.25, "slower", "slower by 25.0% (tolerance 2.0%)"),
        (8.0, 6.0, -0.25, "improved", "faster by 25.0%"),
        (4.0, 4.125, 0.03125, "slower", "slower by 3.1% (tolerance 2.0%)"),
        (16.0, 16.0, 0.0, "ok", ""),
        # A baseline under a second is still a ratio, not the started-at-the-goal case.
        (0.5, 0.625, 0.25, "slower", "slower by 25.0% (tolerance 2.0%)"),
    ],
)
def test_the_change_is_new_over_baseline_minus_one(baseline_time, new_time, change, verdict, cause):
    row = _compared_row(baseline_time, new_time, rel_tol=0.02)
    assert row.change == change  # exact: n/b - 1 of binary-exact times, not 1 - b/n
    assert (row.verdict, row.cause) == (verdict, cause)


@pytest.mark.parametrize("sign", [1, -1])
def test_a_change_exactly_at_the_tolerance_is_ok_and_one_ulp_more_is_not(sign):
    new_time = 8.0 * (1 + sign * 0.03125)  # a change of exactly ±3.125 %
    assert _compared_row(8.0, new_time, rel_tol=0.03125).verdict == "ok"
    beyond = _compared_row(8.0, new_time, rel_tol=math.nextafter(0.03125, 0.0)).verdict
    assert beyond == ("slower" if sign > 0 else "improved")


def test_a_new_contact_names_the_first_of_the_contacts():
    case = regress.Case("s.toml", "exact", scenario=None)
    baseline = regress.Baseline({("s.toml", "exact"): regress.Outcome("collided", None, 1)})
    result = _result("collided", None, contacts=3)  # obstacles 0, 1 and 2, in that order
    (row,) = regress.compare_with_baseline([case], [result], baseline, rel_tol=0.02)
    assert row.verdict == "new contact"
    assert row.cause == "new contact: 3 (baseline 1), first with obstacle 0 at 1.000 s"
