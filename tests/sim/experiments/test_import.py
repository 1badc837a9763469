"""Gazebo SDF import: every cylinder of the BARN worlds, the BARN protocol and metric, refusals."""

from __future__ import annotations

import itertools
import re
import tomllib
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from sim.core.scenario import load_scenario
from sim.errors import InputFileError
from sim.experiments.worlds.barn import BarnProtocol
from sim.experiments.worlds.gazebo import SdfError, import_worlds, read_sdf
from tests import ROOT

BARN = ROOT / "tests" / "data" / "barn"
WORLDS = sorted(BARN.glob("world_*.world"))


def _state_cylinders(path):
    """(name, x, y, radius) of every cylinder, read with ElementTree from the <state> poses."""
    world = ElementTree.parse(path).getroot().find("world")
    radius = {
        m.get("name"): float(m.find("link/collision/geometry/cylinder/radius").text)
        for m in world.findall("model")
        if m.find("link/collision/geometry/cylinder") is not None
    }
    poses = {
        m.get("name"): [float(v) for v in m.find("pose").text.split()[:2]]
        for m in world.find("state").findall("model")
    }
    return [(name, *poses[name], r) for name, r in radius.items()]


@pytest.mark.parametrize("path", WORLDS, ids=lambda p: p.stem)
def test_every_barn_cylinder_is_imported_at_its_state_pose(path):
    expected = _state_cylinders(path)
    cylinders = read_sdf(path).cylinders
    assert len(cylinders) == len(expected) == len(re.findall("<cylinder>", path.read_text())) // 2
    assert [c.name for c in cylinders] == [name for name, *_ in expected]
    got = np.array([(*c.center, c.radius) for c in cylinders])
    assert np.array_equal(got, np.array([row[1:] for row in expected]))


def test_the_state_block_wins_over_the_model_pose(tmp_path):
    text = (BARN / "world_0.world").read_text()
    # Move unit_cylinder_0's own pose away; the state block still puts it at (-0.075, 0.075).
    moved = text.replace(
        "<pose frame=''>-0.075000 0.075000 0.000000 0.000000 0.000000 0.000000</pose>\n"
        "      <link name='link'>",
        "<pose frame=''>5 5 0 0 0 0</pose>\n      <link name='link'>",
        1,
    )
    assert moved != text
    (tmp_path / "w.world").write_text(moved)
    assert read_sdf(tmp_path / "w.world").cylinders[0].center == (-0.075, 0.075)


@pytest.mark.parametrize(("version", "lower"), [(2024, 2), (2022, 4)])
def test_the_barn_protocol_and_metric_match_the_challenge_formula(tmp_path, version, lower):
    written = import_worlds([str(BARN / "world_0.world")], tmp_path, barn=BarnProtocol(version))
    scenario = load_scenario(written[0])
    cells = np.load(BARN / "path_0.npy")
    points = [(-2.25, 3.0)] + [(0.15 * i - 0.075 - 4.5, 0.15 * j + 5.075) for i, j in cells]
    points.append((-2.25, 13.0))
    length = sum(np.hypot(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(points))
    assert scenario.metric.reference_length == pytest.approx(length, rel=1e-12)
    t_opt = length / 2.0
    # run.py's formula: the lower clip is 2 t_opt since 2024, 4 t_opt in 2022; the upper 8.
    for t in (1.0, 3 * t_opt, 5 * t_opt, 30 * t_opt):
        assert scenario.nav_metric("arrived", t) == pytest.approx(
            t_opt / np.clip(t, lower * t_opt, 8 * t_opt)
        )
    assert scenario.nav_metric("arrived", 0.1) == pytest.approx(1 / lower)
    assert scenario.nav_metric("collided", None) == 0.0
    assert (scenario.robot.start, scenario.goal.position) == ((-2.25, 3.0), (-2.25, 13.0))
    assert (scenario.goal.tolerance, scenario.sim.max_time, scenario.robot.heading) == (
        1.0, 100.0, 1.57)  # fmt: skip
    assert (scenario.robot.model, scenario.robot.speed, scenario.goal.rule) == (
        "jackal", 2.0, "barn")  # fmt: skip


def test_a_dynabarn_world_is_refused_and_nothing_is_written(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(SdfError, match=r"moving obstacles.*DynaBARN"):
        import_worlds([str(WORLDS[0]), str(BARN / "dynabarn_world_0.world")], out,
                      barn=BarnProtocol())  # fmt: skip
    assert not out.exists()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda t: t[: len(t) // 2], r"line \d+, column \d+: invalid XML"),
        (
            lambda t: t.replace("<radius>0.075000</radius>", "", 1),
            "model 'unit_cylinder_0': cylinder has no <radius>",
        ),
        (
            lambda t: t.replace("<cylinder>", "<box><size>1 1 1</size></box><!--", 1).replace(
                "</cylinder>", "-->", 1
            ),
            "model 'unit_cylinder_0': a <box> is not a cylinder",
        ),
    ],
    ids=["truncated", "no radius", "box"],
)
def test_a_malformed_world_is_one_line_naming_file_and_model(tmp_path, edit, message):
    bad = tmp_path / "world_0.world"
    bad.write_text(edit((BARN / "world_0.world").read_text()))
    (tmp_path / "path_0.npy").write_bytes((BARN / "path_0.npy").read_bytes())
    with pytest.raises(InputFileError, match=message) as caught:
        import_worlds([str(bad)], tmp_path / "out", barn=BarnProtocol())
    assert str(caught.value).startswith(str(bad)) and "\n" not in str(caught.value)
    assert not (tmp_path / "out").exists()


def test_boxes_are_covered_by_disks_on_request(tmp_path):
    sdf = tmp_path / "box.world"
    sdf.write_text(
        "<sdf version='1.6'><world name='w'><model name='wall'><static>1</static>"
        "<pose>1 2 0.5 0 0 0</pose><link name='l'><collision name='c'><geometry>"
        "<box><size>2 0.5 1</size></box></geometry></collision></link></model></world></sdf>"
    )
    with pytest.raises(SdfError, match="model 'wall': a <box>"):
        read_sdf(sdf)
    disks = read_sdf(sdf, cover=True).cylinders
    assert len(disks) == 4
    # Every corner of the box's footprint is inside some disk.
    for corner in [(0, 1.75), (2, 1.75), (0, 2.25), (2, 2.25)]:
        assert min(np.hypot(corner[0] - d.center[0], corner[1] - d.center[1]) - d.radius
                   for d in disks) <= 1e-12  # fmt: skip


def test_written_files_are_toml_of_every_cylinder(tmp_path):
    (written,) = import_worlds([str(WORLDS[0])], tmp_path, barn=BarnProtocol())
    data = tomllib.loads(written.read_text())
    assert len(data["obstacles"]) == len(read_sdf(WORLDS[0]).cylinders)


def test_every_barn_world_plans_and_drives_clean_with_exact_at_the_diffbot_s_speed(tmp_path):
    from sim.core.runner import run

    diffbot = {"robot.model": "diffbot", "robot.speed": 0.5}
    for path in import_worlds([str(p) for p in WORLDS], tmp_path, barn=BarnProtocol()):
        result = run(load_scenario(path, diffbot), "exact")
        assert (path.stem, result.status, result.contacts) == (path.stem, "arrived", ())
        assert 0 < result.nav_metric <= 0.5
