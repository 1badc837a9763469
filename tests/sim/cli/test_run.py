"""``testbed run``: summary line, JSON written whole, exit codes by status."""

from __future__ import annotations

import itertools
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
    # The time it ran out, 120 steps of 1/240 s.
    assert "short: exact timeout at 0.500 s (ideal time " in capsys.readouterr().out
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


@pytest.mark.parametrize("flag", ["--out", "--trace"])
def test_an_output_s_missing_folders_are_made(tmp_path, capsys, flag):
    path = _write(tmp_path, "free")
    out = tmp_path / "missing" / "deeper" / "out.json"
    assert main(["run", str(path), flag, str(out)]) == ExitCode.OK
    assert json.loads(out.read_text())


def test_an_output_under_a_file_is_refused_before_running(tmp_path, capsys):
    path = _write(tmp_path, "free")
    code = main(["run", str(path), "--out", str(path / "out.json")])
    assert code == ExitCode.BAD_INPUT
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and f"{path} is a file, not a folder" in error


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


# --- the summary line and the trace file ---------------------------------------------------


def _free_run(tmp_path, *extra):
    path = _write(tmp_path, "free")
    out = tmp_path / "free.json"
    assert main(["run", str(path), "--out", str(out), *extra]) == ExitCode.OK
    return json.loads(out.read_text())


def test_a_collision_is_summarised_by_the_time_and_place_of_its_first_contact(tmp_path):
    import dataclasses

    from sim.cli.run import summary
    from sim.core.observers import Contact
    from sim.core.runner import run
    from sim.core.scenario import load_scenario

    result = run(load_scenario(_write(tmp_path, "free")))
    first, later = Contact(1.25, 3, (1.0, 0.5, 0.1)), Contact(2.0, -3, (4.0, 0.25, 0.1))
    hit = dataclasses.replace(result, status="collided", arrival_time=None,
                              contacts=(first, later))  # fmt: skip
    line = summary(hit, timestep=1 / 240)
    ideal = f"{result.ideal_time:.3f} s"
    assert line.startswith(
        f"free: exact collided at 1.250 s with obstacle 3 at (1.000, 0.500) (ideal time {ideal});"
    )
    wall = dataclasses.replace(hit, contacts=(later,))
    assert "collided at 2.000 s with the xmax wall at (4.000, 0.250)" in summary(wall)
    assert "steps (ideal" not in line


def test_run_trace_writes_every_observation_of_the_run(tmp_path, capsys):
    import csv

    from sim.core.scenario import load_scenario

    trace = tmp_path / "out" / "free.csv"
    document = _free_run(tmp_path, "--trace", str(trace))
    rows = list(csv.reader(trace.open()))
    assert f"; trace {trace} ({len(rows) - 1} rows)" in capsys.readouterr().out
    header, body = rows[0], rows[1:]
    assert header == ["t", "x", "y", "heading", "v", "omega", "wheel_speed_left",
                      "wheel_speed_right", "ref_x", "ref_y", "ref_heading", "ref_s",
                      "cross_track"]  # fmt: skip
    assert len(body) == document["steps"] + 1
    # Every number is the shortest decimal of its float; only the last row, which no
    # command follows, has no reference.
    for row in body:
        assert all(cell == repr(float(cell)) for cell in row if cell)
    assert all(all(row) for row in body[:-1]) and body[-1][8:12] == ["", "", "", ""]
    column = {name: [float(row[k]) if row[k] else math.nan for row in body]
              for k, name in enumerate(header)}  # fmt: skip
    step = 1 / 240
    assert all(math.isclose(t, k * step, abs_tol=1e-12) for k, t in enumerate(column["t"]))
    # The path is the segment (0, 0)-(1, 0): the cross-track error is |y| beside it, the
    # reference stays on it, and the largest error is the run's.
    on = [k for k, x in enumerate(column["x"]) if 0 <= x <= 1]
    assert all(math.isclose(column["cross_track"][k], abs(column["y"][k]), abs_tol=1e-12)
               for k in on)  # fmt: skip
    assert max(column["cross_track"]) == pytest.approx(document["max_cross_track_error"], 1e-12)
    assert all(y == 0 for y in column["ref_y"][:-1])
    assert column["ref_s"][:-1] == sorted(column["ref_s"][:-1]) and column["ref_s"][-2] > 0.9
    # The driven length, summed from the positions, is the run's; and the speeds the physics
    # gave integrate to it.
    xy = list(zip(column["x"], column["y"], strict=True))
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(xy))
    assert length == pytest.approx(document["driven_length"], rel=1e-9)
    assert sum(v * step for v in column["v"][:-1]) == pytest.approx(length, rel=0.02)
    # The wheels turning at their speeds carry the body at its speed, where it cruises.
    radius = load_scenario(tmp_path / "free.toml").robot.geometry.wheel_radius
    cruise = [k for k, v in enumerate(column["v"]) if v > 0.5 * max(column["v"])]
    wheels = [0.5 * (column["wheel_speed_left"][k] + column["wheel_speed_right"][k]) * radius
              for k in cruise]  # fmt: skip
    assert sum(wheels) == pytest.approx(sum(column["v"][k] for k in cruise), rel=0.03)


def test_a_json_trace_holds_the_numbers_of_the_csv(tmp_path, capsys):
    from sim.core.trace_file import read_trace

    _free_run(tmp_path, "--trace", str(tmp_path / "trace.csv"))
    _free_run(tmp_path, "--trace", str(tmp_path / "trace.json"))
    document = json.loads((tmp_path / "trace.json").read_text())
    assert (document["scenario"], document["method"], document["status"]) == (
        "free", "exact", "arrived",
    )  # fmt: skip
    assert document["units"]["v"] == "m/s" and document["columns"]["ref_x"][-1] is None
    a, b = read_trace(tmp_path / "trace.csv"), read_trace(tmp_path / "trace.json")
    assert list(a) == list(b)
    for name in a:
        assert a[name].tolist() == pytest.approx(b[name].tolist(), rel=0, abs=0, nan_ok=True)


def test_no_path_writes_no_trace(tmp_path, capsys):
    ring = [(2.0 + 0.8 * math.cos(a), 0.8 * math.sin(a), 0.2)
            for a in (2 * math.pi * k / 16 for k in range(16))]  # fmt: skip
    path = _write(tmp_path, "walled", ring, goal_x=2.0)
    trace = tmp_path / "walled.csv"
    assert main(["run", str(path), "--trace", str(trace)]) == ExitCode.NO_PATH
    assert capsys.readouterr().out.rstrip().endswith("nothing simulated; no trace")
    assert not trace.exists()


def test_plot_draws_the_trace_over_the_plan(tmp_path, capsys):
    import numpy as np
    from PIL import Image

    trace = tmp_path / "free.csv"
    _free_run(tmp_path, "--trace", str(trace))
    scenario = str(tmp_path / "free.toml")
    purple = np.array([0x7B, 0x3F, 0xA0])

    def purple_pixels(png) -> int:
        pixels = np.asarray(Image.open(png).convert("RGB"), dtype=int)
        return int((np.abs(pixels - purple).sum(axis=2) < 12).sum())

    assert main(["plot", scenario, "--out", str(tmp_path / "plain.png")]) == ExitCode.OK
    assert main(["plot", scenario, "--out", str(tmp_path / "traced.png"),
                 "--trace", str(trace)]) == ExitCode.OK  # fmt: skip
    assert capsys.readouterr().out.splitlines()[-1] == (
        f"wrote {tmp_path / 'traced.png'} with the trace of {trace}"
    )
    assert purple_pixels(tmp_path / "plain.png") == 0
    assert purple_pixels(tmp_path / "traced.png") > 300


def test_plot_refuses_a_trace_without_positions_in_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,v\n0,0\n")
    scenario = _write(tmp_path, "free")
    code = main(["plot", str(scenario), "--out", str(tmp_path / "p.png"), "--trace", str(bad)])
    assert code == ExitCode.BAD_INPUT
    assert capsys.readouterr().err == f"testbed: {bad}: not a trace: no column 'x'\n"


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
    # Its trace, a row per physics step as a planned run's, without a path to measure from.
    trace = tmp_path / "run.csv"
    code = main([
        "run", str(PAPER / "shortest_path.toml"), "--navigator", "dwa", "--set",
        "sim.max_time=2", "--trace", str(trace),
    ])  # fmt: skip
    assert code == ExitCode.FAILURE  # it timed out
    header, first, *rest = trace.read_text().splitlines()
    assert header.startswith("t,x,y,heading") and len(rest) == round(2 / (1 / 240))
    assert first.split(",")[-1] == ""  # no cross-track error without a planned path
