"""``testbed run``: summary line, JSON written whole, exit codes by status."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from sim.cli import main
from sim.cli._common import ExitCode
from tests import PAPER

_SCENARIO = """\
name = "{name}"
[robot]
start = [0.0, 0.0]
speed = 0.8
[goal]
position = [{goal_x}, 0.0]
[planner]
clearance = 0.03
{obstacles}
[sim]
max_time = {max_time}
"""


def _write(
    tmp_path: Path, name: str, obstacles=(), max_time: float = 30.0, goal_x: float = 1.0
) -> Path:
    tables = "".join(f"[[obstacles]]\ncenter = [{x}, {y}]\nradius = {r}\n" for x, y, r in obstacles)
    path = tmp_path / f"{name}.toml"
    text = _SCENARIO.format(name=name, obstacles=tables, max_time=max_time, goal_x=goal_x)
    path.write_text(text)
    return path


def test_run_prints_a_summary_and_writes_the_json(tmp_path, capsys):
    out = tmp_path / "result.json"
    code = main(["run", str(PAPER / "tree_of_paths.toml"), "--method", "exact", "--out", str(out)])
    assert code == ExitCode.OK
    line = capsys.readouterr().out
    assert line.count("\n") == 1
    assert line.startswith("tree-of-paths: exact arrived in ")
    document = json.loads(out.read_text())
    assert document["status"] == "arrived"
    assert document["method"] == "exact"
    assert document["scenario"] == "tree-of-paths"
    # Nothing but the result is left in the folder.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


def test_run_without_out_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = _write(tmp_path, "free")
    assert main(["run", str(path)]) == ExitCode.OK
    assert "free: exact arrived" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["free.toml"]


def test_a_timeout_fails_and_still_writes_the_json(tmp_path, capsys):
    path = _write(tmp_path, "short", max_time=0.5)
    out = tmp_path / "short.json"
    assert main(["run", str(path), "--out", str(out)]) == ExitCode.FAILURE
    assert "short: exact timeout after 120 steps" in capsys.readouterr().out
    assert json.loads(out.read_text())["status"] == "timeout"


def test_no_path_exits_3(tmp_path, capsys):
    ring = [
        (2.0 + 0.8 * math.cos(a), 0.8 * math.sin(a), 0.2)
        for a in (2 * math.pi * k / 16 for k in range(16))
    ]
    path = _write(tmp_path, "walled", ring, goal_x=2.0)
    out = tmp_path / "walled.json"
    assert main(["run", str(path), "--out", str(out)]) == ExitCode.NO_PATH
    assert "walled: exact no_path" in capsys.readouterr().out
    assert json.loads(out.read_text())["status"] == "no_path"


def test_a_bad_scenario_is_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text("[robot]\nstart = [0, 0]\nspeed = -1\n[goal]\nposition = [1, 0]\n")
    out = tmp_path / "bad.json"
    assert main(["run", str(path), "--out", str(out)]) == ExitCode.BAD_INPUT
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "robot.speed" in error
    assert not out.exists()


@pytest.mark.parametrize("flag", ["--out"])
def test_an_output_folder_that_does_not_exist_is_refused_before_running(tmp_path, capsys, flag):
    path = _write(tmp_path, "free")
    code = main(["run", str(path), flag, str(tmp_path / "missing" / "out.json")])
    assert code == ExitCode.BAD_INPUT
    assert "does not exist" in capsys.readouterr().err


def test_video_and_out_naming_the_same_file_is_bad_input(tmp_path, capsys):
    same = tmp_path / "run.mp4"
    code = main(
        ["run", str(PAPER / "tree_of_paths.toml"), "--video", str(same), "--out", str(same)]
    )
    assert code == 2
    assert capsys.readouterr().err.strip() == f"testbed: --out and --video both name {same}"
    assert not same.exists()


def test_a_cruise_speed_beyond_the_wheels_is_reported_and_capped(tmp_path, capsys):
    fast = tmp_path / "fast.toml"
    text = (PAPER / "tree_of_paths.toml").read_text().replace("speed = 0.8", "speed = 100.0")
    assert "speed = 100.0" in text
    fast.write_text(text)
    assert main(["run", str(fast)]) == 0
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"testbed run: warning: {fast}: rim: the wheels' top speed holds ")
    assert "(on a line, 0.891 m/s)" in err and "below robot.speed 100 m/s" in err
    assert err.count("\n") == 0  # printed once


def test_run_drives_with_a_navigator_and_draws_what_it_saw(tmp_path, capsys):
    from PIL import Image

    out, figure = tmp_path / "run.json", tmp_path / "run.png"
    code = main([
        "run", str(PAPER / "shortest_path.toml"), "--navigator", "replan:tangent-graph",
        "--out", str(out), "--figure", str(figure),
    ])  # fmt: skip
    assert code == 0
    document = json.loads(out.read_text())
    assert document["navigator"] == "replan:tangent-graph" and document["status"] == "arrived"
    assert document["map_error"]["missed"] == 0 and document["planned_length"] is None
    captured = capsys.readouterr()
    assert "replan:tangent-graph arrived" in captured.out and "replans" in captured.out
    assert "declares no [sensor.lidar]" in captured.err
    with Image.open(figure) as image:
        assert image.format == "PNG" and min(image.size) > 300
    assert main(["run", str(PAPER / "shortest_path.toml"), "--navigator", "oracle:exact"]) == 0
    assert main(["run", str(PAPER / "shortest_path.toml"), "--navigator", "nope"]) == 2
