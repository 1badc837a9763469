"""Planner plugins through the whole testbed: the example package installed and used by every
command, plans refused before they are driven, stop-and-turn corners, and OMPL driven."""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import planner
from planner import Line, Trajectory
from sim.cli import main
from sim.cli._common import ExitCode
from sim.core.runner import run
from sim.core.scenario import ScenarioError, load_scenario
from sim.errors import PlanRefusedError
from tests import PAPER, ROOT, StepLog
from tests.plugins import plugins_on_path, write_distribution

EXAMPLE = ROOT / "examples" / "visibility_planner"

WORLD = """\
name = "plugin world"
[robot]
start = [0.0, 0.0]
speed = 0.6
radius = 0.12
[goal]
position = [3.0, 0.0]
[planner]
method = "{method}"
clearance = 0.03
{options}
[[obstacles]]
center = [1.5, 1.0]
radius = 0.3
[[obstacles]]
center = [1.6, -0.05]
radius = 0.2
[sim]
max_time = 40.0
{compare}
"""


def _world(folder: Path, method: str = "exact", options: str = "", compare: str = "") -> Path:
    path = folder / "world.toml"
    path.write_text(WORLD.format(method=method, options=options, compare=compare))
    return path


@pytest.fixture(scope="module")
def example_site(tmp_path_factory) -> Path:
    """The example package pip-installed into a folder of its own (not into this Python)."""
    work = tmp_path_factory.mktemp("example")
    source = shutil.copytree(EXAMPLE, work / "source")
    site = work / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
         "--target", str(site), str(source)],
        check=True, capture_output=True,
    )  # fmt: skip
    return site


def _testbed(site: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(site)])}
    return subprocess.run(
        [sys.executable, "-m", "sim", *args], capture_output=True, text=True, env=env, cwd=cwd
    )


def test_the_example_is_listed_with_its_origin_and_options(example_site, tmp_path):
    listed = _testbed(example_site, "methods", "--json", cwd=tmp_path)
    assert listed.returncode == 0, listed.stderr
    methods = {entry["name"]: entry for entry in json.loads(listed.stdout)}
    assert list(methods)[:3] == list(planner.METHODS)
    visibility = methods["example:visibility"]
    assert visibility["origin"].endswith("from visibility-planner 0.1.0")
    assert visibility["corners"] == "stop-and-turn"
    assert visibility["options"] == {"sides": 12, "fillet": False}
    assert methods["example:straight"]["corners"] == "none"


def test_the_example_plans_and_runs_like_a_builtin(example_site, tmp_path):
    world = _world(tmp_path)
    planned = _testbed(
        example_site, "plan", "world.toml", "--method", "example:visibility", "--json",
        cwd=tmp_path,
    )  # fmt: skip
    assert planned.returncode == 0, planned.stderr
    document = json.loads(planned.stdout)
    assert document["method"] == "example:visibility" and document["status"] == "found"
    assert {segment["type"] for segment in document["segments"]} == {"line"}
    exact = planner.plan(load_scenario(world).problem(0.12), "exact")
    assert document["length"] >= exact.length

    driven = _testbed(
        example_site, "run", "world.toml", "-m", "example:visibility", "--out", "run.json",
        cwd=tmp_path,
    )  # fmt: skip
    assert driven.returncode == 0, driven.stderr
    result = json.loads((tmp_path / "run.json").read_text())
    assert result["status"] == "arrived" and result["contacts"] == []
    assert result["corners"] == "stop-and-turn" and result["plan_checked"]
    assert "(stop-and-turn corners)" in driven.stdout


def test_the_examples_options_come_from_the_scenario(example_site, tmp_path):
    _world(tmp_path, "example:visibility", "sides = 16\nfillet = true")
    driven = _testbed(example_site, "run", "world.toml", "--out", "run.json", cwd=tmp_path)
    assert driven.returncode == 0, driven.stderr
    result = json.loads((tmp_path / "run.json").read_text())
    assert result["status"] == "arrived" and result["corners"] == "filleted"
    _world(tmp_path, "example:visibility", "sides = 2")
    refused = _testbed(example_site, "plan", "world.toml", cwd=tmp_path)
    assert refused.returncode == ExitCode.BAD_INPUT
    assert refused.stderr == (
        "testbed: world.toml: planner.sides: must be an integer >= 3, got 2 "
        "(method 'example:visibility')\n"
    )


def test_the_example_compares_and_sweeps_like_a_builtin(example_site, tmp_path):
    compare = (
        '[compare]\ntargets = [[3.0, 0.0], [2.5, 1.2]]\nmethods = ["exact", "example:visibility"]'
    )
    _world(tmp_path, compare=compare)
    compared = _testbed(example_site, "compare", "world.toml", "--out", "cmp", cwd=tmp_path)
    assert compared.returncode == 0, compared.stderr
    with open(tmp_path / "cmp" / "comparison.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert [(row["target"], row["method"]) for row in rows] == [
        ("1", "exact"), ("1", "example:visibility"), ("2", "exact"), ("2", "example:visibility")
    ]  # fmt: skip
    for target in ("1", "2"):
        lengths = {r["method"]: float(r["path_length_m"]) for r in rows if r["target"] == target}
        assert lengths["exact"] <= lengths["example:visibility"]
    assert {row["status"] for row in rows} == {"arrived"}

    swept = _testbed(
        example_site, "sweep", "world.toml", "--method", "exact", "example:visibility",
        "example:straight", "--out", "runs.jsonl", "--workers", "1", "--no-progress",
        cwd=tmp_path,
    )  # fmt: skip
    assert swept.returncode == 0, swept.stderr
    lines = [json.loads(line) for line in (tmp_path / "runs.jsonl").read_text().splitlines()]
    status = {line["method"]: line["status"] for line in lines}
    assert status == {
        "exact": "arrived",
        "example:visibility": "arrived",
        "example:straight": "no_path",
    }


# --- plans refused before they are driven ---------------------------------------------------

BAD_SOURCE = """
    import planner

    def _line(*points):
        return planner.Trajectory([planner.Line(a, b) for a, b in zip(points, points[1:])])

    def offset(problem):
        return _line((0.3, 0.3), problem.goal)

    def short(problem):
        return _line(problem.start, (2.0, 0.6))

    def corner(problem):
        return _line(problem.start, (1.5, 0.45), problem.goal)

    def _through(problem):
        return _line(problem.start, (1.5, 1.0), problem.goal)

    THROUGH = planner.Method(_through, corners="stop-and-turn")

    def raises(problem):
        raise ZeroDivisionError("division by zero")
"""
BAD = {
    "bad:offset": ("bad_planners:offset", "starts at [0.3, 0.3], 0.424 m from the start [0, 0]"),
    "bad:short": ("bad_planners:short", "ends 1.17 m from the goal, beyond the tolerance 0.05 m"),
    "bad:corner": ("bad_planners:corner", "corner of 0.583 rad between segments 0 and 1"),
    "bad:through": ("bad_planners:THROUGH", "segment 0 (line) enters obstacles[0] by"),
}


@pytest.fixture
def bad_plugins(tmp_path):
    entry_points = {name: value for name, (value, _) in BAD.items()}
    entry_points["bad:raises"] = "bad_planners:raises"
    folder = write_distribution(tmp_path / "site", "bad_planners", BAD_SOURCE, entry_points)
    with plugins_on_path(folder):
        yield


@pytest.mark.parametrize("method", sorted(BAD))
def test_a_bad_plan_is_refused_on_the_command_line_in_one_line(
    bad_plugins, tmp_path, capsys, method
):
    world = _world(tmp_path)
    out = tmp_path / "run.json"
    assert main(["run", str(world), "--method", method, "--out", str(out)]) == ExitCode.BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"testbed: {world}: plan of method {method!r} refused: {BAD[method][1]}")
    assert not out.exists()


def test_a_plugin_that_raises_is_one_line_naming_it(bad_plugins, tmp_path, capsys):
    world = _world(tmp_path)
    assert main(["plan", str(world), "--method", "bad:raises"]) == ExitCode.BAD_INPUT
    assert capsys.readouterr().err == (
        "testbed: method 'bad:raises' raised ZeroDivisionError: division by zero\n"
    )


def test_a_plugins_unknown_scenario_option_names_the_file_and_key(bad_plugins, tmp_path):
    world = _world(tmp_path, "bad:offset", "colour = 1")
    with pytest.raises(ScenarioError, match=r"world\.toml: planner\.colour: unknown key"):
        load_scenario(world)


HAND_MADE = {
    "elsewhere": (Trajectory([Line((1.0, 1.0), (3.0, 0.0))]), "starts at [1, 1]"),
    "short": (Trajectory([Line((0.0, 0.0), (1.0, -0.6))]), "ends 2.09 m from the goal"),
    "through": (Trajectory([Line((0.0, 0.0), (3.0, 0.0))]), "segment 0 (line) enters obstacles[1]"),
    "corner": (
        Trajectory([Line((0.0, 0.0), (1.5, -0.6)), Line((1.5, -0.6), (3.0, 0.0))]),
        "corner of 0.761 rad between segments 0 and 1",
    ),
}


@pytest.mark.parametrize("kind", sorted(HAND_MADE))
def test_a_bad_hand_made_plan_is_refused_by_run(tmp_path, kind):
    trajectory, problem = HAND_MADE[kind]
    scenario = load_scenario(_world(tmp_path))
    with pytest.raises(PlanRefusedError) as caught:
        run(scenario, plan=trajectory)
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith(f"{scenario.path}: plan of method 'hand-made' refused: {problem}")


def test_declared_corners_are_driven_stop_turn_go(tmp_path):
    scenario = load_scenario(_world(tmp_path))
    vertex = (1.5, -0.6)
    trajectory, _ = HAND_MADE["corner"]
    turn = trajectory.g1_gaps()[0][1]
    log = StepLog()
    result = run(scenario, plan=trajectory, corners="stop-and-turn", observers=[log])
    assert result.status == "arrived" and result.contacts == ()
    assert result.corners == "stop-and-turn"
    assert result.max_cross_track_error < 0.01
    # The physics: the robot turns by the corner's angle while it stands at the vertex.
    at_vertex = [(o.state, c) for o, c in log.steps if math.dist(o.state.position, vertex) < 0.01]
    assert at_vertex
    turned = max(s.heading for s, _ in at_vertex) - min(s.heading for s, _ in at_vertex)
    assert turned == pytest.approx(turn, abs=0.1)
    spinning = [s for s, command in at_vertex if command.left * command.right < 0]
    assert len(spinning) > 10  # wheels turning opposite ways: a turn in place


# --- OMPL's planners driven ------------------------------------------------------------------

needs_ompl = pytest.mark.skipif(
    importlib.util.find_spec("ompl") is None,
    reason="the ompl package is not installed: pip install '.[ompl]'",
)


@needs_ompl
@pytest.mark.parametrize("method", [m for m in planner.methods() if m.startswith("ompl:")])
def test_each_ompl_planner_drives_a_paper_scenario_clean(method):
    scenario = load_scenario(PAPER / "shortest_path.toml")
    problem = scenario.problem(scenario.robot_radius())
    plan = planner.plan(problem, method, time_limit=0.2, seed=2)
    result = run(scenario, plan=plan)
    assert result.status == "arrived" and result.contacts == ()
    assert result.corners == "stop-and-turn"
    assert result.min_clearance > 0
    assert result.arrival_time == pytest.approx(result.ideal_time, rel=0.03)
    rounded = run(scenario, plan=planner.plan(problem, method, time_limit=0.2, fillet=True))
    assert rounded.status == "arrived" and rounded.corners == "filleted"
    assert rounded.contacts == ()
