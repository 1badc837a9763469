"""Outputs that would destroy something: an input of the command, or an existing file of
another kind. Each is refused before any work, unless ``--force`` (never for an input)."""

from __future__ import annotations

import json
import os
import sqlite3

import pytest

from sim.cli import ExitCode
from tests.hostile.harness import assert_refused, in_process, snapshot

WORLD = '[robot]\nstart = [0, 0]\nurdf = "bot.urdf"\n[goal]\nposition = [2, 0]\n'
RESULTS = json.dumps({"id": "w#exact", "world": "w", "method": "exact", "status": "no_path"})
PNG = b"\x89PNG\r\n\x1a\n" + b"\x00" * 64
DATABASE = b"SQLite format 3\x00" + b"\x07" * 2048  # a damaged database: sqlite3 cannot open it


def _other_database(path) -> None:
    with sqlite3.connect(path) as connection:
        connection.execute("CREATE TABLE accounts (name TEXT, balance REAL)")
    connection.close()


# (case, files, the command's arguments, what the refusal says)
REFUSED = [
    ("report-csv-over-its-results", {"X.csv": RESULTS + "\n"}, ["report", "X.csv", "--out",
     "X.html"], r"X\.csv: is an input of this command; write to another file"),
    ("report-csv-over-a-hard-link-to-its-results", {"r.jsonl": RESULTS + "\n", "r.csv": "link"},
     ["report", "r.jsonl", "--out", "r.html"], r"r\.csv: is an input of this command"),
    ("planner-arena-over-a-text-file", {"r.jsonl": RESULTS + "\n", "notes.db": "my notes"},
     ["report", "r.jsonl", "--planner-arena", "notes.db"],
     r"notes\.db: exists and is not a Planner Arena database .* pass --force to replace it"),
    ("planner-arena-over-another-database", {"r.jsonl": RESULTS + "\n", "bank.db": _other_database},
     ["report", "r.jsonl", "--planner-arena", "bank.db"],
     r"bank\.db: exists and is not a Planner Arena database"),
    ("planner-arena-over-a-damaged-database", {"r.jsonl": RESULTS + "\n", "bad.db": DATABASE},
     ["report", "r.jsonl", "--planner-arena", "bad.db"],
     r"bad\.db: exists and is not a Planner Arena database"),
    ("report-over-an-image", {"r.jsonl": RESULTS + "\n", "page.html": PNG},
     ["report", "r.jsonl", "--out", "page.html"], r"page\.html: exists and is not an HTML page"),
    ("report-csv-over-another-table", {"r.jsonl": RESULTS + "\n", "notes.csv": "a,b\n1,2\n"},
     ["report", "r.jsonl", "--out", "notes.html"],
     r"notes\.csv: exists and is not a CSV table with the columns id,world,method"),
    ("plan-over-its-scenario", {"w.toml": WORLD}, ["plan", "w.toml", "--out", "w.toml",
     "--force"], r"w\.toml: is an input of this command"),
    ("plan-over-its-robot", {"w.toml": WORLD}, ["plan", "w.toml", "--out", "bot.urdf"],
     r"bot\.urdf: is an input of this command"),
    ("plan-over-a-link-to-its-scenario", {"w.toml": WORLD, "link.json": "link"},
     ["plan", "w.toml", "--out", "link.json"], r"link\.json: is an input of this command"),
    ("run-json-over-an-image", {"w.toml": WORLD, "data.json": PNG},
     ["run", "w.toml", "--out", "data.json"], r"data\.json: exists and is not a JSON document"),
    ("run-video-over-a-text-file", {"w.toml": WORLD, "v.mp4": "my notes"},
     ["run", "w.toml", "--video", "v.mp4"], r"v\.mp4: exists and is not an MP4 or GIF video"),
    ("plot-over-a-json-file", {"w.toml": WORLD, "p.png": "{}"},
     ["plot", "w.toml", "--out", "p.png"], r"p\.png: exists and is not a PNG image"),
    ("compare-over-a-text-file", {"w.toml": WORLD + "[compare]\ntargets = [[2, 0]]\n",
     "out/comparison.png": "notes"}, ["compare", "w.toml", "--out", "out", "--no-sim"],
     r"out/comparison\.png: exists and is not a PNG image"),
    ("regress-junit-over-an-image", {"w.toml": WORLD, "j.xml": PNG},
     ["regress", "w.toml", "--baseline", "b.json", "--junit", "j.xml"],
     r"j\.xml: exists and is not an XML file"),
    ("regress-junit-over-its-baseline", {"w.toml": WORLD, "b.xml": "{}"},
     ["regress", "w.toml", "--baseline", "b.xml", "--junit", "b.xml", "--force"],
     r"b\.xml: is an input of this command"),
]  # fmt: skip

# The links some cases need: (link, target, hard).
LINKS = {
    "report-csv-over-a-hard-link-to-its-results": ("r.csv", "r.jsonl", True),
    "plan-over-a-link-to-its-scenario": ("link.json", "w.toml", False),
}


@pytest.mark.parametrize(("case", "files", "argv", "message"), REFUSED, ids=[c[0] for c in REFUSED])
def test_an_output_that_would_destroy_a_file_is_refused(case, files, argv, message, tmp_path,
                                                        monkeypatch, capsys):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    from sim.core.robot import DEFAULT_URDF

    (tmp_path / "bot.urdf").write_bytes(DEFAULT_URDF.read_bytes())
    for name, content in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if callable(content):
            content(path)
        else:
            path.write_bytes(content if isinstance(content, bytes) else content.encode())
    if case in LINKS:
        link, target, hard = LINKS[case]
        (tmp_path / link).unlink()
        (os.link if hard else os.symlink)(tmp_path / target, tmp_path / link)
    before = snapshot(tmp_path)
    assert_refused(in_process(argv, capsys), ExitCode.BAD_INPUT, message, before, tmp_path)


@pytest.mark.parametrize("existing", ["empty", "arena", "other, with --force"])
def test_an_output_of_its_own_kind_or_forced_is_replaced(existing, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.jsonl").write_text(RESULTS + "\n")
    target = tmp_path / "arena.db"
    argv = ["report", "r.jsonl", "--planner-arena", "arena.db"]
    if existing == "empty":
        target.write_bytes(b"")
    elif existing == "arena":
        assert in_process(argv, capsys).code == ExitCode.OK
    else:
        _other_database(target)
        argv.append("--force")
    outcome = in_process(argv, capsys)
    assert outcome.code == ExitCode.OK, outcome.stderr
    assert outcome.stdout == "wrote 1 runs to arena.db\n"
    with sqlite3.connect(target) as connection:
        assert connection.execute("SELECT count(*) FROM runs").fetchone() == (1,)
        tables = {row[0] for row in connection.execute("SELECT name FROM sqlite_master")}
    connection.close()
    assert "accounts" not in tables
