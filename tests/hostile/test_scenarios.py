"""Hostile scenario files and robots: too deep, too far, too fine, too large, or not a robot that
PyBullet takes. Each is refused in one line naming the file and the key, before it is
simulated, and none leaves a file behind."""

from __future__ import annotations

import pytest

from benchmarks._hostile import commented_urdf, scenario
from sim.cli import ExitCode
from sim.core.resources import megabytes
from sim.core.robot import DEFAULT_URDF
from tests.hostile.harness import assert_refused, in_process, snapshot

_URDF = DEFAULT_URDF.read_text()


def _robot(urdf: str, **robot) -> str:
    """A scenario whose robot is the URDF file `urdf` (beside it)."""
    return scenario(robot={"urdf": urdf, **robot})


# (case, the scenario's text, other files beside it, the command, what the refusal says)
REFUSED = [
    ("arrays-nested-3000-deep", "a = " + "[" * 3000 + "]" * 3000 + "\n", {}, "plan",
     r"world\.toml: invalid TOML: arrays or tables nested too deeply"),
    ("tables-nested-3000-deep", "a = " + "{b = " * 3000 + "1" + "}" * 3000 + "\n", {}, "plan",
     r"world\.toml: invalid TOML: arrays or tables nested too deeply"),
    ("a-start-1e300-away", scenario().replace("start = [0.0, 0.0]", "start = [1e300, 0.0]"), {},
     "run", r"world\.toml: robot\.start\[0\]: must be within ±1e9 m, got 1e\+300"),
    ("an-obstacle-1e10-away", scenario() + "[[obstacles]]\ncenter = [0, 1e10]\nradius = 1\n", {},
     "plan", r"obstacles\[0\]\.center\[1\]: must be within ±1e9 m"),
    ("walls-1e300-wide", scenario(field={"bounds": [-1e300, -1, 1e300, 1]}), {}, "plot",
     r"field\.bounds\[0\]: must be within ±1e9 m"),
    ("a-speed-of-400-digits", scenario(robot={"speed": 0}).replace("speed = 0", "speed = 1" +
     "0" * 400), {}, "run", r"robot\.speed: must be finite"),
    ("a-goal-100-km-away-run", scenario(100_000.0), {}, "run",
     r"planner\.max_reference_points: the path of 100000 m takes 2e\+07 DDA points .* more "
     r"than the limit of 1000000"),
    ("a-goal-100-km-away-plan", scenario(100_000.0), {}, "plan", r"planner\.max_reference_points"),
    ("a-timestep-of-1e-9", scenario(sim={"timestep": 1e-9}), {}, "run",
     r"world\.toml: sim\.max_steps: the ideal time 4\.5 s takes 4\.5e\+09 steps of sim\.timestep "
     r"1e-09 s, more than the limit of 1000000"),
    ("max-steps-zero", scenario(sim={"max_steps": 0}), {}, "run",
     r"sim\.max_steps: must be >= 1, got 0"),
    ("max-steps-a-fraction", scenario(sim={"max_steps": 2.5}), {}, "run",
     r"sim\.max_steps: must be an integer, got 2\.5"),
    ("max-steps-a-string", scenario(sim={"max_steps": "many"}), {}, "run",
     r"sim\.max_steps: must be an integer, got \"many\""),
    ("max-reference-points-true", scenario(planner={"max_reference_points": True}), {}, "plan",
     r"planner\.max_reference_points: must be an integer, got true"),
    ("max-urdf-mb-below-1", scenario(robot={"max_urdf_mb": 0.5}), {}, "plan",
     r"robot\.max_urdf_mb: must be >= 1, got 0\.5"),
    ("a-name-with-control-characters", 'name = "a\\nb\\u001b[2J"\n' + scenario(), {}, "plan",
     r"world\.toml: name: must not hold control characters, got \"a\\nb\\x1b\[2J\""),
    ("a-urdf-name-holding-a-nul", _robot("a\u0000b.urdf"), {}, "plan",
     r"robot\.urdf: must not hold control characters"),
    ("a-urdf-name-too-long", _robot("u" * 300 + ".urdf"), {}, "plan",
     r"robot\.urdf: not a file name: File name too long"),
    ("a-urdf-that-is-a-device", _robot("/dev/zero"), {}, "plan",
     r"robot\.urdf: not a regular file: \"/dev/zero\""),
    ("a-urdf-of-11-mb", _robot("big.urdf"), {"big.urdf": commented_urdf(megabytes(11))}, "plan",
     r"world\.toml: robot\.max_urdf_mb: the URDF .*big\.urdf holds 11 MB, beyond the limit of "
     r"10 MB"),
    ("a-urdf-that-is-not-xml", _robot("bad.urdf"), {"bad.urdf": "<robot><link"}, "plan",
     r"robot\.urdf: cannot read the robot: unclosed token"),
    ("a-urdf-of-a-billion-laughs", _robot("lol.urdf"), {"lol.urdf": (
        '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "lol">' + "".join(
            f'<!ENTITY {chr(98 + k)} "{("&" + chr(97 + k) + ";") * 10}">' for k in range(9))
        + ']><robot name="r">&j;</robot>')}, "plan",
     r"robot\.urdf: cannot read the robot: declares the entity .a.: line 1"),
    ("a-urdf-origin-at-infinity", _robot("inf.urdf"),
     {"inf.urdf": _URDF.replace('xyz="-0.05 0 -0.01"', 'xyz="inf 0 -0.01"', 1)}, "plan",
     r"joint 'battery_joint'\.origin: expected 3 finite numbers, got 'inf 0 -0\.01'"),
    ("a-urdf-pybullet-refuses", _robot("screw.urdf"),
     {"screw.urdf": _URDF.replace('type="fixed"', 'type="screw"', 1)}, "run",
     r"screw\.urdf: robot: PyBullet cannot load it: Cannot load URDF file\. \(Joint "
     r"battery_joint has unknown type: ?screw"),
    ("a-scenario-not-utf-8", b"name = \"\xff\"\n", {}, "plan", r"world\.toml: not UTF-8 text"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "files", "command", "message"), [c[1:] for c in REFUSED],
                         ids=[c[0] for c in REFUSED])  # fmt: skip
def test_a_hostile_scenario_is_refused_in_one_line(text, files, command, message, tmp_path,
                                                   monkeypatch, capsys):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    for name, content in {"world.toml": text, **files}.items():
        path = tmp_path / name
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
    before = snapshot(tmp_path)
    out = {"plan": ["--out", "plan.json"], "run": ["--out", "run.json"],
           "plot": ["--out", "plot.png"]}[command]  # fmt: skip
    outcome = in_process([command, "world.toml", *out], capsys)
    assert_refused(outcome, ExitCode.BAD_INPUT, message, before, tmp_path)


def test_a_urdf_with_a_9_mb_comment_is_read_in_one_linear_parse(tmp_path, monkeypatch, capsys):
    # 9 MB, under the 10 MB limit: expat scanned a comment this long again at each 64 kB
    # chunk ElementTree.parse fed it, in about a second; it is parsed in four chunks now.
    monkeypatch.chdir(tmp_path)
    (tmp_path / "long.urdf").write_bytes(commented_urdf(megabytes(9)))
    (tmp_path / "world.toml").write_text(_robot("long.urdf"))
    outcome = in_process(["plan", "world.toml"], capsys, traced=False)
    assert outcome.code == ExitCode.OK, outcome.stderr
    assert outcome.stdout.startswith("world: exact path of 2.000 m") and outcome.stderr == ""
