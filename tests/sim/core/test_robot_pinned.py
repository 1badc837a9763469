"""The robot's figures pinned on a geometry of round numbers: the motor line and its torques,
the wheel speeds, the skid factor, the top acceleration, and the sums over its links."""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from sim.core.robot import (
    GRAVITY,
    LinkFriction,
    RobotGeometry,
    _drive_load_share,
    _Inertial,
    _mass_and_centre,
    _origin_matrix,
    _yaw_inertia,
    load_robot_geometry,
)
from tests.rotations import rpy_rotation

ROUND = dataclasses.replace(
    load_robot_geometry(), wheel_radius=0.05, track_width=0.4, motor_force=2.0, stall_torque=3.0,
    no_load_speed=20.0, max_wheel_speed=15.0, mass=4.0, drive_load_share=0.75,
    wheel_links=("l", "r"),
    friction=(LinkFriction("l", 0.8, 0, 0), LinkFriction("r", 0.6, 0, 0),
              LinkFriction("c", 0.01, 0, 0)),
)  # fmt: skip


def test_a_geometry_made_by_hand_is_of_two_wheels_and_no_inertia_unless_told():
    made = RobotGeometry(Path("r.urdf"), 0.05, 0.4, 0.3, "l", "r", 15.0, 2.0, 3.0, 20.0, 4.0)
    assert made.drive_load_share == 1.0 and made.wheel_links == ("", "")
    assert (made.yaw_inertia, made.wheel_inertia, made.com_height, made.com_offset) == (0,) * 4
    assert made.friction == () and made.supports == () and made.wheelbase == 0.0
    assert made.wheels_per_side == 1 and made.skid_factor == 1.0


def test_a_wheel_turning_against_its_target_is_braked_with_the_full_force():
    # Target and speed of opposite signs, their product just under zero; the line would
    # give a weak motor less than its limit.
    weak = dataclasses.replace(ROUND, stall_torque=1.5)
    assert weak.motor_torques((0.6, -0.6), (-0.5, 0.5)) == (2.0, 2.0)


def _diffbot_variant(tmp_path, *replacements):
    from sim.core.robot import DEFAULT_URDF

    text = DEFAULT_URDF.read_text()
    for old, new in replacements:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = tmp_path / "variant.urdf"
    path.write_text(text)
    return load_robot_geometry(path)


def test_a_caster_is_placed_from_an_axle_off_the_base_origin(tmp_path):
    moved = _diffbot_variant(
        tmp_path, ('<origin xyz="0 0.08 0"', '<origin xyz="0.02 0.08 0"'),
        ('<origin xyz="0 -0.08 0"', '<origin xyz="0.02 -0.08 0"'),
    )  # fmt: skip
    assert moved.supports == pytest.approx((-0.075 - 0.02,), abs=1e-12)


def test_a_caster_sphere_beyond_the_body_sets_the_footprint_by_its_far_side(tmp_path):
    far = _diffbot_variant(
        tmp_path, ('<origin xyz="-0.075 0 -0.021"', '<origin xyz="-0.2 0 -0.021"')
    )
    assert far.footprint_radius == pytest.approx(0.2 + 0.012, abs=1e-12)


@pytest.mark.parametrize("tag", ["ball", "torus"])
def test_a_shape_urdf_does_not_know_is_refused_by_name(tmp_path, tag):
    from sim.core.robot import RobotDescriptionError

    sphere = '<sphere radius="0.012"/>\n      </geometry>\n    </collision>'
    with pytest.raises(RobotDescriptionError, match=tag):
        _diffbot_variant(tmp_path, (sphere, sphere.replace('sphere radius="0.012"', tag)))


def test_a_caster_a_nanometre_behind_the_axle_still_sets_the_load_by_the_lever():
    assert _drive_load_share((1e-9,), 0.5e-9) == pytest.approx(0.5)
    assert _drive_load_share((0.5e-9,), 0.25e-9) == 1.0  # under a nanometre: none


def test_the_motor_line_is_held_between_zero_and_the_force():
    assert ROUND.line_torque(0.0) == 2.0  # 3 N m at rest, held to 2
    assert ROUND.line_torque(20 / 3) == pytest.approx(2.0)  # where the line crosses 2 N m
    assert ROUND.line_torque(10.0) == pytest.approx(1.5)
    assert ROUND.line_torque(-10.0) == pytest.approx(1.5)
    assert ROUND.line_torque(20.0) == 0.0 and ROUND.line_torque(-25.0) == 0.0


@pytest.mark.parametrize(
    ("target", "speed", "line"),
    [(15.0, 10.0, True), (-15.0, -10.0, True), (5.0, 10.0, False), (-15.0, 10.0, False),
     (10.0, 10.0, False), (15.0, 0.0, True), (0.0, 0.0, False), (-1.0, 0.0, True)],
)  # fmt: skip
def test_a_motor_follows_its_line_only_speeding_its_wheel_up(target, speed, line):
    want = ROUND.line_torque(speed) if line else 2.0
    assert ROUND.motor_torques((target, 0.0), (speed, 0.0))[0] == want
    # The same for the other wheel.
    assert ROUND.motor_torques((0.0, target), (0.0, speed))[1] == want


@pytest.mark.parametrize(("target", "speed"), [(5.0, 0.1), (-1.0, 0.0), (-5.0, -0.1), (0.5, 0.0)])
def test_a_motor_weaker_at_rest_than_its_limit_follows_its_line_from_rest(target, speed):
    weak = dataclasses.replace(ROUND, stall_torque=1.5)  # below the 2 N m limit
    want = 1.5 * (1 - abs(speed) / 20.0)
    assert weak.motor_torques((target, -target), (speed, -speed)) == pytest.approx((want, want))
    assert weak.motor_torques((speed, 0.0), (target, 0.0))[0] == 2.0  # slowing: the limit


def test_the_wheel_speeds_are_the_rims_over_the_radius():
    assert ROUND.wheel_speeds(0.5, 0.0) == pytest.approx((10.0, 10.0))
    assert ROUND.wheel_speeds(0.5, 1.0) == pytest.approx(((0.5 - 0.2) / 0.05, (0.5 + 0.2) / 0.05))
    assert ROUND.wheel_speeds(0.0, -2.0) == pytest.approx((8.0, -8.0))


def test_the_rim_speed_the_friction_and_the_top_acceleration():
    assert ROUND.max_wheel_rim_speed == pytest.approx(0.75)
    assert ROUND.wheel_friction == pytest.approx(0.6)  # the slipperier driven wheel
    motors = 2 * 2.0 / (0.05 * 4.0)  # 20 m/s²
    assert ROUND.max_accel == pytest.approx(min(motors, 0.6 * GRAVITY * 0.75))
    weak = dataclasses.replace(ROUND, motor_force=0.1, stall_torque=0.05)
    assert weak.max_accel == pytest.approx(2 * 0.05 / (0.05 * 4.0))
    unlisted = dataclasses.replace(ROUND, friction=())
    assert unlisted.wheel_friction == 1.0


def test_the_skid_factor_and_the_wheels_a_side():
    assert ROUND.skid_factor == 1.0 and ROUND.wheels_per_side == 1
    skid = dataclasses.replace(ROUND, wheelbase=0.3, left_wheel_joints=("a", "b"))
    assert skid.skid_factor == pytest.approx(1 + (0.3 / 0.4) ** 2)
    assert skid.wheels_per_side == 2


@pytest.mark.parametrize(
    ("supports", "offset", "share"),
    [((), 0.3, 1.0), ((-0.1,), -0.02, 0.8), ((-0.1, -0.3), -0.02, 0.9),
     ((0.1,), 0.02, 0.8), ((0.1, -0.1), 0.0, 1.0), ((0.5e-9,), 0.0, 1.0),
     ((-0.1,), -0.2, 0.0), ((-0.1,), 0.05, 1.0)],
)  # fmt: skip
def test_the_load_on_the_driven_wheels_follows_the_lever_rule(supports, offset, share):
    assert _drive_load_share(supports, offset) == pytest.approx(share)


def _inertial(mass, x, y, izz):
    return _Inertial("link", mass, np.array([x, y, 0.0]), np.diag([0.0, 0.0, izz]))


def test_the_mass_the_centre_and_the_yaw_inertia_sum_over_the_links():
    links = [_inertial(2.0, 0.1, 0.0, 0.01), _inertial(1.0, -0.2, 0.3, 0.02)]
    total, centre = _mass_and_centre(links)
    assert total == 3.0
    np.testing.assert_allclose(centre, [0.0, 0.1, 0.0], atol=1e-15)
    # Parallel axes about the base origin.
    assert _yaw_inertia(links) == pytest.approx(0.01 + 2.0 * 0.01 + 0.02 + 1.0 * 0.13)


def test_an_origin_is_the_rotation_z_y_x_then_the_shift():
    element = ET.fromstring('<origin xyz="1 2 3" rpy="0.3 -0.4 0.5"/>')
    transform = _origin_matrix(element)

    def axis(k, angle):
        c, s = math.cos(angle), math.sin(angle)
        i, j = [(1, 2), (2, 0), (0, 1)][k]
        m = np.eye(3)
        m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
        return m

    rotation = axis(2, 0.5) @ axis(1, -0.4) @ axis(0, 0.3)
    np.testing.assert_allclose(transform[:3, :3], rotation, atol=1e-15)
    np.testing.assert_allclose(transform[:3, 3], [1, 2, 3])
    np.testing.assert_array_equal(transform[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(_origin_matrix(None), np.eye(4))
    shifted = _origin_matrix(ET.fromstring('<origin xyz="1 0 0"/>'))
    np.testing.assert_array_equal(shifted[:3, :3], np.eye(3))


def _box_variant(tmp_path, size, xyz, rpy):
    from sim.core.robot import DEFAULT_URDF

    old = ('<collision>\n      <origin xyz="0 0 0.022" rpy="0 0 0"/>\n      <geometry>\n'
           '        <cylinder radius="0.1" length="0.09"/>')  # fmt: skip
    new = (f'<collision>\n      <origin xyz="{xyz}" rpy="{rpy}"/>\n      <geometry>\n'
           f'        <box size="{size}"/>')  # fmt: skip
    text = DEFAULT_URDF.read_text()
    assert text.count(old) == 1
    path = tmp_path / "box.urdf"
    path.write_text(text.replace(old, new))
    return load_robot_geometry(path)


@pytest.mark.parametrize(
    ("xyz", "rpy"), [((0.0, 0.0, 0.02), (0.0, 0.0, 0.0)), ((0.02, -0.01, 0.02), (0.0, 0.5, 0.3)),
                     ((0.0, 0.0, 0.05), (0.4, 0.0, -1.0)), ((-0.03, 0.01, 0.02), (0.0, 0.5, 0.3)),
                     ((0.01, -0.03, 0.0), (0.6, 0.0, 0.2))],
)  # fmt: skip
def test_a_box_s_footprint_is_its_farthest_corner(tmp_path, xyz, rpy):
    size = np.array([0.5, 0.3, 0.2])
    geometry = _box_variant(tmp_path, " ".join(map(str, size)), " ".join(map(str, xyz)),
                            " ".join(map(str, rpy)))  # fmt: skip
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * size / 2
    placed = corners @ rpy_rotation(*rpy).T + xyz
    assert geometry.footprint_radius == pytest.approx(np.hypot(*placed[:, :2].T).max(), rel=1e-12)


@pytest.mark.parametrize(("xyz", "rpy"), [((0.0, 0.03, 0.02), (0.5, 0.0, 0.0)),
                                          ((-0.03, 0.0, 0.02), (0.0, -0.5, 0.0)),
                                          ((0.0, -0.03, 0.02), (-0.5, 0.0, 0.0)),
                                          ((0.03, 0.0, 0.02), (0.0, 0.5, 0.0)),
                                          ((0.03, 0.0, 0.02), (0.0, -0.5, 0.0))])  # fmt: skip
def test_a_tilted_cylinder_s_footprint_reaches_its_lower_rim(tmp_path, xyz, rpy):
    from sim.core.robot import DEFAULT_URDF

    old = '<collision>\n      <origin xyz="0 0 0.022" rpy="0 0 0"/>'
    origin = f'xyz="{" ".join(map(str, xyz))}" rpy="{" ".join(map(str, rpy))}"'
    new = f"<collision>\n      <origin {origin}/>"
    path = tmp_path / "tilted.urdf"
    path.write_text(DEFAULT_URDF.read_text().replace(old, new))
    geometry = load_robot_geometry(path)
    # The rims of the cylinder of radius 0.1 and length 0.09, sampled finely.
    angle = np.linspace(0, 2 * math.pi, 20000, endpoint=False)
    rims = [np.column_stack([0.1 * np.cos(angle), 0.1 * np.sin(angle), np.full(20000, z)])
            for z in (-0.045, 0.045)]  # fmt: skip
    placed = np.vstack(rims) @ rpy_rotation(*rpy).T + xyz
    reach = np.hypot(*placed[:, :2].T).max()
    assert geometry.footprint_radius == pytest.approx(reach, rel=2e-3)


def test_a_box_of_a_bad_size_is_refused(tmp_path):
    from sim.core.robot import RobotDescriptionError

    with pytest.raises(RobotDescriptionError, match=r"\.box.*size: expected 3 finite numbers"):
        _box_variant(tmp_path, "0.1 0.2", "0 0 0", "0 0 0")


def _body_origin_variant(tmp_path, origin):
    from sim.core.robot import DEFAULT_URDF

    old = '<collision>\n      <origin xyz="0 0 0.022" rpy="0 0 0"/>'
    path = tmp_path / "moved.urdf"
    path.write_text(DEFAULT_URDF.read_text().replace(old, f"<collision>\n      <origin {origin}/>"))
    return path


@pytest.mark.parametrize("degrees", [3.75, 153.75, 333.75])
def test_a_cylinder_s_rim_is_sampled_every_degree(tmp_path, degrees):
    # The body's cylinder (radius 0.1) moved 0.05 m towards 3.75 degrees (and round the
    # circle): its true reach is 0.15 m; rim samples a degree apart, from 0, come within a
    # quarter of a degree of that direction.
    bearing = math.radians(degrees)
    xyz = f"{0.05 * math.cos(bearing)!r} {0.05 * math.sin(bearing)!r} 0.022"
    geometry = load_robot_geometry(_body_origin_variant(tmp_path, f'xyz="{xyz}" rpy="0 0 0"'))
    worst = 0.05 * 0.1 / 0.15 * (1 - math.cos(math.pi / 360))  # half a degree off
    assert 0.0 <= 0.15 - geometry.footprint_radius <= worst


def test_a_collision_origin_of_bad_numbers_is_refused(tmp_path):
    from sim.core.robot import RobotDescriptionError

    path = _body_origin_variant(tmp_path, 'xyz="0 0" rpy="0 0 0"')
    with pytest.raises(RobotDescriptionError, match=r"collision\[0\]\.origin.*expected 3 finite"):
        load_robot_geometry(path)
