"""The bundled URDF and its reader: geometry, limits, inertias, errors, and the PyBullet body."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet
import pytest

from sim.core.robot import (
    DEFAULT_URDF,
    ROBOT_MODELS,
    RobotDescriptionError,
    load_robot,
    load_robot_geometry,
)
from tests.rotations import rpy_rotation


def test_default_urdf_ships_with_the_assets_package():
    assert DEFAULT_URDF.is_file()
    assert DEFAULT_URDF.name == "diffbot.urdf"


def test_geometry_is_read_from_the_urdf():
    geometry = load_robot_geometry()
    assert geometry.wheel_radius == pytest.approx(0.033)
    assert geometry.track_width == pytest.approx(0.16)
    assert geometry.footprint_radius == pytest.approx(0.1)
    assert geometry.left_wheel_joint == "left_wheel_joint"
    assert geometry.right_wheel_joint == "right_wheel_joint"
    assert geometry.max_wheel_speed == pytest.approx(30.0)
    assert geometry.motor_force == pytest.approx(0.5)
    friction = {f.link: f for f in geometry.friction}
    assert friction["caster_link"].lateral < 0.1 < friction["left_wheel_link"].lateral


def test_wheel_speeds_follow_the_differential_drive_kinematics():
    geometry = load_robot_geometry()
    left, right = geometry.wheel_speeds(0.5, 2.0)
    assert left == pytest.approx((0.5 - 2.0 * 0.08) / 0.033)
    assert right == pytest.approx((0.5 + 2.0 * 0.08) / 0.033)


def _origin(element):
    if element is None:
        return np.zeros(3), np.eye(3)
    xyz = np.array([float(v) for v in element.get("xyz", "0 0 0").split()])
    rpy = (float(v) for v in element.get("rpy", "0 0 0").split())
    return xyz, rpy_rotation(*rpy)


def _solid_inertia(shape: ET.Element, mass: float) -> np.ndarray:
    """Inertia tensor [kg m²] of a uniform solid about its centroid, in its own frame."""
    if shape.tag == "cylinder":
        r, h = float(shape.get("radius")), float(shape.get("length"))
        side = mass * (3 * r * r + h * h) / 12
        return np.diag([side, side, mass * r * r / 2])
    if shape.tag == "sphere":
        r = float(shape.get("radius"))
        return np.eye(3) * 2 * mass * r * r / 5
    a, b, c = (float(v) for v in shape.get("size").split())
    return np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * mass / 12


@pytest.mark.parametrize("model", sorted(ROBOT_MODELS))
def test_every_inertia_is_that_of_its_link_shape(model):
    root = ET.parse(ROBOT_MODELS[model]).getroot()
    for link in root.findall("link"):
        inertial = link.find("inertial")
        mass = float(inertial.find("mass").get("value"))
        # The visual shape is the solid (a wheel's collision disk is only its mid-plane).
        element = link.find("visual")
        shape = next(iter(element.find("geometry")))
        shape_xyz, shape_rotation = _origin(element.find("origin"))
        com_xyz, com_rotation = _origin(inertial.find("origin"))
        # The centre of mass is the shape's centroid, and the tensor is the solid's.
        np.testing.assert_allclose(com_xyz, shape_xyz, atol=1e-12, err_msg=link.get("name"))
        expected = com_rotation.T @ shape_rotation @ _solid_inertia(shape, mass)
        expected = expected @ shape_rotation.T @ com_rotation
        given = inertial.find("inertia")
        i = {k: float(given.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        tensor = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]],
                           [i["ixz"], i["iyz"], i["izz"]]])  # fmt: skip
        np.testing.assert_allclose(
            tensor, expected, rtol=1e-6, atol=1e-12, err_msg=link.get("name")
        )


@pytest.mark.parametrize("model", ["diffbot", "turtlebot3_burger"])
def test_centre_of_mass_lies_inside_the_support_triangle(model):
    root = ET.parse(ROBOT_MODELS[model]).getroot()
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    total = 0.0
    moment = np.zeros(3)
    for link in root.findall("link"):
        inertial = link.find("inertial")
        mass = float(inertial.find("mass").get("value"))
        position, _ = _origin(inertial.find("origin"))
        joint = joints.get(link.get("name"))
        if joint is not None:
            position = position + _origin(joint.find("origin"))[0]
        total += mass
        moment += mass * position
    com = moment / total
    caster = next(name for name in joints if "caster" in name)
    caster_x = float(joints[caster].find("origin").get("xyz").split()[0])
    assert caster_x < com[0] < -0.01, "the robot would pitch forward when braking"


def _variant(tmp_path, old: str, new: str, count: int = 1):
    text = DEFAULT_URDF.read_text()
    assert old in text
    path = tmp_path / "variant.urdf"
    path.write_text(text.replace(old, new, count))
    return path


def test_footprint_grows_with_a_protruding_part(tmp_path):
    # A shell of 5 cm radius leaves the wheels' collision disks (1 mm thin, in the wheel
    # mid-plane at y = ±0.08) as the outermost parts.
    path = _variant(tmp_path, '<cylinder radius="0.1" length="0.09"/>',
                    '<cylinder radius="0.05" length="0.09"/>', 2)  # fmt: skip
    geometry = load_robot_geometry(path)
    assert geometry.footprint_radius == pytest.approx(math.hypot(0.0805, 0.033), abs=1e-6)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('<sphere radius="0.012"/>\n      </geometry>\n    </collision>',
         '<mesh filename="caster.stl"/>\n      </geometry>\n    </collision>', "mesh"),
        ('name="caster_joint" type="fixed"', 'name="caster_joint" type="continuous"',
         "expected 2 continuous"),
        ('<limit effort="0.5" velocity="30.0"/>', "", "limit"),
        ('<limit effort="0.5" velocity="30.0"/>', '<limit effort="0.5" velocity="-1"/>',
         "velocity must be finite and > 0"),
        ('<axis xyz="0 1 0"/>', '<axis xyz="0 0 1"/>', r"must turn about \+y"),
    ],
)  # fmt: skip
def test_a_urdf_that_is_not_a_diffbot_is_refused(tmp_path, old, new, message):
    path = _variant(tmp_path, old, new)
    with pytest.raises(RobotDescriptionError, match=message) as caught:
        load_robot_geometry(path)
    assert str(path) in str(caught.value)


def test_loaded_robot_has_its_motors_and_friction():
    geometry = load_robot_geometry()
    client = pybullet.connect(pybullet.DIRECT)
    try:
        robot = load_robot(client, geometry, (1.0, 2.0), 0.5)
        left, right = robot.wheel_joints
        for joint in (left, right):
            info = pybullet.getJointInfo(robot.body, joint, physicsClientId=client)
            assert info[2] == pybullet.JOINT_REVOLUTE
        names = {
            pybullet.getJointInfo(robot.body, j, physicsClientId=client)[1].decode(): j
            for j in range(pybullet.getNumJoints(robot.body, physicsClientId=client))
        }
        assert names["left_wheel_joint"] == left and names["right_wheel_joint"] == right
        caster = names["caster_joint"]
        friction = pybullet.getDynamicsInfo(robot.body, caster, physicsClientId=client)[1]
        assert friction == pytest.approx(0.01)
        mass = pybullet.getDynamicsInfo(robot.body, left, physicsClientId=client)[0]
        assert mass == pytest.approx(0.05)
        position, orientation = pybullet.getBasePositionAndOrientation(
            robot.body, physicsClientId=client
        )
        assert position[:2] == pytest.approx((1.0, 2.0))
        assert pybullet.getEulerFromQuaternion(orientation)[2] == pytest.approx(0.5)
    finally:
        pybullet.disconnect(physicsClientId=client)


@pytest.mark.parametrize(
    ("model", "mass", "track", "wheel", "rim_speed"),
    [
        ("diffbot", 0.97, 0.16, 0.033, 0.99),
        # ROBOTIS: about 1 kg, wheel separation 0.160 m, 66 mm wheels, 61 rev/min at 12 V.
        ("turtlebot3_burger", 1.002, 0.16, 0.033, 0.211),
        # Clearpath: 17 kg, track 0.37559 m, wheel radius 0.098 m, 2.0 m/s within headroom.
        ("jackal", 17.0, 0.37559, 0.098, 2.0 / 0.9),
    ],
)  # fmt: skip
def test_bundled_robots_have_their_published_figures(model, mass, track, wheel, rim_speed):
    geometry = load_robot_geometry(ROBOT_MODELS[model])
    assert geometry.mass == pytest.approx(mass, rel=1e-6)
    assert geometry.track_width == pytest.approx(track)
    assert geometry.wheel_radius == pytest.approx(wheel)
    assert geometry.max_wheel_rim_speed == pytest.approx(rim_speed, rel=0.01)
    assert geometry.no_load_speed >= geometry.max_wheel_speed
    assert 0 < geometry.drive_load_share <= 1


def test_the_motor_line_falls_with_speed_and_brakes_at_the_limit():
    geometry = load_robot_geometry()
    stall, no_load, limit = geometry.stall_torque, geometry.no_load_speed, geometry.motor_force
    assert geometry.motor_torques((10.0, -10.0), (0.0, 0.0)) == (min(stall, limit),) * 2
    half = geometry.motor_torques((30.0, -30.0), (0.5 * no_load, -0.5 * no_load))
    assert half == pytest.approx((0.5 * stall, 0.5 * stall))
    assert geometry.motor_torques((40.0, 0.0), (no_load, 5.0)) == (0.0, limit)
    # Slowing down or reversing: the drive's full torque limit.
    assert geometry.motor_torques((5.0, 5.0), (20.0, -20.0)) == (limit, limit)


def test_a_motor_line_below_the_velocity_limit_is_refused(tmp_path):
    path = _variant(tmp_path, 'no_load_speed="33.0"', 'no_load_speed="20.0"', 2)
    with pytest.raises(RobotDescriptionError, match="no_load_speed"):
        load_robot_geometry(path)


@pytest.mark.parametrize("model", sorted(ROBOT_MODELS))
def test_the_inertias_and_the_centre_of_mass_are_summed_over_the_links(model):
    # Written out again here: each link's solid about its centre, moved to the base origin.
    root = ET.parse(ROBOT_MODELS[model]).getroot()
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    yaw = mass_total = 0.0
    moment = np.zeros(3)
    spin = []
    for link in root.findall("link"):
        inertial = link.find("inertial")
        mass = float(inertial.find("mass").get("value"))
        position, _ = _origin(inertial.find("origin"))
        joint = joints.get(link.get("name"))
        if joint is not None:
            position = position + _origin(joint.find("origin"))[0]
        element = link.find("visual")
        shape = next(iter(element.find("geometry")))
        tensor = _origin(element.find("origin"))[1] @ _solid_inertia(shape, mass)
        tensor = tensor @ _origin(element.find("origin"))[1].T
        yaw += tensor[2, 2] + mass * (position[0] ** 2 + position[1] ** 2)
        if joint is not None and joint.get("type") == "continuous":
            spin.append(tensor[1, 1])
        mass_total += mass
        moment += mass * position
    geometry = load_robot_geometry(ROBOT_MODELS[model])
    assert geometry.yaw_inertia == pytest.approx(yaw, rel=1e-6)
    assert geometry.wheel_inertia == pytest.approx(max(spin), rel=1e-6)
    centre = moment / mass_total
    # base_link sits on the axle, one wheel radius above the floor.
    assert geometry.com_height == pytest.approx(centre[2] + geometry.wheel_radius, rel=1e-9)
    assert geometry.com_offset == pytest.approx(centre[0], abs=1e-12)
    casters = [
        float(j.find("origin").get("xyz").split()[0])
        for name, j in joints.items()
        if "caster" in name
    ]
    assert sorted(geometry.supports) == pytest.approx(sorted(casters))
