"""Hostile worlds: SDF files that are malformed, too large or named with characters no scenario
name may print; outputs that cannot be made; generators that ask for too many disks. And what
``import`` and ``world generate`` write is read back by the testbed, whatever its name."""

from __future__ import annotations

import json
import os

import pytest

from benchmarks._hostile import malformed_sdf
from sim.cli import ExitCode
from sim.core.scenario import load_scenario
from sim.experiments.worlds.gazebo import read_sdf
from tests.hostile.harness import assert_refused, in_process, snapshot

# A static world of two upright cylinders.
SDF = """<sdf version="1.6"><world name="w">
<model name="a"><static>1</static><pose>1 0.5 0 0 0 0</pose><link name="l"><collision name="c">
<geometry><cylinder><radius>0.2</radius><length>1</length></cylinder></geometry></collision>
</link></model>
<model name="b"><static>1</static><pose>3 -0.5 0 0 0 0</pose><link name="l"><collision name="c">
<geometry><cylinder><radius>0.3</radius><length>1</length></cylinder></geometry></collision>
</link></model>
</world></sdf>
"""
ENDS = ["--start", "0,0", "--goal", "5,0"]

# (case, files, the command's arguments, exit code, what the refusal says)
REFUSED = [
    ("a-malformed-sdf-of-800-kb", {"w.world": malformed_sdf(800_000)}, ["import", "w.world",
     "--out", "out", *ENDS], ExitCode.BAD_INPUT,
     r"w\.world: line \d+, column \d+: invalid XML: unclosed token"),
    ("a-malformed-sdf-with-a-plugin", {"w.world": malformed_sdf(200_000).replace(
        "<unclosed", '<model name="mover"><plugin filename="libmove.so"/>')},
     ["import", "w.world", "--out", "out", *ENDS], ExitCode.BAD_INPUT,
     r"w\.world: moving obstacles \(model 'mover' is driven by plugin 'libmove\.so'\)"),
    ("an-sdf-beyond-its-size-limit", {"w.world": malformed_sdf(20_000)},
     ["import", "w.world", "--out", "out", "--max-sdf-mb", "0.01", *ENDS], ExitCode.BAD_INPUT,
     r"w\.world: --max-sdf-mb: holds 0\.02\d* MB, beyond the limit of 0\.01 MB"),
    ("an-sdf-declaring-an-entity", {"w.world": '<!DOCTYPE sdf [<!ENTITY x "y">]>' + SDF},
     ["import", "w.world", "--out", "out", *ENDS], ExitCode.BAD_INPUT,
     r"w\.world: line 1, column \d+: invalid XML: declares the entity 'x'"),
    ("an-sdf-of-invalid-bytes", {"w.world": b"<sdf>\xff\xfe</sdf>"},
     ["import", "w.world", "--out", "out", *ENDS], ExitCode.BAD_INPUT,
     r"w\.world: line 1, column 5: invalid XML: not well-formed \(invalid token\)"),
    ("out-naming-an-existing-file", {"w.world": SDF, "out": "a file"},
     ["import", "w.world", "--out", "out", *ENDS], ExitCode.BAD_INPUT,
     r"out: exists and is not a folder; --out names a folder"),
    ("out-under-a-file", {"w.world": SDF, "file.txt": "a file"},
     ["import", "w.world", "--out", "file.txt/sub", *ENDS], ExitCode.BAD_INPUT,
     r"file\.txt/sub/w\.toml: cannot be written: Not a directory"),
    ("out-that-cannot-be-made", {"w.world": SDF},
     ["import", "w.world", "--out", "/sys/testbed-hostile-import", *ENDS], ExitCode.FAILURE,
     r"cannot make the folder /sys/testbed-hostile-import: (Operation not permitted|Read-only "
     r"file system|Permission denied)"),
    ("out-holding-a-file-that-is-not-a-scenario", {"w.world": SDF, "out/w.toml": "not = [toml"},
     ["import", "w.world", "--out", "out", *ENDS], ExitCode.BAD_INPUT,
     r"out/w\.toml: exists and is not a scenario file, which this command writes; pass --force"),
    ("an-sdf-that-would-be-replaced-by-its-scenario", {"w.toml": SDF},
     ["import", "w.toml", "--out", ".", "--force", *ENDS], ExitCode.BAD_INPUT,
     r"w\.toml: is an input of this command"),
    ("a-world-name-too-long", {}, ["import", "w" * 300 + ".world", "--out", "out", *ENDS],
     ExitCode.BAD_INPUT, r"cannot read: File name too long"),
    ("generate-more-disks-than-the-limit", {},
     ["world", "generate", "--disks", "20000", "20000", "--out", "w.toml"], ExitCode.BAD_INPUT,
     r"--max-disks: a random world of up to 2e\+04 disks is beyond the limit of 10000"),
    ("generate-over-a-file-that-is-not-a-scenario", {"w.toml": "[tool.other]\nkey = 1\n"},
     ["world", "generate", "--out", "w.toml"], ExitCode.BAD_INPUT,
     r"w\.toml: exists and is not a scenario file"),
    ("generate-over-its-results", {"r.toml": json.dumps({"id": "w#exact"}) + "\n"},
     ["world", "generate", "--from", "r.toml", "--world", "w", "--out", "r.toml", "--force"],
     ExitCode.BAD_INPUT, r"r\.toml: is an input of this command"),
    ("sweep-more-disks-than-the-limit", {},
     ["sweep", "--generate", "1", "--disks", "20000", "20000", "--out", "r.jsonl"],
     ExitCode.BAD_INPUT, r"--max-disks: a random world of up to 2e\+04 disks"),
]  # fmt: skip


@pytest.mark.parametrize(("files", "argv", "code", "message"), [c[1:] for c in REFUSED],
                         ids=[c[0] for c in REFUSED])  # fmt: skip
def test_a_hostile_world_is_refused_in_one_line(files, argv, code, message, tmp_path,
                                                monkeypatch, capsys):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    for name, content in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
    before = snapshot(tmp_path)
    assert_refused(in_process(argv, capsys), code, message, before, tmp_path)


# File names a world may have: emoji, a bell, a line break, a byte that is not UTF-8.
NAMES = ["café 😀", "bell\x07", "line\nbreak", os.fsdecode(b"latin\xe9")]


def test_imported_worlds_of_any_name_read_back_as_the_same_worlds(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "worlds").mkdir()
    for name in NAMES:
        (tmp_path / "worlds" / f"{name}.world").write_text(SDF)
    outcome = in_process(["import", "worlds", "--out", "out", *ENDS], capsys)
    assert outcome.code == ExitCode.OK, outcome.stderr
    assert outcome.stdout == "wrote 4 scenario files to out\n"
    expected = read_sdf(tmp_path / "worlds" / f"{NAMES[0]}.world").obstacles()
    names = []
    for name in NAMES:
        scenario = load_scenario(tmp_path / "out" / f"{name}.toml")  # the file keeps its name
        assert [{"center": list(o.center), "radius": o.radius, "height": o.height}
                for o in scenario.obstacles] == expected  # fmt: skip
        names.append(scenario.name)
    # The scenario's name is the file's, with what it may not print escaped.
    assert names == ["café 😀", "bell\\x07", "line\\nbreak", "latin\\xe9"]
    assert in_process(["plan", "out/line\nbreak.toml"], capsys).code == ExitCode.OK


def test_generated_worlds_of_any_name_read_back_and_run_again(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for index, name in enumerate(NAMES):
        argv = ["world", "generate", "--seed", "5", "--index", str(index), "--out",
                f"{name}.toml"]  # fmt: skip
        assert in_process(argv, capsys).code == ExitCode.OK
        scenario = load_scenario(tmp_path / f"{name}.toml")
        assert scenario.name.endswith(f"-s5-{index:05d}") and scenario.obstacles
    results = tmp_path / "r.jsonl"
    line = {"id": "g#exact", "world": "g", "generator": {"kind": "barn", "seed": 2, "index": 1},
            "method": "exact", "status": "no_path"}  # fmt: skip
    results.write_text(json.dumps(line) + "\n")
    argv = ["world", "generate", "--from", "r.jsonl", "--world", "g", "--out", "bell\x07 barn.toml"]
    assert in_process(argv, capsys).code == ExitCode.OK
    assert load_scenario(tmp_path / "bell\x07 barn.toml").field.bounds is not None
