"""``sweep --out FILE --resume`` on files that are not results files, or not only: the whole
file is checked before a byte of it changes, and a refused file is left exactly as it was."""

from __future__ import annotations

import json

import pytest

from sim.cli import ExitCode
from tests.hostile.harness import assert_refused, in_process, snapshot

WORLD = "[robot]\nstart = [0, 0]\n[goal]\nposition = [2, 0]\n"
# The one job of `sweep world.toml`, finished.
DONE = json.dumps({"id": "world.toml#exact", "world": "world.toml", "method": "exact",
                   "status": "arrived", "arrival_time": 4.5})  # fmt: skip
PNG = b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4

# (case, the file given as --out, what the refusal says)
REFUSED = [
    ("text-without-a-newline", b"hello",
     r"line 1: not JSON .*\(the last line, which has no newline\)"),
    ("results-then-garbage-without-a-newline", (DONE + "\n").encode() + b"\x00\x00garbage",
     r"line 2: not JSON .*the last line"),
    ("a-bad-line-before-a-torn-one", (DONE + "\n" + '{"id": 5}\n' + '{"id": "w#exa').encode(),
     r"line 2: id: must be a string, got 5"),
    ("a-png-image", PNG, r"line 1: not JSON"),
    ("results-of-a-wrong-type", (DONE.replace("4.5", '"soon"') + "\n").encode(),
     r"line 1: arrival_time: must be null or a number"),
]  # fmt: skip


@pytest.mark.parametrize(("content", "message"), [c[1:] for c in REFUSED],
                         ids=[c[0] for c in REFUSED])  # fmt: skip
def test_resume_refuses_a_file_that_is_not_results_and_changes_nothing(
    content, message, tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "world.toml").write_text(WORLD)
    (tmp_path / "out.jsonl").write_bytes(content)
    before = snapshot(tmp_path)
    outcome = in_process(["sweep", "world.toml", "--out", "out.jsonl", "--resume",
                          "--no-progress"], capsys)  # fmt: skip
    assert_refused(outcome, ExitCode.BAD_INPUT, message, before, tmp_path)


def test_without_resume_a_file_that_is_not_results_is_named_as_such(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "world.toml").write_text(WORLD)
    (tmp_path / "notes.jsonl").write_text("my notes, not results\n")
    before = snapshot(tmp_path)
    outcome = in_process(["sweep", "world.toml", "--out", "notes.jsonl", "--no-progress"], capsys)
    assert_refused(outcome, ExitCode.BAD_INPUT, r"notes\.jsonl: line 1: not JSON", before, tmp_path)


def test_a_sweep_refuses_to_write_its_results_into_one_of_its_scenarios(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "world.toml").write_text(WORLD)
    before = snapshot(tmp_path)
    outcome = in_process(["sweep", "world.toml", "--out", "world.toml", "--resume",
                          "--no-progress"], capsys)  # fmt: skip
    message = r"world\.toml: is one of the sweep's scenario files"
    assert_refused(outcome, ExitCode.BAD_INPUT, message, before, tmp_path)


def test_a_whole_last_record_without_its_newline_is_kept_and_completed(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "world.toml").write_text(WORLD)
    (tmp_path / "out.jsonl").write_text(DONE)  # the job is done; only the newline is missing
    outcome = in_process(["sweep", "world.toml", "--out", "out.jsonl", "--resume",
                          "--no-progress"], capsys)  # fmt: skip
    assert outcome.code == ExitCode.OK, outcome.stderr
    assert outcome.stdout.startswith("1 runs: 0 now, 1 from an earlier sweep")
    assert (tmp_path / "out.jsonl").read_text() == DONE + "\n"
