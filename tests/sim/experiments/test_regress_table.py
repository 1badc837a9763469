"""The regression check's table, summary line and JUnit counts for hand-made results, and
which baseline entries an update keeps, replaces or drops."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from types import SimpleNamespace

import pytest

from sim.experiments.regress import (
    Baseline,
    Case,
    Outcome,
    Verdict,
    compare_with_baseline,
    junit_xml,
    stale_keys,
    summary,
    table,
    updated_baseline,
)

CONTACT = SimpleNamespace(obstacle=3, time=1.25)


def _result(status="arrived", time=10.0, contacts=0, wall=0.5):
    return SimpleNamespace(status=status, arrival_time=time, contacts=[CONTACT] * contacts,
                           wall_time=wall)  # fmt: skip


def _case(key, method="exact"):
    return Case(key, method, scenario=None)


BASELINE = Baseline({
    ("a.toml", "exact"): Outcome("arrived", 10.0, 0),
    ("a.toml", "tangent-graph"): Outcome("arrived", 12.0, 1),
    ("b.toml", "exact"): Outcome("collided", None, 2),
    ("c.toml", "exact"): Outcome("timeout", None, 0),
    ("d.toml", "exact"): Outcome("arrived", 8.0, 0),
})  # fmt: skip


@pytest.fixture
def rows():
    cases = [_case("a.toml"), _case("a.toml", "tangent-graph"), _case("b.toml"),
             _case("c.toml"), _case("d.toml"), _case("e.toml")]  # fmt: skip
    results = [
        _result(time=10.5, wall=1.0),  # 5 % slower
        _result(time=11.0, contacts=1, wall=2.0),  # faster by 1/12
        _result("arrived", 30.0, contacts=1, wall=0.25),  # arrives now
        _result("no_path", None, wall=0.125),  # another non-arriving status
        _result("timeout", None, contacts=1, wall=0.0625),  # new contact first
        _result(time=3.0),  # not in the baseline
    ]  # fmt: skip
    return compare_with_baseline(cases, results, BASELINE, 0.02)


def test_each_run_gets_its_verdict_change_and_recorded_outcome(rows):
    got = [(r.key, r.method, r.verdict, r.change) for r in rows]
    assert got == [
        ("a.toml", "exact", Verdict.SLOWER, pytest.approx(0.05)),
        ("a.toml", "tangent-graph", Verdict.IMPROVED, pytest.approx(11 / 12 - 1)),
        ("b.toml", "exact", Verdict.IMPROVED, None),
        ("c.toml", "exact", Verdict.CHANGED, None),
        ("d.toml", "exact", Verdict.NEW_CONTACT, None),
        ("e.toml", "exact", Verdict.NOT_IN_BASELINE, None),
    ]
    assert [r.failed for r in rows] == [True, False, False, False, True, True]
    assert rows[0].baseline == Outcome("arrived", 10.0, 0) and rows[5].baseline is None
    assert rows[4].outcome == Outcome("timeout", None, 1)
    assert [r.wall_time for r in rows] == [1.0, 2.0, 0.25, 0.125, 0.0625, 0.5]


def test_the_table_shows_arrival_times_or_statuses_and_the_change_in_percent(rows):
    lines = table(rows).splitlines()
    assert lines[0].split() == ["scenario", "method", "baseline", "[s]", "new", "[s]", "change",
                                "verdict"]  # fmt: skip
    cells = [line.split("  ") for line in lines[1:]]
    cells = [[c.strip() for c in row if c.strip()] for row in cells]
    assert cells[0] == ["a.toml", "exact", "10.000", "10.500", "+5.00%",
                        "FAIL slower by 5.0% (tolerance 2.0%)"]  # fmt: skip
    assert cells[1] == ["a.toml", "tangent-graph", "12.000", "11.000", "-8.33%",
                        "faster by 8.3%"]  # fmt: skip
    assert cells[2] == ["b.toml", "exact", "collided", "30.000", "arrives now (baseline collided)"]
    assert cells[3] == ["c.toml", "exact", "timeout", "no_path", "no_path (baseline timeout)"]
    assert cells[4][:4] == ["d.toml", "exact", "8.000", "timeout"]
    assert cells[4][4].startswith("FAIL new contact: 1 (baseline 0), first with obstacle 3")
    assert cells[5] == ["e.toml", "exact", "-", "3.000",
                        "FAIL not in the baseline (record it with --update)"]  # fmt: skip
    unmarked = table(rows, mark_failures=False).splitlines()
    assert "FAIL" not in "".join(unmarked) and unmarked[1].endswith(
        "slower by 5.0% (tolerance 2.0%)"
    )
    # Numbers flush right under their headings.
    end = lines[0].index("baseline [s]") + len("baseline [s]")
    assert lines[1][:end].endswith(" 10.000") and lines[3][:end].endswith(" collided")
    end = lines[0].index("new [s]") + len("new [s]")
    assert lines[1][:end].endswith(" 10.500") and lines[4][:end].endswith(" no_path")


def test_an_ok_run_says_ok():
    rows = compare_with_baseline([_case("a.toml")], [_result(time=10.0)], BASELINE, 0.02)
    assert rows[0].verdict is Verdict.OK and rows[0].change == 0.0
    assert table(rows).splitlines()[1].split()[-2:] == ["+0.00%", "ok"]


def test_the_summary_counts_the_failures_by_cause(rows):
    assert summary(rows, 0.02) == (
        "FAIL: 3 of 6 runs regressed: 1 slower, 1 new contact, 1 not in baseline (rel-tol 2.0%)"
    )
    assert summary(rows[1:4], 0.05) == "OK: 3 runs, no regression (rel-tol 5.0%), 2 improved"
    assert summary(rows[3:4], 0.0) == "OK: 1 run, no regression (rel-tol 0.0%)"
    twice = [rows[0], rows[0], rows[4]]
    assert (
        summary(twice, 0.1)
        == "FAIL: 3 of 3 runs regressed: 2 slower, 1 new contact (rel-tol 10.0%)"
    )


def test_junit_counts_runs_failures_and_times(rows):
    suites = ET.fromstring(junit_xml(rows, {"numpy": "2", "python": "3.11"}))
    total = 1.0 + 2.0 + 0.25 + 0.125 + 0.0625 + 0.5
    assert suites.attrib == {"tests": "6", "failures": "3", "errors": "0", "time": f"{total:.3f}"}
    (suite,) = suites
    assert (
        suite.get("tests") == "6" and suite.get("failures") == "3" and suite.get("skipped") == "0"
    )
    assert [(p.get("name"), p.get("value")) for p in suite.find("properties")] == [
        ("numpy", "2"), ("python", "3.11")
    ]  # fmt: skip
    cases = suite.findall("testcase")
    assert [(c.get("classname"), c.get("name"), c.get("time")) for c in cases] == [
        ("a.toml", "exact", "1.000"), ("a.toml", "tangent-graph", "2.000"),
        ("b.toml", "exact", "0.250"), ("c.toml", "exact", "0.125"), ("d.toml", "exact", "0.062"),
        ("e.toml", "exact", "0.500"),
    ]  # fmt: skip
    failures = [c.find("failure") for c in cases]
    assert [f is not None for f in failures] == [True, False, False, False, True, True]
    assert failures[0].get("type") == "slower"
    assert failures[0].text == (
        "arrival time [s]: baseline 10.000, new 10.500; contacts: baseline 0, new 0"
    )
    assert failures[4].text == (
        "arrival time [s]: baseline 8.000, new timeout; contacts: baseline 0, new 1"
    )
    assert (
        failures[5].text == "arrival time [s]: baseline -, new 3.000; contacts: baseline -, new 0"
    )
    assert ET.fromstring(junit_xml(rows)).find("testsuite/properties") is None


def test_lengths_and_tolerances_that_cannot_be_compared_are_refused():
    with pytest.raises(ValueError, match="results: 0 for 1 cases"):
        compare_with_baseline([_case("a.toml")], [], BASELINE, 0.02)
    for bad in (-0.01, float("inf"), float("nan")):
        with pytest.raises(ValueError, match="rel_tol: must be finite and >= 0"):
            compare_with_baseline([], [], BASELINE, bad)
    assert compare_with_baseline([], [], BASELINE, 0.0) == []


def test_more_results_than_cases_and_an_update_of_unequal_lengths_are_refused(tmp_path):
    with pytest.raises(ValueError, match="results: 2 for 1 cases"):
        compare_with_baseline([_case("a.toml")], [_result(), _result()], BASELINE, 0.02)
    with pytest.raises(ValueError):
        updated_baseline(BASELINE, [_case("a.toml"), _case("d.toml")], [_result()], tmp_path)


def test_hundreds_of_runs_are_compared_one_to_one():
    # Lengths past the few hundred small integers CPython keeps one copy of.
    cases = [_case(f"world_{k}.toml") for k in range(300)]
    rows = compare_with_baseline(cases, [_result(time=float(k)) for k in range(300)], BASELINE, 0)
    assert [(row.key, row.outcome.arrival_time) for row in rows] == [
        (f"world_{k}.toml", float(k)) for k in range(300)
    ]


def test_stale_entries_are_methods_no_longer_run_and_files_gone(tmp_path):
    for name in ("a.toml", "c.toml"):
        (tmp_path / name).write_text("")
    cases = [_case("a.toml"), _case("b.toml")]
    # a.toml no longer runs tangent-graph; c.toml exists but was not run; d.toml is gone.
    assert stale_keys(BASELINE, cases, tmp_path) == [
        ("a.toml", "tangent-graph"), ("d.toml", "exact")
    ]  # fmt: skip


def test_an_update_replaces_the_files_run_keeps_the_others_that_exist(tmp_path):
    for name in ("a.toml", "c.toml"):
        (tmp_path / name).write_text("")
    cases = [_case("a.toml"), _case("e.toml", "tangent-graph")]
    updated = updated_baseline(BASELINE, cases, [_result(time=9.0, contacts=2),
                                                 _result("no_path", None)], tmp_path)  # fmt: skip
    assert updated.outcomes == {
        ("a.toml", "exact"): Outcome("arrived", 9.0, 2),
        ("c.toml", "exact"): Outcome("timeout", None, 0),
        ("e.toml", "tangent-graph"): Outcome("no_path", None, 0),
    }
    assert "numpy" in updated.made_with


def test_an_ok_run_is_not_counted_improved_and_a_wide_change_stands_flush_right():
    cases = [_case("a.toml"), _case("d.toml")]
    rows = compare_with_baseline(cases, [_result(time=10.0), _result(time=16.4)], BASELINE, 1.1)
    assert [r.verdict for r in rows] == [Verdict.OK, Verdict.OK]
    assert summary(rows, 1.1) == "OK: 2 runs, no regression (rel-tol 110.0%)"
    lines = table(rows).splitlines()
    ends = [line.index(cell) + len(cell) for line, cell in
            zip(lines, ("change", "+0.00%", "+105.00%"), strict=True)]  # fmt: skip
    assert ends[0] == ends[1] == ends[2]


def test_junit_is_an_xml_document_with_its_declaration(rows):
    assert junit_xml(rows).startswith(b"<?xml version='1.0' encoding='utf-8'?>\n<testsuites ")
