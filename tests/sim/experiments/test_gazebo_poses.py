"""Where the SDF importer puts each disk: model, link and collision poses composed, checked
against homogeneous transforms, rotated and mirrored worlds, and box and sphere covers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.experiments.worlds.gazebo import SdfError, read_sdf


def _pose(x=0.0, y=0.0, z=0.0, roll=0.0, pitch=0.0, yaw=0.0) -> str:
    return f"<pose>{x!r} {y!r} {z!r} {roll!r} {pitch!r} {yaw!r}</pose>"


def _model(name, shapes, model_pose="", link_pose="", links=None, static=True) -> str:
    """A model of one link (or `links`, each a (link pose, shapes) pair) whose collisions are
    `shapes`, each a (collision pose, geometry) pair."""
    links = links if links is not None else [(link_pose, shapes)]
    body = "".join(
        f"<link name='l{k}'>{pose}"
        + "".join(f"<collision name='c{j}'>{cp}<geometry>{g}</geometry></collision>"
                  for j, (cp, g) in enumerate(own))
        + "</link>"
        for k, (pose, own) in enumerate(links)
    )  # fmt: skip
    flag = "<static>1</static>" if static else ""
    return f"<model name='{name}'>{flag}{model_pose}{body}</model>"


def _world(tmp_path, *models, extra="") -> list:
    path = tmp_path / "w.world"
    path.write_text(f"<sdf version='1.6'><world name='w'>{extra}{''.join(models)}</world></sdf>")
    return path


def _cylinder(radius=0.25, length=1.5) -> str:
    return f"<cylinder><radius>{radius!r}</radius><length>{length!r}</length></cylinder>"


def _transform(x, y, yaw) -> np.ndarray:
    """The homogeneous 2-D transform of a pose."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])


# --- poses composed ----------------------------------------------------------------------------


POSES = [  # model, link, collision: (x, y, yaw)
    ((1.0, 2.0, 0.5), (0.3, -0.4, 1.1), (0.2, 0.7, -0.3)),
    ((-3.0, 0.5, math.pi / 2), (1.0, 0.0, 0.0), (0.0, 0.5, 0.0)),
    ((0.0, 0.0, -2.0), (0.0, 2.0, math.pi), (1.5, -1.0, 0.25)),
]


@pytest.mark.parametrize(("model", "link", "collision"), POSES)
def test_a_collision_s_centre_is_its_three_poses_composed(tmp_path, model, link, collision):
    path = _world(tmp_path, _model(
        "m", [(_pose(collision[0], collision[1], 0.3, yaw=collision[2]), _cylinder())],
        _pose(model[0], model[1], 0.1, yaw=model[2]), _pose(link[0], link[1], 0.2, yaw=link[2]),
    ))  # fmt: skip
    (cylinder,) = read_sdf(path).cylinders
    centre = _transform(*model) @ _transform(*link) @ _transform(*collision) @ [0, 0, 1]
    assert cylinder.center == pytest.approx(tuple(centre[:2]), abs=1e-12)
    assert (cylinder.radius, cylinder.height, cylinder.name) == (0.25, 1.5, "m")


def test_a_yawed_model_turns_its_link_offset_counterclockwise(tmp_path):
    # A quarter turn takes the link's +x offset to +y, and its +y offset to -x.
    path = _world(tmp_path, _model("m", [], links=[
        (_pose(2.0, 0.0), [("", _cylinder())]), (_pose(0.0, 3.0), [("", _cylinder())]),
    ], model_pose=_pose(10.0, 20.0, yaw=math.pi / 2)))  # fmt: skip
    first, second = read_sdf(path).cylinders
    assert first.center == pytest.approx((10.0, 22.0), abs=1e-12)
    assert second.center == pytest.approx((7.0, 20.0), abs=1e-12)


def _rotated(points, quarter_turns):
    angle = quarter_turns * math.pi / 2
    c, s = math.cos(angle), math.sin(angle)
    return [(c * x - s * y, s * x + c * y) for x, y in points]


@pytest.mark.parametrize("quarter_turns", [1, 2, 3])
def test_a_world_turned_about_the_origin_turns_every_centre(tmp_path, quarter_turns):
    def world(turn):
        models = []
        for k, (model, link, collision) in enumerate(POSES):
            (x, y), yaw = _rotated([model[:2]], turn)[0], model[2] + turn * math.pi / 2
            models.append(_model(
                f"m{k}", [(_pose(collision[0], collision[1], yaw=collision[2]), _cylinder())],
                _pose(x, y, yaw=yaw), _pose(link[0], link[1], yaw=link[2]),
            ))  # fmt: skip
        folder = tmp_path / str(turn)
        folder.mkdir()
        return [c.center for c in read_sdf(_world(folder, *models)).cylinders]

    assert np.allclose(world(quarter_turns), _rotated(world(0), quarter_turns), rtol=0, atol=1e-12)


def test_a_world_mirrored_in_the_x_axis_mirrors_every_centre(tmp_path):
    def world(sign):
        models = [
            _model(f"m{k}", [(_pose(c[0], sign * c[1], yaw=sign * c[2]), _cylinder())],
                   _pose(m[0], sign * m[1], yaw=sign * m[2]),
                   _pose(lk[0], sign * lk[1], yaw=sign * lk[2]))
            for k, (m, lk, c) in enumerate(POSES)
        ]  # fmt: skip
        folder = tmp_path / str(sign)
        folder.mkdir()
        return [c.center for c in read_sdf(_world(folder, *models)).cylinders]

    assert np.allclose(world(-1), [(x, -y) for x, y in world(1)], rtol=0, atol=1e-12)


def test_a_state_pose_replaces_the_model_s_and_the_links_still_follow(tmp_path):
    state = (
        "<state world_name='w'><model name='m'>" + _pose(5.0, 5.0, yaw=math.pi) + "</model>"
        "<model name='n'><link name='l0'/></model></state>"
    )
    path = _world(
        tmp_path,
        _model("m", [("", _cylinder())], _pose(1.0, 1.0), _pose(1.0, 0.5)),
        _model("n", [("", _cylinder())], _pose(-1.0, 2.0), _pose(0.5, 0.0)),
        extra=state,
    )
    first, second = read_sdf(path).cylinders
    assert first.center == pytest.approx((4.0, 4.5), abs=1e-12)
    # A state entry without a pose leaves the model's own.
    assert second.center == pytest.approx((-0.5, 2.0), abs=1e-12)


def test_every_link_and_collision_is_a_disk_in_file_order(tmp_path):
    path = _world(tmp_path, _model("m", [], links=[
        (_pose(1.0), [("", _cylinder(0.1, 1.0)), (_pose(0.0, 1.0), _cylinder(0.2, 2.0))]),
        (_pose(2.0), [("", _cylinder(0.3, 3.0))]),
    ]), _model("n", [("", _cylinder(0.4, 4.0))], _pose(0.0, -1.0)))  # fmt: skip
    got = [(c.name, *c.center, c.radius, c.height) for c in read_sdf(path).cylinders]
    assert got == [("m", 1.0, 0.0, 0.1, 1.0), ("m", 1.0, 1.0, 0.2, 2.0),
                   ("m", 2.0, 0.0, 0.3, 3.0), ("n", 0.0, -1.0, 0.4, 4.0)]  # fmt: skip


# --- upright, or refused -----------------------------------------------------------------------


@pytest.mark.parametrize("tilt", [1e-6, -1e-6, 0.0])
@pytest.mark.parametrize("axis", ["roll", "pitch"])
def test_a_cylinder_tilted_within_the_tolerance_stands(tmp_path, axis, tilt):
    pose = _pose(1.0, 2.0, **{axis: tilt})
    (cylinder,) = read_sdf(_world(tmp_path, _model("m", [(pose, _cylinder())]))).cylinders
    assert cylinder.center == (1.0, 2.0)


@pytest.mark.parametrize("axis", ["roll", "pitch"])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_tilts_within_the_tolerance_add_up_along_the_frames(tmp_path, axis, sign):
    # The model, the link and the collision each lean 0.4e-6 rad, within the tolerance;
    # together, 1.2e-6 rad, beyond it. With the collision leaning back, 0.4e-6 rad.
    lean, back = _pose(**{axis: sign * 0.4e-6}), _pose(**{axis: -sign * 0.4e-6})
    with pytest.raises(SdfError, match="model 'm': a tilted cylinder"):
        read_sdf(_world(tmp_path, _model("m", [(lean, _cylinder())], lean, lean)))
    model = _model("m", [(back, _cylinder())], lean, lean)
    (cylinder,) = read_sdf(_world(tmp_path, model)).cylinders
    assert cylinder.center == (0.0, 0.0)


@pytest.mark.parametrize("tilt", [1.0000001e-6, -1.0000001e-6, 0.3])
@pytest.mark.parametrize("axis", ["roll", "pitch"])
@pytest.mark.parametrize("part", ["model", "link", "collision"])
def test_a_cylinder_tilted_beyond_it_is_refused_whichever_pose_tilts(tmp_path, axis, tilt, part):
    tilted = _pose(**{axis: tilt})
    poses = {"model_pose": "", "link_pose": "", "collision": ""} | {
        "model_pose" if part == "model" else "link_pose" if part == "link" else "collision":
        tilted
    }  # fmt: skip
    model = _model("m", [(poses["collision"], _cylinder())], poses["model_pose"],
                   poses["link_pose"])  # fmt: skip
    with pytest.raises(SdfError, match="model 'm': a tilted cylinder"):
        read_sdf(_world(tmp_path, model))


def test_a_plane_is_no_obstacle_and_scenery_may_be_included(tmp_path):
    scenery = ("<include><uri>model://ground_plane</uri></include>"
               "<include><uri> model://sun </uri></include>")  # fmt: skip
    plane = "<plane><normal>0 0 1</normal><size>100 100</size></plane>"
    path = _world(tmp_path, _model("g", [("", plane)]), _model("m", [("", _cylinder())]),
                  extra=scenery)  # fmt: skip
    assert [c.name for c in read_sdf(path).cylinders] == ["m"]
    other = _world(tmp_path, extra="<include><uri>model://box</uri></include>")
    with pytest.raises(SdfError, match="include 'model://box'"):
        read_sdf(other)


@pytest.mark.parametrize(
    ("geometry", "message"),
    [
        ("", "must hold one <geometry> shape"),
        (_cylinder() + _cylinder(), "must hold one <geometry> shape"),
        ("<cylinder><radius>0</radius><length>1</length></cylinder>", "radius> must be > 0"),
        ("<cylinder><radius>1</radius><length>-1</length></cylinder>", "length> must be > 0"),
        ("<cylinder><length>1</length></cylinder>", "cylinder has no <radius>"),
        ("<sphere><radius>1</radius></sphere>", "a <sphere> is not a cylinder (--cover"),
    ],
)
def test_a_shape_that_is_not_an_upright_cylinder_is_refused(tmp_path, geometry, message):
    with pytest.raises(SdfError, match=message.replace("(", r"\(")):
        read_sdf(_world(tmp_path, _model("m", [("", geometry)])))


# --- covers of boxes and spheres ---------------------------------------------------------------


def _box(sx, sy, sz=1.0) -> str:
    return f"<box><size>{sx!r} {sy!r} {sz!r}</size></box>"


def _footprint(x, y, yaw, sx, sy, steps=40):
    """Points on the edge of a box's footprint, and its centre."""
    along = np.linspace(-0.5, 0.5, steps)
    local = [(a * sx, b * sy) for a in along for b in (-0.5, 0.5)]
    local += [(a * sx, b * sy) for b in along for a in (-0.5, 0.5)]
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * u - s * v, y + s * u + c * v) for u, v in local]


@pytest.mark.parametrize(
    ("sx", "sy", "yaw", "cells"),
    [(2.0, 0.5, 0.0, 4), (0.5, 2.0, 0.0, 4), (2.0, 0.5, 0.7, 4), (0.6, 2.0, -1.2, 4),
     (1.0, 1.0, 0.3, 1), (3.0, 1.0, 0.0, 3), (3.0 + 1e-10, 1.0, 0.0, 3),
     (3.0 + 1e-6, 1.0, 0.0, 4), (1.0, 2.5, 2.0, 3)],
)  # fmt: skip
def test_a_box_is_covered_by_a_row_of_equal_cells_circumscribed(tmp_path, sx, sy, yaw, cells):
    model = _model("b", [(_pose(0.4, -0.2, yaw=0.1), _box(sx, sy, 0.75))],
                   _pose(1.0, 2.0, 5.0, yaw=yaw - 0.1))  # fmt: skip
    disks = read_sdf(_world(tmp_path, model), cover=True).cylinders
    long, short = max(sx, sy), min(sx, sy)
    assert len(disks) == cells
    assert all(d.radius == pytest.approx(math.hypot(long / cells, short) / 2) for d in disks)
    assert all(d.height == 0.75 for d in disks)
    # The box's centre: the model's pose, then the collision's offset turned by its yaw.
    cx = 1.0 + math.cos(yaw - 0.1) * 0.4 + math.sin(yaw - 0.1) * 0.2
    cy = 2.0 + math.sin(yaw - 0.1) * 0.4 - math.cos(yaw - 0.1) * 0.2
    centres = np.array([d.center for d in disks])
    assert centres.mean(axis=0) == pytest.approx((cx, cy), abs=1e-12)
    # Along the long side, one cell's length apart, in a row.
    axis = np.array([math.cos(yaw), math.sin(yaw)]) if sx >= sy else np.array(
        [-math.sin(yaw), math.cos(yaw)])  # fmt: skip
    steps = np.diff(centres, axis=0)
    assert np.allclose(steps, axis * long / cells, atol=1e-12)
    for point in _footprint(cx, cy, yaw, sx, sy):
        gaps = [math.dist(point, d.center) - d.radius for d in disks]
        assert min(gaps) <= 1e-12


@pytest.mark.parametrize(
    ("z", "radius", "disks"), [(0.0, 0.5, 1), (-0.4, 0.5, 1), (-0.5, 0.5, 0), (-1.0, 0.5, 0)]
)
def test_a_sphere_is_its_radius_s_disk_as_high_as_its_top(tmp_path, z, radius, disks):
    sphere = f"<sphere><radius>{radius!r}</radius></sphere>"
    model = _model("s", [(_pose(0.0, 1.0, 0.25), sphere)], _pose(2.0, 0.0, z - 0.25, yaw=1.0))
    got = read_sdf(_world(tmp_path, model), cover=True).cylinders
    assert len(got) == disks
    if disks:
        (disk,) = got
        assert disk.center == pytest.approx((2.0 - math.sin(1.0), math.cos(1.0)), abs=1e-12)
        assert (disk.radius, disk.height) == (radius, pytest.approx(z + radius))


@pytest.mark.parametrize(
    ("geometry", "pose", "message"),
    [
        ("<box/>", "", "box has no <size>"),
        (_box(1.0, 0.0), "", "box <size> must be > 0"),
        (_box(1.0, 1.0, -1.0), "", "box <size> must be > 0"),
        (_box(1.0, 1.0), _pose(pitch=0.1), "a tilted box cannot be covered"),
        ("<mesh><uri>x</uri></mesh>", "", r"a <mesh> is not a cylinder$"),
        ("<ball><size>1 1 1</size></ball>", "", r"a <ball> is not a cylinder$"),
        ("<capsule><radius>1</radius></capsule>", "", r"a <capsule> is not a cylinder$"),
        ("<torus><radius>1</radius></torus>", "", r"a <torus> is not a cylinder$"),
    ],
)
def test_a_box_that_cannot_be_covered_is_refused(tmp_path, geometry, pose, message):
    with pytest.raises(SdfError, match=message):
        read_sdf(_world(tmp_path, _model("m", [(pose, geometry)])), cover=True)


@pytest.mark.parametrize(
    ("model_pose", "link_pose", "geometry", "cover"),
    [
        # Rolled and rolled back: an upright cylinder whose link sits 1 m up the rolled
        # model's z axis, so sin(0.5) m off the model's y, not on it.
        (_pose(roll=0.5), _pose(z=1.0, roll=-0.5), _cylinder(), False),
        # A half turn between two rolls adds them instead: the cylinder leans 1 rad.
        (_pose(roll=0.5), _pose(yaw=math.pi, roll=-0.5), _cylinder(), False),
        (_pose(pitch=0.3), _pose(x=1.0, pitch=-0.3), _box(1.0, 1.0), True),
        (_pose(roll=0.4), _pose(z=2.0), "<sphere><radius>0.5</radius></sphere>", True),
    ],
)
def test_a_collision_under_a_tilted_frame_is_refused_not_misplaced(
    tmp_path, model_pose, link_pose, geometry, cover
):
    model = _model("m", [("", geometry)], model_pose, link_pose)
    with pytest.raises(SdfError, match=r"model 'm': .*tilted"):
        read_sdf(_world(tmp_path, model), cover=cover)


def test_a_plane_under_a_tilted_frame_is_still_no_obstacle(tmp_path):
    plane = "<plane><normal>0 0 1</normal><size>100 100</size></plane>"
    model = _model("g", [("", plane)], _pose(roll=0.5), _pose(roll=-0.5))
    assert read_sdf(_world(tmp_path, model)).cylinders == ()
