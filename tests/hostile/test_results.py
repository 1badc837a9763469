"""Hostile results files fed to ``report`` (and ``world generate --from``): every line is read
through one schema and anything else is refused in one line naming the line and the field,
before any output is touched."""

from __future__ import annotations

import csv
import json
import math
import sqlite3

import pytest

from benchmarks._hostile import huge_generator_line
from sim.cli import ExitCode
from tests.hostile.harness import assert_refused, in_process, one_line, snapshot

#: A valid record, as a sweep writes it (its world file is not there: it is not drawn).
RECORD = {
    "id": "w.toml#exact", "world": "w.toml", "method": "exact", "status": "arrived",
    "arrival_time": 3.0, "ideal_time": 3.0, "planned_length": 1.5, "driven_length": 1.5,
    "contacts": [], "min_clearance": 0.1, "steps": 720, "wall_time": 0.5, "plan_time_s": 0.001,
    "warnings": [], "nav_metric": None, "corners": "none", "plan_checked": True,
}  # fmt: skip


def _line(**changes) -> str:
    """`RECORD` with `changes`, as one JSON line (NaN and infinities written as Python does)."""
    return json.dumps({**RECORD, **changes}) + "\n"


def _generator(**params) -> dict:
    return {"kind": "random", "seed": 0, "disks": [2, 3], "radius": [0.1, 0.3],
            "density": 0.1, "index": 0, **params}  # fmt: skip


# (case, the results file, what its one line of refusal says)
REFUSED = [
    ("nan", _line(arrival_time=math.nan), r"line 1: not JSON: NaN is not a number JSON holds"),
    ("infinity", _line(wall_time=math.inf), r"line 1: not JSON: Infinity is not a number"),
    ("minus-infinity", _line(min_clearance=-math.inf), r"not JSON: -Infinity is not a number"),
    ("float-overflow", _line().replace('"wall_time": 0.5', '"wall_time": 1e999'),
     r"line 1: not JSON: 1e999 is beyond the range of a float"),
    ("integer-of-5000-digits", _line().replace('"steps": 720', '"steps": ' + "9" * 5000),
     r"line 1: not JSON \(Exceeds the limit \(4300 digits\)"),
    ("huge-integer", _line(steps=10**100),
     r"line 1: steps: must be at most 1e\+12, got 10{56}\.\.\.$"),
    ("boolean-as-count", _line(steps=True), r"line 1: steps: must be an integer >= 0, got true"),
    ("string-as-number", _line(arrival_time="fast"),
     r'arrival_time: must be null or a number in \[0, 1e\+12\], got "fast"'),
    ("negative-time", _line(arrival_time=-1.0), r"arrival_time: must be null or a number in \[0"),
    ("zero-length-path", _line(planned_length=0.0), r"planned_length: must be null or a number"),
    ("contacts-a-number", _line(contacts=5), r"line 1: contacts: must be a list, got 5"),
    ("contact-time-a-string", _line(contacts=[{"time": "x"}]), r"contacts\[0\]\.time: must be"),
    ("contact-point-of-two", _line(contacts=[{"point": [1, 2]}]),
     r"contacts\[0\]\.point: must be a point \[x, y, z\]"),
    ("contact-obstacle-a-float", _line(contacts=[{"obstacle": 1.5}]),
     r"contacts\[0\]\.obstacle: must be an integer >= -4"),
    ("unknown-status", _line(status="exploded"),
     r"status: must be one of arrived, collided, timeout, no_path, error, got \"exploded\""),
    ("status-a-list", _line(status=["arrived"]), r"status: must be one of .*got \[\"arrived\"\]"),
    ("nav-metric-above-one", _line(nav_metric=2.0),
     r"nav_metric: must be null or a number in \[0, 1\]"),
    ("plan-checked-a-string", _line(plan_checked="yes"), r"plan_checked: must be true or false"),
    ("warning-a-number", _line(warnings=[1]), r"warnings\[0\]: must be a string, got 1"),
    ("error-of-200000-characters", _line(status="error", error="x" * 200_000),
     r"error: must be at most 100000 characters, got 200000"),
    ("corners-unknown", _line(corners="sharp"), r"corners: must be one of none, stop-and-turn"),
    ("deeply-nested", '{"id": "a", "x": ' + "[" * 100_000 + "]" * 100_000 + "}\n",
     r"line 1: not JSON: nested too deeply"),
    ("not-an-object", "[1, 2]\n", r"line 1: not a result: a JSON list, not an object"),
    ("no-id", json.dumps({"world": "w"}) + "\n", r"line 1: not a result: it has no id"),
    ("id-a-number", _line(id=3), r"line 1: id: must be a string, got 3"),
    ("id-empty", _line(id=""), r"line 1: id: must be a non-empty string"),
    ("not-utf-8", b'{"id": "\xff\xfe"}\n', r"line 1: not JSON \("),
    ("second-line-bad", _line() + _line(steps=-1), r"line 2: steps: must be an integer >= 0"),
    ("last-line-without-newline-not-a-record", _line() + "garbage",
     r"line 2: not JSON .*\(the last line, which has no newline\)"),
    ("generator-of-a-million-disks", huge_generator_line(),
     r"--max-disks: line 1: a random world of up to 1e\+06 disks is beyond the limit of 10000"),
    ("generator-kind-unknown", _line(generator=_generator(kind="maze")),
     r"line 1: generator: kind: unknown generator 'maze'"),
    ("generator-kind-a-list", _line(generator=_generator(kind=[])),
     r"generator: kind: unknown generator \[\]"),
    ("generator-index-negative", _line(generator=_generator(index=-1)),
     r"line 1: generator\.index: must be an integer >= 0, got -1"),
    ("generator-index-missing", _line(generator={"kind": "random"}),
     r"generator\.index: must be an integer >= 0, got null"),
    ("generator-disks-strings", _line(generator=_generator(disks=["a", "b"])),
     r"generator: disks: must be two integers >= 0"),
    ("generator-disks-one-number", _line(generator=_generator(disks=[1])),
     r"generator: disks: must be two integers >= 0, got \(1,\)"),
    ("generator-unknown-parameter", _line(generator=_generator(colour="red")),
     r"generator: random generator: .*unexpected keyword argument 'colour'"),
    ("generator-overlap-a-string", _line(generator=_generator(overlap="no")),
     r"generator: overlap: must be true or false, got 'no'"),
    ("generator-a-string", _line(generator="random"), r"generator: must be an object"),
    ("world-absolute", _line(world="/etc/passwd"),
     r"line 1: world: \"/etc/passwd\" is not under the results file's folder .*--worlds-anywhere"),
    ("world-out-of-the-folder", _line(world="../outside.toml"),
     r"world: \"\.\./outside\.toml\" is not under"),
    ("world-holding-a-nul", _line(world="a\u0000b"), r"line 1: world: not a file name"),
    ("world-a-number", _line(world=7), r"line 1: world: must be a string, got 7"),
    ("empty", "", r"r\.jsonl: no results in it"),
    ("blank-lines-only", "\n\n  \n", r"r\.jsonl: no results in it"),
]  # fmt: skip


@pytest.mark.parametrize(("content", "message"), [c[1:] for c in REFUSED],
                         ids=[c[0] for c in REFUSED])  # fmt: skip
def test_report_refuses_a_results_file_that_is_not_one(content, message, tmp_path, monkeypatch,
                                                       capsys):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "r.jsonl"
    path.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8"))
    before = snapshot(tmp_path)
    outcome = in_process(["report", "r.jsonl", "--out", "r.html", "--planner-arena", "r.db"],
                         capsys)  # fmt: skip
    assert_refused(outcome, ExitCode.BAD_INPUT, message, before, tmp_path)


def test_a_link_out_of_the_results_folder_is_refused(tmp_path, monkeypatch, capsys):
    (tmp_path / "results").mkdir()
    (tmp_path / "outside.toml").write_text("[robot]\nstart = [0, 0]\n[goal]\nposition = [1, 0]\n")
    (tmp_path / "results" / "inside.toml").symlink_to(tmp_path / "outside.toml")
    (tmp_path / "results" / "r.jsonl").write_text(_line(world="inside.toml"))
    monkeypatch.chdir(tmp_path / "results")
    before = snapshot(tmp_path)
    outcome = in_process(["report", "r.jsonl", "--out", "r.html"], capsys)
    assert_refused(outcome, ExitCode.BAD_INPUT, r"world: \"inside\.toml\" is not under", before,
                   tmp_path)  # fmt: skip


def test_world_generate_from_results_refuses_a_world_beyond_the_disk_limit(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.jsonl").write_text(huge_generator_line())
    before = snapshot(tmp_path)
    argv = ["world", "generate", "--from", "r.jsonl", "--world", "huge", "--out", "w.toml"]
    outcome = in_process(argv, capsys)
    assert_refused(outcome, ExitCode.BAD_INPUT, r"r\.jsonl: --max-disks: line 1: .*1e\+06 disks",
                   before, tmp_path)  # fmt: skip


def test_a_folder_given_as_the_results_file_is_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.jsonl").mkdir()
    before = snapshot(tmp_path)
    outcome = in_process(["report", "r.jsonl", "--planner-arena", "r.db"], capsys)
    assert_refused(outcome, ExitCode.BAD_INPUT, r"r\.jsonl: cannot read: Is a directory", before,
                   tmp_path)  # fmt: skip


# --- what a report does with text that is valid but not safe to show as it is ---------------


def test_text_that_is_mathtext_a_formula_or_not_utf_8_is_shown_as_written(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    methods = ["$\\cmd{$", '=HYPERLINK("http://x")', "@SUM(A1)", "\ud800 lone", "-2+3"]
    lines = [_line(id=f"w.toml#{m}", method=m) for m in methods]
    (tmp_path / "r.jsonl").write_text("".join(lines), errors="surrogatepass")
    outcome = in_process(["report", "r.jsonl", "--out", "r.html", "--planner-arena", "r.db",
                          "--worst", "0"], capsys, traced=False)  # fmt: skip
    assert outcome.code == ExitCode.OK, outcome.stderr
    assert "Traceback" not in outcome.stderr
    with (tmp_path / "r.csv").open(newline="", encoding="utf-8") as table:
        cells = [row["method"] for row in csv.DictReader(table)]
    # No cell starts a spreadsheet formula; the lone surrogate is written as its escape.
    assert cells == ["$\\cmd{$", '\'=HYPERLINK("http://x")', "'@SUM(A1)", "\\ud800 lone", "'-2+3"]
    page = (tmp_path / "r.html").read_text(encoding="utf-8")
    # Each kind of run is named in the summary as written, in its colour's swatch row.
    assert ">$\\cmd{$<" in page and "\\ud800 lone" in page
    with sqlite3.connect(tmp_path / "r.db") as database:
        names = {row[0] for row in database.execute("SELECT name FROM plannerConfigs")}
    assert names == {"$\\cmd{$", '=HYPERLINK("http://x")', "@SUM(A1)", "\\ud800 lone", "-2+3"}


def test_a_world_named_by_its_absolute_path_under_the_folder_is_drawn(tmp_path, monkeypatch,
                                                                     capsys):  # fmt: skip
    (tmp_path / "worlds").mkdir()
    world = tmp_path / "worlds" / "w.toml"
    world.write_text("[robot]\nstart = [0, 0]\n[goal]\nposition = [2, 0]\n")
    (tmp_path / "r.jsonl").write_text(_line(world=str(world)))
    monkeypatch.chdir(tmp_path)
    drawn = in_process(["report", "r.jsonl", "--out", "r.html", "--worst", "1"], capsys,
                       traced=False)  # fmt: skip
    assert drawn.code == ExitCode.OK, drawn.stderr
    page = (tmp_path / "r.html").read_text()
    assert f'alt="field of {world}"' in page and "world file not found" not in page


def test_worlds_anywhere_reads_a_world_out_of_the_folder_and_draws_it(
    tmp_path, monkeypatch, capsys
):
    (tmp_path / "results").mkdir()
    world = "[robot]\nstart = [0, 0]\n[goal]\nposition = [2, 0]\n"
    (tmp_path / "outside.toml").write_text(world)
    (tmp_path / "results" / "r.jsonl").write_text(_line(world="../outside.toml"))
    monkeypatch.chdir(tmp_path / "results")
    refused = in_process(["report", "r.jsonl", "--out", "r.html"], capsys)
    assert refused.code == ExitCode.BAD_INPUT and "is not under" in one_line(refused.stderr)
    drawn = in_process(["report", "r.jsonl", "--out", "r.html", "--worlds-anywhere", "--worst",
                        "1"], capsys, traced=False)  # fmt: skip
    assert drawn.code == ExitCode.OK, drawn.stderr
    page = (tmp_path / "results" / "r.html").read_text()
    assert 'alt="field of ../outside.toml"' in page and "world file not found" not in page
