"""Scenario validation: a corpus of malformed files, each refused with one exact line."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import planner
from sim.cli import main
from sim.core.robot import DEFAULT_URDF, load_robot_geometry
from sim.core.scenario import (
    FIELDS,
    ScenarioError,
    load_scenario,
    parse_scenario,
)

VALID = """\
name = "corpus"

[robot]
start = [0.0, 0.0]
heading = 0.0
speed = 0.5

[goal]
position = [4.0, 0.0]
tolerance = 0.05

[planner]
method = "exact"
clearance = 0.02

[[obstacles]]
center = [2.0, 0.0]
radius = 0.5

[[obstacles]]
center = [2.0, 1.5]
radius = 0.3

[sim]
timestep = 0.004
max_time = 60.0
"""

COMPARE = """
[compare]
targets = [[4.0, 0.0], [4.0, 1.0]]
"""


def edited(old: str, new: str, base: str = VALID) -> str:
    """`base` with `old` replaced once by `new`; fails loudly if `old` is not there."""
    assert base.count(old) == 1, old
    return base.replace(old, new)


# (case id, file text, the one line expected after "testbed: ")
MALFORMED: list[tuple[str, str, str]] = [
    ("toml-syntax", edited("start = [0.0, 0.0]", "start = [0.0, 0.0"),
     "world.toml: line 5, column 1: invalid TOML: Unclosed array"),
    ("toml-duplicate-key", edited("heading = 0.0", "heading = 0.0\nheading = 1.0"),
     "world.toml: line 6, column 14: invalid TOML: Cannot overwrite a value"),
    ("unknown-top-key", edited('name = "corpus"', 'nmae = "corpus"'),
     'world.toml: nmae: unknown key (did you mean "name"?)'),
    ("unknown-section", edited("[sim]", "[Sim]"),
     'world.toml: Sim: unknown key (did you mean "sim"?)'),
    ("unknown-robot-key", edited("speed = 0.5", "sped = 0.5"),
     'world.toml: robot.sped: unknown key (did you mean "speed"?)'),
    ("unknown-key-no-match", edited("speed = 0.5", 'colour = "red"'),
     "world.toml: robot.colour: unknown key; known keys: start, heading, speed, accel, "
     "model, urdf, radius, regulate, max_urdf_mb"),
    ("unknown-obstacle-key", edited("radius = 0.3", "radus = 0.3"),
     'world.toml: obstacles[1].radus: unknown key (did you mean "radius"?)'),
    ("missing-start", edited("start = [0.0, 0.0]\n", ""),
     "world.toml: robot.start: missing required key"),
    ("missing-goal-table", edited("[goal]\nposition = [4.0, 0.0]\ntolerance = 0.05\n", ""),
     "world.toml: goal.position: missing required key"),
    ("missing-obstacle-radius", edited("radius = 0.5\n", ""),
     "world.toml: obstacles[0].radius: missing required key"),
    ("robot-not-a-table", edited('name = "corpus"', 'name = "corpus"\nrobot = 3', edited(
        "[robot]\nstart = [0.0, 0.0]\nheading = 0.0\nspeed = 0.5\n", "")),
     "world.toml: robot: must be a table, got 3"),
    ("obstacles-single-table", edited(
        "[[obstacles]]\ncenter = [2.0, 0.0]\nradius = 0.5\n\n"
        "[[obstacles]]\ncenter = [2.0, 1.5]\nradius = 0.3\n",
        "[obstacles]\ncenter = [2.0, 0.0]\nradius = 0.5\n"),
     "world.toml: obstacles: must be an array of tables [[obstacles]], got a table"),
    ("point-three-numbers", edited("start = [0.0, 0.0]", "start = [0.0, 0.0, 0.0]"),
     "world.toml: robot.start: must be a point [x, y] of 2 numbers, got [0.0, 0.0, 0.0]"),
    ("point-one-number", edited("position = [4.0, 0.0]", "position = [4.0]"),
     "world.toml: goal.position: must be a point [x, y] of 2 numbers, got [4.0]"),
    ("point-not-a-list", edited("start = [0.0, 0.0]", "start = 5"),
     "world.toml: robot.start: must be a point [x, y] of 2 numbers, got 5"),
    ("point-string-item", edited("center = [2.0, 1.5]", 'center = [2.0, "1.5"]'),
     'world.toml: obstacles[1].center[1]: must be a number, got "1.5"'),
    ("point-nan", edited("position = [4.0, 0.0]", "position = [nan, 0.0]"),
     "world.toml: goal.position[0]: must be finite, got nan"),
    ("speed-negative", edited("speed = 0.5", "speed = -0.5"),
     "world.toml: robot.speed: must be > 0, got -0.5"),
    ("speed-zero", edited("speed = 0.5", "speed = 0"),
     "world.toml: robot.speed: must be > 0, got 0"),
    ("speed-string", edited("speed = 0.5", 'speed = "fast"'),
     'world.toml: robot.speed: must be a number, got "fast"'),
    ("speed-bool", edited("speed = 0.5", "speed = true"),
     "world.toml: robot.speed: must be a number, got true"),
    ("speed-huge-integer", edited("speed = 0.5", "speed = 1" + "0" * 400),
     "world.toml: robot.speed: must be finite, got 1" + "0" * 400),
    ("speed-nan", edited("speed = 0.5", "speed = nan"),
     "world.toml: robot.speed: must be finite, got nan"),
    ("heading-inf", edited("heading = 0.0", "heading = inf"),
     "world.toml: robot.heading: must be finite, got inf"),
    ("tolerance-minus-inf", edited("tolerance = 0.05", "tolerance = -inf"),
     "world.toml: goal.tolerance: must be finite, got -inf"),
    ("accel-negative", edited("speed = 0.5", "speed = 0.5\naccel = -1"),
     "world.toml: robot.accel: must be > 0, got -1"),
    ("radius-zero", edited("speed = 0.5", "speed = 0.5\nradius = 0.0"),
     "world.toml: robot.radius: must be > 0, got 0.0"),
    ("clearance-negative", edited("clearance = 0.02", "clearance = -0.01"),
     "world.toml: planner.clearance: must be >= 0, got -0.01"),
    ("turn-radius-negative", edited("clearance = 0.02", "clearance = 0.02\nturn_radius = -0.3"),
     "world.toml: planner.turn_radius: must be > 0, got -0.3"),
    ("resolution-zero", edited("clearance = 0.02", "clearance = 0.02\nresolution = 0"),
     "world.toml: planner.resolution: must be >= 0.0005 and <= 0.05, got 0"),
    ("resolution-too-coarse", edited("clearance = 0.02", "clearance = 0.02\nresolution = 10"),
     "world.toml: planner.resolution: must be >= 0.0005 and <= 0.05, got 10"),
    ("obstacle-radius-negative", edited("radius = 0.3", "radius = -0.2"),
     "world.toml: obstacles[1].radius: must be > 0, got -0.2"),
    ("obstacle-height-zero", edited("radius = 0.3", "radius = 0.3\nheight = 0"),
     "world.toml: obstacles[1].height: must be > 0, got 0"),
    ("timestep-zero", edited("timestep = 0.004", "timestep = 0"),
     "world.toml: sim.timestep: must be > 0 and <= 0.02, got 0"),
    ("timestep-too-long", edited("timestep = 0.004", "timestep = 0.5"),
     "world.toml: sim.timestep: must be > 0 and <= 0.02, got 0.5"),
    ("max-time-string", edited("max_time = 60.0", 'max_time = "60 s"'),
     'world.toml: sim.max_time: must be a number, got "60 s"'),
    ("method-unknown", edited('method = "exact"', 'method = "astar"'),
     'world.toml: planner.method: unknown method "astar"; choose one of "tangent-graph", '
     '"shortest-distance", "exact" or a method \'testbed methods\' lists'),
    ("method-typo", edited('method = "exact"', 'method = "tangent_graph"'),
     'world.toml: planner.method: unknown method "tangent_graph" (did you mean '
     '"tangent-graph"?); choose one of "tangent-graph", "shortest-distance", "exact" or a '
     'method \'testbed methods\' lists'),
    ("method-not-a-string", edited('method = "exact"', "method = 3"),
     'world.toml: planner.method: unknown method 3; choose one of "tangent-graph", '
     '"shortest-distance", "exact" or a method \'testbed methods\' lists'),
    ("name-empty", edited('name = "corpus"', 'name = ""'),
     'world.toml: name: must be a non-empty string, got ""'),
    ("name-number", edited('name = "corpus"', "name = 42"),
     "world.toml: name: must be a non-empty string, got 42"),
    ("urdf-missing", edited("speed = 0.5", 'speed = 0.5\nurdf = "robots/none.urdf"'),
     'world.toml: robot.urdf: file not found: "robots/none.urdf"'),
    ("start-in-obstacle", edited("start = [0.0, 0.0]", "start = [2.3, 0.0]"),
     "world.toml: robot.start: lies 0.32 m inside obstacles[0] (center [2.0, 0.0], "
     "inflated radius 0.62 m)"),
    ("goal-in-obstacle", edited("position = [4.0, 0.0]", "position = [2.0, 1.6]"),
     "world.toml: goal.position: lies 0.32 m inside obstacles[1] (center [2.0, 1.5], "
     "inflated radius 0.42 m)"),
    ("start-in-obstacle-with-radius", edited(
        "start = [0.0, 0.0]", "start = [1.4, 0.0]\nradius = 0.2"),
     "world.toml: robot.start: lies 0.12 m inside obstacles[0] (center [2.0, 0.0], "
     "inflated radius 0.72 m)"),
    ("compare-target-in-obstacle", VALID + COMPARE.replace("[4.0, 1.0]", "[2.0, 1.4]"),
     "world.toml: compare.targets[1]: lies 0.32 m inside obstacles[1] (center [2.0, 1.5], "
     "inflated radius 0.42 m)"),
    ("compare-targets-missing", VALID + "\n[compare]\nmethods = [\"exact\"]\n",
     "world.toml: compare.targets: missing required key"),
    ("compare-targets-empty", VALID + "\n[compare]\ntargets = []\n",
     "world.toml: compare.targets: must be a non-empty list of points [x, y], got []"),
    ("compare-target-bad-point", VALID + COMPARE.replace("[4.0, 1.0]", "[4.0, 1.0, 2.0]"),
     "world.toml: compare.targets[1]: must be a point [x, y] of 2 numbers, "
     "got [4.0, 1.0, 2.0]"),
    ("compare-method-unknown", VALID + COMPARE + 'methods = ["exact", "rrt"]\n',
     'world.toml: compare.methods[1]: unknown method "rrt"; choose one of "tangent-graph", '
     '"shortest-distance", "exact" or a method \'testbed methods\' lists'),
    ("compare-method-twice", VALID + COMPARE + 'methods = ["exact", "exact"]\n',
     'world.toml: compare.methods[1]: "exact" is listed twice'),
]  # fmt: skip


def _run_plan(tmp_path: Path, capsys, text: str | bytes) -> tuple[int, str, str]:
    scenario = tmp_path / "world.toml"
    if isinstance(text, bytes):
        scenario.write_bytes(text)
    else:
        scenario.write_text(text)
    code = main(["plan", "world.toml", "--json", "--out", "plan.json"])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _assert_refused(tmp_path: Path, code: int, out: str, err: str, expected: str) -> None:
    assert err == f"testbed: {expected}\n"
    assert code == 2
    assert out == ""
    assert "Traceback" not in err
    # Nothing written: no plan, no temporary file beside it.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["world.toml"]


def test_corpus_is_large_and_distinct():
    assert len(MALFORMED) >= 25
    assert len({case for case, _, _ in MALFORMED}) == len(MALFORMED)
    assert len({text for _, text, _ in MALFORMED}) == len(MALFORMED)


@pytest.mark.parametrize(("text", "expected"), [c[1:] for c in MALFORMED],
                         ids=[c[0] for c in MALFORMED])  # fmt: skip
def test_malformed_scenario_is_refused_with_one_line(tmp_path, monkeypatch, capsys, text, expected):
    monkeypatch.chdir(tmp_path)
    code, out, err = _run_plan(tmp_path, capsys, text)
    _assert_refused(tmp_path, code, out, err, expected)


def test_missing_file(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code = main(["plan", "nowhere.toml", "--out", "plan.json"])
    assert (code, capsys.readouterr().err) == (2, "testbed: nowhere.toml: file not found\n")
    assert list(tmp_path.iterdir()) == []


def test_directory_instead_of_file(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "world.toml").mkdir()
    code = main(["plan", "world.toml"])
    err = capsys.readouterr().err
    assert (code, err) == (2, "testbed: world.toml: is a directory, not a scenario file\n")


def test_not_utf8(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code, out, err = _run_plan(tmp_path, capsys, b'name = "caf\xe9"\n')
    expected = "world.toml: not UTF-8 text: invalid continuation byte"
    _assert_refused(tmp_path, code, out, err, expected)


def test_file_named_as_the_user_typed_it(tmp_path, monkeypatch, capsys):
    (tmp_path / "worlds").mkdir()
    (tmp_path / "worlds" / "w.toml").write_text(edited("speed = 0.5", "speed = -1"))
    monkeypatch.chdir(tmp_path)
    assert main(["plan", "worlds/w.toml"]) == 2
    assert capsys.readouterr().err == "testbed: worlds/w.toml: robot.speed: must be > 0, got -1\n"


def test_unreadable_urdf_is_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "robot.urdf").write_text("<robot name='r'>")
    code, out, err = _run_plan(tmp_path, capsys, edited("speed = 0.5", 'urdf = "robot.urdf"'))
    assert code == 2 and out == ""
    assert err.startswith("testbed: world.toml: robot.urdf: cannot read the robot: ")
    assert err.count("\n") == 1
    assert not (tmp_path / "plan.json").exists()


def test_error_carries_file_field_and_reason():
    data = {"robot": {"start": [0, 0]}, "goal": {"position": [1, 0]}, "sim": {"timestep": -1}}
    with pytest.raises(ScenarioError) as caught:
        parse_scenario(data, "w.toml")
    error = caught.value
    expected = ("w.toml", "sim.timestep", "must be > 0 and <= 0.02, got -1")
    assert (error.file, error.field, error.reason) == expected
    assert isinstance(error, ValueError)


def test_valid_file_gets_every_default(tmp_path):
    (tmp_path / "minimal.toml").write_text("[robot]\nstart = [0, 0]\n[goal]\nposition = [1, 2]\n")
    scenario = load_scenario(tmp_path / "minimal.toml")
    assert scenario.name == "minimal"
    assert scenario.robot.start == (0.0, 0.0) and scenario.goal.position == (1.0, 2.0)
    assert scenario.robot.urdf == DEFAULT_URDF and scenario.robot.radius is None
    assert scenario.obstacles == () and scenario.compare is None
    assert scenario.sim.timestep == pytest.approx(1 / 240)
    defaults = {f.name: f.default_value for f in FIELDS if not f.required}
    assert scenario.robot.speed == defaults["robot.speed"] == 0.5
    assert scenario.planner.method == "exact"
    assert (
        scenario.planner.turn_radius == planner.method_options("shortest-distance")["turn_radius"]
    )
    assert isinstance(scenario.robot.start[0], float)


def test_robot_radius_and_inflation(tmp_path):
    path = tmp_path / "w.toml"
    path.write_text(VALID)
    scenario = load_scenario(path)
    footprint = load_robot_geometry(DEFAULT_URDF).footprint_radius
    assert scenario.robot_radius() == footprint
    problem = scenario.problem(scenario.robot_radius())
    assert problem.inflation == pytest.approx(footprint + 0.02)
    assert [d.radius for d in problem.obstacles] == [0.5, 0.3]

    path.write_text(edited("speed = 0.5", "speed = 0.5\nradius = 0.25"))
    assert load_scenario(path).robot_radius() == 0.25


def test_urdf_is_resolved_from_the_scenario_folder(tmp_path, monkeypatch):
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "bot.urdf").write_bytes(DEFAULT_URDF.read_bytes())
    (tmp_path / "w.toml").write_text(edited("speed = 0.5", 'urdf = "robots/bot.urdf"'))
    monkeypatch.chdir(Path(__file__).parent)
    scenario = load_scenario(tmp_path / "w.toml")
    assert scenario.robot.urdf == tmp_path / "robots" / "bot.urdf"
    assert scenario.robot_radius() == pytest.approx(
        load_robot_geometry(DEFAULT_URDF).footprint_radius
    )


def test_compare_section(tmp_path):
    (tmp_path / "w.toml").write_text(VALID + COMPARE)
    scenario = load_scenario(tmp_path / "w.toml")
    assert scenario.compare.targets == ((4.0, 0.0), (4.0, 1.0))
    assert scenario.compare.methods == planner.METHODS
    moved = scenario.with_goal(scenario.compare.targets[1])
    assert moved.goal.position == (4.0, 1.0) and moved.goal.tolerance == scenario.goal.tolerance
    assert scenario.goal.position == (4.0, 0.0)


def test_problem_refuses_a_goal_moved_into_an_obstacle(tmp_path):
    (tmp_path / "w.toml").write_text(VALID)
    scenario = load_scenario(tmp_path / "w.toml").with_goal((2.0, 0.1))
    with pytest.raises(ScenarioError, match=r"goal\.position: lies .* inside obstacles\[0\]"):
        scenario.problem(scenario.robot_radius())


def test_inline_tables_are_accepted(tmp_path):
    (tmp_path / "w.toml").write_text(
        "obstacles = [{ center = [2, 0], radius = 0.5 }, { center = [2, 1.5], radius = 0.3 }]\n"
        "robot = { start = [0, 0] }\n"
        "goal = { position = [4, 0] }\n"
    )
    assert [o.radius for o in load_scenario(tmp_path / "w.toml").obstacles] == [0.5, 0.3]


def test_every_field_has_a_documented_unit_or_none():
    for field in FIELDS:
        assert field.doc.endswith("."), field.name
        if field.kind in ("number", "point", "points"):
            assert field.unit, field.name
        if field.bound:
            assert field.kind in ("number", "integer")
    literal = [f for f in FIELDS if f.kind == "number" and isinstance(f.default_value, float)]
    assert all(math.isfinite(f.default_value) for f in literal)
    assert {f.name for f in literal} >= {"robot.speed", "sim.timestep", "obstacles[].height"}


# --- number bounds, on and next to every limit ----------------------------------------------------


def _bound_cases():
    """(field, value, accepted) on every limit of every bounded number, and one float beyond
    it on each side: an off-by-one bound shows only there."""
    for field in FIELDS:
        if field.kind not in ("number", "integer") or not field.bound:
            continue
        # The next value of an integer key is 1 away; of a number, the next float.
        beside = (lambda x, to: x + math.copysign(1, to)) if field.kind == "integer" else (
            math.nextafter
        )  # fmt: skip
        for operator, limit in _limits(field):
            text = f"{limit:g}"
            inward = math.inf if operator.startswith(">") else -math.inf
            cases = (
                ("on", limit, "=" in operator),
                ("inside", beside(limit, inward), True),
                ("outside", beside(limit, -inward), False),
            )
            for where, value, accepted in cases:
                case_id = f"{field.name} {operator} {text}: {where}"
                yield pytest.param(field, value, accepted, id=case_id)


def _limits(field) -> list[tuple[str, float]]:
    return [(op, float(limit)) for op, limit in map(str.split, field.bound.split(" and "))]


def _valid_number(field) -> float:
    """A value well inside the bounds of `field`: its lower limit + 1 or mid-range."""
    lower = [limit for op, limit in _limits(field) if op.startswith(">")]
    upper = [limit for op, limit in _limits(field) if op.startswith("<")]
    if lower and upper:
        return (lower[0] + upper[0]) / 2
    return lower[0] + 1.0 if lower else upper[0] - 1.0


def _with_value(field, value) -> dict:
    """The smallest valid scenario with `field` set to `value` (and any other key that its
    section requires set inside its bounds)."""
    obstacle = {"center": [5.0, 5.0], "radius": 0.2}
    data = {"robot": {"start": [0, 0]}, "goal": {"position": [1, 0]}, "obstacles": [obstacle]}
    table = obstacle if field.section == "obstacles" else data
    if field.section != "obstacles":
        for part in field.name.split(".")[:-1]:
            table = table.setdefault(part, {})
    for other in FIELDS:
        if other.section == field.section and other.required and other.kind == "number":
            table.setdefault(other.key, _valid_number(other))
    if field.name == "sensor.lidar.range_max":
        table["range_min"] = 0.0  # the range must stay above its minimum, whatever it is
    table[field.key] = value
    return data


@pytest.mark.parametrize(("field", "value", "accepted"), _bound_cases())
def test_every_bound_holds_exactly_at_its_limit(field, value, accepted):
    data = _with_value(field, value)
    if accepted:
        parse_scenario(data, "w.toml")
        return
    with pytest.raises(ScenarioError) as caught:
        parse_scenario(data, "w.toml")
    assert caught.value.field.startswith(field.name.rsplit(".", 1)[0].removesuffix("[]"))
    assert caught.value.field.endswith(f".{field.key}")
    assert caught.value.reason == f"must be {field.bound}, got {value}"


@pytest.mark.parametrize(
    ("bound", "accepted", "refused"),
    [
        ("> 1", [math.nextafter(1.0, 2.0), 5.0], [1.0, 0.5]),
        (">= 1", [1.0, 5.0], [math.nextafter(1.0, 0.0), -3.0]),
        ("< 1", [math.nextafter(1.0, 0.0), -5.0], [1.0, 1.5]),
        ("<= 1", [1.0, -5.0], [math.nextafter(1.0, 2.0), 3.0]),
    ],
)
def test_every_bound_operator_of_the_grammar_holds_at_its_limit(bound, accepted, refused):
    # No bundled field uses every operator (none has "< x"), so each is checked here on a
    # field made for the test, through the checker that reads the fields.
    from sim.core.fields import FieldError
    from sim.core.scenario.schema import KINDS, Comparison, Field, FieldKind, Limit

    operator, limit = bound.split()
    field = Field("sim", "probe", "number", 1.0, "", (Limit(Comparison(operator), int(limit)),))
    assert field.bound == bound
    check = KINDS[FieldKind.NUMBER].check
    for value in accepted:
        assert check(field, value, "sim.probe", Path(".")) == value
    for value in refused:
        with pytest.raises(FieldError, match=f"must be {bound}, got {value}"):
            check(field, value, "sim.probe", Path("."))
