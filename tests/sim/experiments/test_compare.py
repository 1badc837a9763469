"""``testbed compare``: the paper's findings on its third experiment (Fig. 8), the table, CSV
and chart it writes, and the scenarios it refuses."""

from __future__ import annotations

import contextlib
import csv
import doctest
import io
import struct
from pathlib import Path

import pytest

import sim.experiments.compare
from sim.cli import main
from sim.cli.compare import CSV_NAME, PNG_NAME
from sim.core.scenario import load_scenario
from sim.experiments.compare import CSV_COLUMNS, PAPER_METHODS, compare, paper_findings
from tests import ROOT

PAPER_SCENARIO = ROOT / "scenarios" / "paper" / "comparison.toml"
DOC = ROOT / "docs" / "comparison.md"

#: The target at which shortest-distance's tree is not smaller (docs/comparison.md says why).
EQUAL_TREES_TARGET = 5

# Two disks on the line from the start to the first target; the second target is walled in.
SMALL = """\
name = "small"
[robot]
start = [0, 0]
radius = 0.15
[goal]
position = [5, 0]
[[obstacles]]
center = [1.5, 0.1]
radius = 0.4
[[obstacles]]
center = [3.2, -0.2]
radius = 0.4
"""
COMPARE = '[compare]\ntargets = [[5, 0], [4, 1.5]]\nmethods = ["tangent-graph", "exact"]\n'


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def _read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with open(path, newline="") as handle:
        reader = csv.DictReader(handle)
        return list(reader.fieldnames or ()), list(reader)


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    """``testbed compare`` on the committed third experiment: (exit code, stdout, folder)."""
    out = tmp_path_factory.mktemp("paper") / "new" / "folder"
    code, stdout, _ = _run(["compare", str(PAPER_SCENARIO), "--out", str(out)])
    return code, stdout, out


@pytest.fixture(scope="module")
def paper_rows(paper):
    """The paper comparison's CSV rows, by (target, method)."""
    _, rows = _read_csv(paper[2] / CSV_NAME)
    return {(int(row["target"]), row["method"]): row for row in rows}


@pytest.fixture
def small(tmp_path, monkeypatch):
    """A scenario ``small.toml`` with a [compare] table, in the current folder."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "small.toml").write_text(SMALL + COMPARE)
    return tmp_path / "small.toml"


# --- the paper's findings -----------------------------------------------------------------


def test_the_paper_scenario_compares_its_methods_at_six_targets_at_80_cm_per_s():
    scenario = load_scenario(PAPER_SCENARIO)
    assert scenario.robot.speed == 0.8
    assert len(scenario.compare.targets) == 6
    assert scenario.compare.methods == ("tangent-graph", "shortest-distance", "exact")


def test_every_robot_arrives_without_touching_anything(paper, paper_rows):
    assert paper[0] == 0
    assert len(paper_rows) == 18
    for key, row in paper_rows.items():
        assert (row["status"], row["contacts"]) == ("arrived", "0"), key


@pytest.mark.parametrize("target", range(1, 7))
def test_tangent_graph_is_no_longer_and_arrives_no_later(paper_rows, target):
    graph, modified = (paper_rows[target, method] for method in PAPER_METHODS)
    assert float(graph["path_length_m"]) <= float(modified["path_length_m"])
    assert float(graph["arrival_time_s"]) <= float(modified["arrival_time_s"])


@pytest.mark.parametrize("target", sorted(set(range(1, 7)) - {EQUAL_TREES_TARGET}))
def test_shortest_distance_searches_a_smaller_tree(paper_rows, target):
    graph, modified = (paper_rows[target, method] for method in PAPER_METHODS)
    assert int(modified["tree_paths"]) < int(graph["tree_paths"])
    assert int(modified["tree_nodes"]) < int(graph["tree_nodes"])


def test_at_the_documented_target_both_trees_are_the_same_size(paper_rows):
    graph, modified = (paper_rows[EQUAL_TREES_TARGET, method] for method in PAPER_METHODS)
    sizes = [(int(r["tree_paths"]), int(r["tree_nodes"])) for r in (graph, modified)]
    assert sizes == [(3, 6), (3, 6)]


def test_exact_is_never_longer_than_either_paper_method(paper_rows):
    for target in range(1, 7):
        lengths = {
            m: float(paper_rows[target, m]["path_length_m"]) for m in ("exact", *PAPER_METHODS)
        }
        assert lengths["exact"] <= min(lengths[m] for m in PAPER_METHODS) + 1e-9, target


def test_the_findings_table_in_the_docs_is_the_one_printed(paper):
    stdout = paper[1]
    findings = stdout[stdout.index("| Target | TG path") :]
    assert findings in DOC.read_text(encoding="utf-8")
    assert f"| T{EQUAL_TREES_TARGET} | yes | yes | **no** | **no** |" in findings
    assert findings.count("| yes | yes | yes | yes |") == 5


# --- what it writes -----------------------------------------------------------------------


def test_the_csv_has_one_row_per_target_and_method_with_the_columns(paper):
    header, rows = _read_csv(paper[2] / CSV_NAME)
    assert header == list(CSV_COLUMNS)
    targets = load_scenario(PAPER_SCENARIO).compare.targets
    methods = ("tangent-graph", "shortest-distance", "exact")
    assert [(int(r["target"]), r["method"]) for r in rows] == [
        (t, m) for t in range(1, len(targets) + 1) for m in methods
    ]
    for row in rows:
        assert (float(row["x_m"]), float(row["y_m"])) == targets[int(row["target"]) - 1]
        for column in ("path_length_m", "arrival_time_s", "ideal_time_s", "plan_time_s"):
            assert float(row[column]) > 0, column
        assert int(row["tree_paths"]) >= 1 and int(row["tree_nodes"]) >= 2
        # The controller follows its speed profile to within a few physics steps.
        assert abs(float(row["arrival_time_s"]) - float(row["ideal_time_s"])) < 0.05


def test_the_png_is_a_chart_of_readable_size(paper):
    data = (paper[2] / PNG_NAME).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    assert width > height >= 800
    assert sorted(p.name for p in paper[2].iterdir()) == [CSV_NAME, PNG_NAME]


def test_stdout_is_the_markdown_table_then_the_findings(paper):
    lines = paper[1].splitlines()
    assert lines[0].startswith("| Target | x [m] | y [m] | Method | Path [m] | Arrival [s]")
    assert lines[1] == "|" + " --- |" * 11
    assert all(line.startswith("| T") and line.endswith(" arrived |") for line in lines[2:20])
    assert lines[20] == ""
    assert len(lines) == 21 + 2 + 6


def test_no_sim_plans_only_and_methods_overrides_the_scenario(small):
    argv = ["compare", "small.toml", "--out", "out", "--no-sim"]
    code, stdout, _ = _run([*argv, "--methods", "shortest-distance", "exact"])
    assert code == 0
    _, rows = _read_csv(small.parent / "out" / CSV_NAME)
    assert [(r["target"], r["method"]) for r in rows] == [
        ("1", "shortest-distance"), ("1", "exact"), ("2", "shortest-distance"), ("2", "exact")
    ]  # fmt: skip
    for row in rows:
        assert row["status"] == "planned"
        assert row["arrival_time_s"] == row["ideal_time_s"] == row["contacts"] == ""
    # Without both of the paper's methods there are no findings to print.
    assert "TG path" not in stdout and stdout.count("\n") == 2 + 4


def test_everything_but_the_planning_time_is_the_same_twice(small):
    scenario = load_scenario(small)
    first, second = (compare(scenario, simulate=False, repeats=1) for _ in range(2))
    timing = CSV_COLUMNS.index("plan_time_s")

    def without_timing(comparison):
        return [r.csv_values()[:timing] + r.csv_values()[timing + 1 :] for r in comparison.rows]

    assert without_timing(first) == without_timing(second)


def test_paper_findings_need_both_paper_methods(small):
    comparison = compare(load_scenario(small), simulate=False, repeats=1)
    with pytest.raises(ValueError, match="'shortest-distance'"):
        paper_findings(comparison)


# --- refusals -------------------------------------------------------------------------------


def test_a_scenario_without_a_compare_table_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "plain.toml").write_text(SMALL)
    code, stdout, stderr = _run(["compare", "plain.toml", "--out", "out"])
    assert code == 2 and stdout == ""
    assert stderr == (
        "testbed: plain.toml: compare: missing table: add [compare] with "
        "targets = [[x, y], ...] to compare methods\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain.toml"]


def test_an_out_that_is_a_file_is_refused_before_any_work(small):
    (small.parent / "taken").write_text("")
    code, _, stderr = _run(["compare", "small.toml", "--out", "taken"])
    assert code == 2
    assert stderr.count("\n") == 1 and "taken exists and is not a folder" in stderr


def test_a_target_no_path_reaches_exits_3_after_writing_the_files(small):
    ring = "".join(
        f"[[obstacles]]\ncenter = [{4 + dx}, {1.5 + dy}]\nradius = 0.3\n"
        for dx, dy in ((0.6, 0), (-0.6, 0), (0, 0.6), (0, -0.6), (0.42, 0.42), (-0.42, 0.42),
                       (0.42, -0.42), (-0.42, -0.42))
    )  # fmt: skip
    small.write_text(SMALL + ring + COMPARE)
    code, _, stderr = _run(["compare", "small.toml", "--out", "out", "--no-sim"])
    assert code == 3
    assert stderr.splitlines()[-1] == (
        "testbed: small.toml: T2 tangent-graph no_path, T2 exact no_path"
    )
    _, rows = _read_csv(small.parent / "out" / CSV_NAME)
    assert [r["status"] for r in rows] == ["planned", "planned", "no_path", "no_path"]
    assert rows[2]["path_length_m"] == ""
    assert (small.parent / "out" / PNG_NAME).is_file()


def test_the_docstring_examples_hold():
    result = doctest.testmod(sim.experiments.compare)
    assert result.attempted >= 3 and result.failed == 0
