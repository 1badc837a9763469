"""The ``testbed`` command line: plan, plot and schema, exit codes and atomic writes (the
installed wheel is tested in tests/test_packaging.py)."""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import shlex
import signal
import stat
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

import pytest

import planner
from sim.cli import COMMANDS, _common, build_parser, main
from sim.cli._common import ExitCode
from sim.cli.schema import json_schema, schema_markdown
from sim.core.output import PendingFile, atomic_write_bytes, atomic_write_text
from sim.core.scenario import FIELDS, SECTIONS
from sim.errors import OutputError
from tests import ROOT

WORLD = """\
name = "three disks"
[robot]
start = [0, 0]
heading = 0.3
[goal]
position = [6, 1]
[[obstacles]]
center = [2, 0.2]
radius = 0.5
[[obstacles]]
center = [3.5, 1.0]
radius = 0.4
[[obstacles]]
center = [4.5, 0.3]
radius = 0.35
"""

# The goal sits inside a ring of overlapping disks: no path reaches it.
WALLED = "[robot]\nstart = [0, 0]\n[goal]\nposition = [5, 0]\n" + "".join(
    f"[[obstacles]]\ncenter = [{5 + 0.8 * math.cos(angle):.6f}, {0.8 * math.sin(angle):.6f}]\n"
    "radius = 0.2\n"
    for angle in (k * math.pi / 6 for k in range(12))
)


@pytest.fixture
def world(tmp_path, monkeypatch):
    """A scenario file ``world.toml`` in the current folder."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "world.toml").write_text(WORLD)
    return tmp_path / "world.toml"


def _one_line(text: str) -> str:
    assert text.count("\n") == 1 and text.endswith("\n"), text
    assert "Traceback" not in text
    return text.rstrip("\n")


# --- plan -----------------------------------------------------------------------------------


def test_plan_prints_a_one_line_summary(world, capsys):
    assert main(["plan", "world.toml"]) == 0
    line = _one_line(capsys.readouterr().out)
    assert re.fullmatch(
        r"three disks: exact path of \d+\.\d{3} m \(\d+ lines?, \d+ arcs?\); tree of \d+ paths?, "
        r"\d+ nodes?, \d+ edges?; planned in \d+\.\d ms",
        line,
    ), line


@pytest.mark.parametrize("method", planner.METHODS)
def test_plan_json_holds_the_plan_and_the_scenario_name(world, capsys, method):
    assert main(["plan", "world.toml", "--json", "--method", method]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["scenario"] == "three disks"
    assert document["method"] == method and document["status"] == "found"
    assert {"length", "inflation", "segments", "tree", "plan_time_s"} <= set(document)
    assert set(document["tree"]) == {"paths", "nodes", "edges", "truncated"}
    assert document["inflation"] == pytest.approx(0.1 + 0.02, abs=1e-6)
    trajectory = planner.Trajectory.from_json(document["segments"])
    assert trajectory.length == pytest.approx(document["length"])
    assert trajectory.start == pytest.approx((0, 0)) and trajectory.end == pytest.approx((6, 1))


def test_plan_out_writes_the_same_json(world, capsys):
    assert main(["plan", "world.toml", "--json", "--out", "plan.json"]) == 0
    printed = capsys.readouterr().out
    assert (world.parent / "plan.json").read_text() == printed
    assert sorted(p.name for p in world.parent.iterdir()) == ["plan.json", "world.toml"]


def test_plan_without_a_path_exits_3_and_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "walled.toml").write_text(WALLED)
    for method in planner.METHODS:
        code = main(["plan", "walled.toml", "--method", method, "--out", "plan.json"])
        captured = capsys.readouterr()
        assert code == ExitCode.NO_PATH == 3
        assert captured.out == ""
        line = _one_line(captured.err)
        assert line.startswith(f"testbed: walled.toml: no path from [0.0, 0.0] to [5.0, 0.0] "
                               f"with method '{method}'")  # fmt: skip
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walled.toml"]


def test_plan_out_into_a_missing_folder_makes_it(world, capsys):
    assert main(["plan", "world.toml", "--out", "no/such/plan.json"]) == 0
    assert json.loads(Path("no/such/plan.json").read_text())["method"]


def test_bad_arguments_exit_2_with_one_line(world, capsys):
    for argv in (
        ["plan", "world.toml", "--method", "astar"],
        ["plan"],
        ["frobnicate"],
        [],
        ["plot", "world.toml"],
        ["plot", "world.toml", "--out", "tree.svg"],
        ["schema", "--format", "yaml"],
    ):
        assert main(argv) == 2, argv
        captured = capsys.readouterr()
        assert captured.out == ""
        _one_line(captured.err)
    assert sorted(p.name for p in world.parent.iterdir()) == ["world.toml"]


# --- plot -----------------------------------------------------------------------------------


@pytest.mark.parametrize("method", planner.METHODS)
def test_plot_writes_a_png(world, capsys, method):
    assert main(["plot", "world.toml", "--out", "tree.png", "--method", method]) == 0
    assert capsys.readouterr() == ("wrote tree.png\n", "")
    png = (world.parent / "tree.png").read_bytes()
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 20_000
    assert sorted(p.name for p in world.parent.iterdir()) == ["tree.png", "world.toml"]


def test_plot_without_a_path_still_draws_the_tree_and_exits_3(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "walled.toml").write_text(WALLED)
    assert main(["plot", "walled.toml", "--out", "tree.png"]) == 3
    assert _one_line(capsys.readouterr().err).startswith("testbed: walled.toml: no path")
    assert (tmp_path / "tree.png").read_bytes().startswith(b"\x89PNG")


def test_plot_draws_arcs_as_arcs():
    from sim.media.figures import segment_points

    arc = planner.Arc((1.0, 2.0), 0.5, 0.0, -3.0)
    points = segment_points(arc)
    assert len(points) > 170
    assert points[0] == pytest.approx(arc.start) and points[-1] == pytest.approx(arc.end)
    assert ((points - (1.0, 2.0)) ** 2).sum(axis=1) ** 0.5 == pytest.approx(0.5)
    line = planner.Line((0, 0), (1, 1))
    assert segment_points(line).tolist() == [[0, 0], [1, 1]]


# --- schema and the README --------------------------------------------------------------------


def _readme_block(marker: str) -> str:
    text = (ROOT / "README.md").read_text()
    match = re.search(rf"<!-- {marker}:start -->\n(.*?)<!-- {marker}:end -->", text, re.S)
    assert match, f"README.md has no {marker} block"
    return match.group(1)


def test_readme_table_is_the_schema(capsys):
    assert main(["schema"]) == 0
    printed = capsys.readouterr().out
    assert printed == schema_markdown()
    assert _readme_block("schema") == printed
    assert printed.count("\n") == len(FIELDS) + 2


def test_readme_exit_codes_are_the_cli_s():
    assert _readme_block("exit-codes") == _common.exit_codes_markdown()


def test_readme_quick_start_is_two_commands_and_ci_runs_the_second():
    text = (ROOT / "README.md").read_text()
    quick_start = re.search(r"^## Quick start$(.*?)^## ", text, re.S | re.M).group(1)
    blocks = re.findall(r"```bash\n(.*?)\n```", quick_start, re.S)
    assert len(blocks) == 2 and all("\n" not in block for block in blocks), blocks
    assert blocks[0].startswith("pip install . && testbed ")
    assert blocks[1] == "pip install -e '.[test]' && pytest"
    for path in re.findall(r"scenarios/\S+\.toml", blocks[0]):
        assert (ROOT / path).is_file(), path
    assert "Quick start" in (ROOT / ".ci" / "run").read_text()


def test_readme_quick_start_command_works(monkeypatch, capsys):
    text = (ROOT / "README.md").read_text()
    first = re.search(r"```bash\n(pip install \. && testbed .*?)\n```", text).group(1)
    argv = shlex.split(first.split("&&")[1])
    assert argv[0] == "testbed"
    monkeypatch.chdir(ROOT)
    assert main(argv[1:]) == 0
    assert _one_line(capsys.readouterr().out)


def test_json_schema_matches_the_table(capsys):
    assert main(["schema", "--format", "json"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema == json_schema()
    assert schema["additionalProperties"] is False
    assert schema["required"] == ["robot", "goal"]
    for field in FIELDS:
        table = schema
        for part in field.name.split(".")[:-1]:
            table = table["properties"][part.removesuffix("[]")]
        table = table.get("items", table)
        assert field.key in table["properties"], field.name
        assert table["additionalProperties"] is False
    obstacle = schema["properties"]["obstacles"]["items"]
    assert obstacle["required"] == ["center", "radius"]
    assert obstacle["properties"]["radius"]["exclusiveMinimum"] == 0
    assert schema["properties"]["planner"]["properties"]["clearance"]["minimum"] == 0
    assert {s.within or s.name for s in SECTIONS} < set(schema["properties"])
    assert schema["properties"]["sensor"]["properties"]["lidar"]["properties"]["beams"] == {
        "type": "integer", "minimum": 1, "default": 720,
        "description": "Beams per scan, spread evenly over the field of view.",
    }  # fmt: skip


# --- the command line itself ----------------------------------------------------------------------


def test_help_lists_every_command_and_the_exit_codes(capsys):
    assert main(["--help"]) == 0
    text = capsys.readouterr().out
    for name in COMMANDS:
        assert re.search(rf"^    {name} +\S", text, re.M), name
    for code, meaning in _common.EXIT_CODE_MEANINGS.items():
        assert f"  {int(code)}  {meaning}" in text
    for name in COMMANDS:
        assert main([name, "--help"]) == 0
        assert capsys.readouterr().out.startswith(f"usage: testbed {name}")


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(actions[0].choices) if actions else {}


def test_every_command_module_registers_a_handler():
    commands = _subcommands(build_parser())
    assert list(commands) == list(COMMANDS)
    for name, command in commands.items():
        # A command with actions of its own (``world generate``) has a handler on each.
        for action, parser in (_subcommands(command) or {name: command}).items():
            assert callable(parser.get_default("handler")), (name, action)


def test_an_unexpected_error_keeps_its_traceback(world, monkeypatch):
    def broken(scenario, method=None):
        raise KeyError("a bug")

    monkeypatch.setattr("sim.core.scenario.Scenario.plan", broken)
    with pytest.raises(KeyError, match="a bug"):
        main(["plan", "world.toml"])


def test_an_output_that_cannot_be_written_exits_1(world, monkeypatch, capsys):
    def refuse(source, target):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "replace", refuse)
    assert main(["plan", "world.toml", "--out", "plan.json"]) == 1
    line = _one_line(capsys.readouterr().err)
    assert line == "testbed: cannot write plan.json: Permission denied"
    assert sorted(p.name for p in world.parent.iterdir()) == ["world.toml"]


def test_version_prints_the_versions_of_the_testbed_and_what_it_runs_on(capsys):
    assert main(["--version"]) == ExitCode.OK
    out, err = capsys.readouterr()
    found = {name: metadata.version(name) for name in ("diffbot-testbed", "pybullet", "numpy")}
    assert out == (
        f"diffbot-testbed {found['diffbot-testbed']} (pybullet {found['pybullet']}, "
        f"numpy {found['numpy']}, python {platform.python_version()})\n"
    )
    assert err == ""


def test_version_needs_no_command_and_imports_neither_pybullet_nor_matplotlib():
    code = (
        "import sys, sim.cli; code = sim.cli.main(['--version']); "
        "print(code, sorted(m for m in ('pybullet', 'matplotlib') if m in sys.modules))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    assert result.stdout.splitlines()[1:] == ["0 []"]


def test_start_up_imports_neither_pybullet_nor_matplotlib():
    code = (
        "import sys, sim.cli; sim.cli.build_parser(); "
        "print(sorted(m for m in ('pybullet', 'matplotlib') if m in sys.modules))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    assert result.stdout.strip() == "[]"


def test_python_dash_m_sim(world):
    result = subprocess.run(
        [sys.executable, "-m", "sim", "plan", "world.toml", "--method", "nope"],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert result.returncode == 2 and result.stdout == ""
    assert _one_line(result.stderr).startswith(
        "testbed plan: argument --method/-m: unknown method 'nope'; 'testbed methods' lists"
    )


# --- atomic writes ------------------------------------------------------------------------------


def test_atomic_write_replaces_whole(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    atomic_write_text(target, "new ✓")
    assert target.read_text(encoding="utf-8") == "new ✓"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask


def test_atomic_write_goes_through_a_temporary_file_beside_the_target(tmp_path, monkeypatch):
    # Beside it, so that the final rename stays on one file system and is atomic; the
    # system's temporary folder (often another file system, a tmpfs) must stay unused.
    folder, elsewhere = tmp_path / "out", tmp_path / "tmp"
    folder.mkdir()
    elsewhere.mkdir()
    monkeypatch.setenv("TMPDIR", str(elsewhere))
    monkeypatch.setattr(tempfile, "tempdir", str(elsewhere))
    seen: list[tuple[list[str], list[str]]] = []
    fsync = os.fsync

    def look(descriptor):
        seen.append((sorted(p.name for p in folder.iterdir()), list(os.listdir(elsewhere))))
        fsync(descriptor)

    monkeypatch.setattr(os, "fsync", look)
    atomic_write_bytes(folder / "out.bin", b"new")

    ((beside, in_tmp),) = seen  # the data is synced once, before the rename
    assert in_tmp == []
    assert len(beside) == 1 and beside[0].startswith(".out.bin.") and beside[0].endswith(".part")
    assert sorted(p.name for p in folder.iterdir()) == ["out.bin"]
    assert (folder / "out.bin").read_bytes() == b"new"


def test_atomic_write_to_a_device_stages_in_the_temporary_folder_and_cleans_up(
    tmp_path, null_device, monkeypatch
):
    # A device cannot be replaced by a rename: the data is staged in the system's temporary
    # folder, copied onto the device, and the staging file removed.
    staging = tmp_path / "staging"
    staging.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(staging))
    staged: list[list[str]] = []
    fsync = os.fsync

    def look(descriptor):
        staged.append(sorted(os.listdir(staging)))
        fsync(descriptor)

    monkeypatch.setattr(os, "fsync", look)
    before = os.stat(null_device)
    atomic_write_bytes(null_device, b"ignored")
    after = os.stat(null_device)
    assert stat.S_ISCHR(after.st_mode)
    assert (after.st_ino, after.st_rdev) == (before.st_ino, before.st_rdev)
    ((name,),) = staged
    assert name.startswith(".null.") and name.endswith(".part")
    assert os.listdir(staging) == []


def test_atomic_write_pending_file_commits_once_and_discards_idempotently(tmp_path):
    target = tmp_path / "out.mp4"
    with PendingFile(target, suffix=".mp4") as pending:
        assert pending.temporary.parent == tmp_path and pending.temporary.suffix == ".mp4"
        pending.temporary.write_bytes(b"video")
        pending.commit()
        assert pending.temporary is None
        with pytest.raises(RuntimeError, match="already committed or discarded"):
            pending.commit()
        pending.discard()  # after a commit: nothing to do, the target stays
    assert target.read_bytes() == b"video"
    with PendingFile(target) as abandoned:  # a block that never commits changes nothing
        abandoned.temporary.write_bytes(b"half")
    assert abandoned.temporary is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.mp4"]
    assert target.read_bytes() == b"video"


def test_atomic_write_failure_leaves_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")

    def fail(descriptor):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", fail)
    with pytest.raises(OutputError, match="No space left on device"):
        atomic_write_bytes(target, b"new")
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.bin"]


def test_atomic_write_interrupted_leaves_nothing(tmp_path, monkeypatch):
    def interrupt(descriptor):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "fsync", interrupt)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_bytes(tmp_path / "out.bin", b"new")
    assert list(tmp_path.iterdir()) == []


def test_out_through_a_symlink_replaces_its_target_and_keeps_the_link(tmp_path):
    target = tmp_path / "target.json"
    target.write_text("{}")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    atomic_write_text(link, '{"new": 1}\n')
    assert link.is_symlink()
    assert json.loads(target.read_text()) == {"new": 1}


@pytest.fixture
def null_device(tmp_path) -> Path:
    """A private null device: a wrong rename replaces it, not the machine's /dev/null."""
    if os.geteuid() != 0:
        pytest.skip("making a device node needs root")
    path = tmp_path / "null"
    os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    return path


def test_out_to_a_device_is_written_in_place_not_replaced(null_device):
    before = os.stat(null_device)
    atomic_write_bytes(null_device, b"ignored")
    after = os.stat(null_device)
    assert stat.S_ISCHR(after.st_mode)
    assert (after.st_ino, after.st_rdev) == (before.st_ino, before.st_rdev)
    assert sorted(p.name for p in null_device.parent.iterdir()) == ["null"]


def _wait_for_sigterm_handler(pid: int, timeout: float = 30.0) -> None:
    """Wait until process `pid` catches SIGTERM, as Linux's /proc/PID/status shows."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        status = Path(f"/proc/{pid}/status").read_text()
        caught = int(next(line for line in status.splitlines() if line.startswith("SigCgt:"))
                     .split()[1], 16)  # fmt: skip
        if caught & (1 << (signal.SIGTERM - 1)):
            return
        time.sleep(0.01)
    raise AssertionError(f"process {pid} never set a SIGTERM handler")


def test_sigterm_ends_a_run_with_one_line_exit_130_and_no_file(tmp_path):
    (tmp_path / "slow.toml").write_text(
        "[robot]\nstart = [0, 0]\nspeed = 0.01\n[goal]\nposition = [30, 0]\n"
        "[sim]\nmax_time = 3000\n"
    )
    process = subprocess.Popen(
        [sys.executable, "-m", "sim", "run", "slow.toml", "--out", "run.json"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # Before its handler is set, SIGTERM ends the process by default (and nothing is written
    # yet); the test stops it once the handler is set and the run has had a second to start.
    _wait_for_sigterm_handler(process.pid)
    with pytest.raises(subprocess.TimeoutExpired):
        process.communicate(timeout=1.0)
    process.terminate()
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == ExitCode.INTERRUPTED == 130
    assert stderr.strip().splitlines()[-1] == "testbed: interrupted"
    assert "Traceback" not in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["slow.toml"]
