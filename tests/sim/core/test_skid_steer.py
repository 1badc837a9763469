"""A robot that skid-steers on four wheels: read from its URDF, driven side by side, its
effective track and the torque its sliding wheels need, measured in the physics."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from sim.core.drive import DriveModel
from sim.core.robot import GRAVITY, ROBOT_MODELS, RobotDescriptionError, load_robot_geometry
from sim.core.skid import SkidTurn
from sim.core.world import World
from tests import ROOT

FOUR_WHEELS = ROOT / "benchmarks" / "jackal_4wd.urdf"


@pytest.fixture(scope="module")
def geometry():
    return load_robot_geometry(FOUR_WHEELS)


def test_four_wheels_are_two_sides_of_two(geometry):
    assert geometry.left_wheel_joints == ("front_left_wheel_joint", "rear_left_wheel_joint")
    assert geometry.right_wheel_joints == ("front_right_wheel_joint", "rear_right_wheel_joint")
    assert geometry.left_wheel_joint == "front_left_wheel_joint"
    assert geometry.wheels_per_side == 2 and len(geometry.wheel_links) == 4
    assert geometry.wheelbase == pytest.approx(0.262) and geometry.track_width == 0.37559
    assert geometry.skid_factor == pytest.approx(1 + (0.262 / 0.37559) ** 2)
    # The same Jackal as the bundled one, seen from above and on the scales.
    two = load_robot_geometry(ROBOT_MODELS["jackal"])
    assert geometry.mass == pytest.approx(two.mass) and geometry.supports == ()
    assert geometry.footprint_radius == pytest.approx(two.footprint_radius)
    assert two.wheels_per_side == 1 and two.skid_factor == 1.0 and two.wheelbase == 0.0


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('<origin xyz="-0.131 0.187795 0"', '<origin xyz="-0.131 0.2 0"', "at one y"),
        ('<origin xyz="-0.131 0.187795 0"', '<origin xyz="-0.1 0.187795 0"', "one wheelbase"),
        ('name="rear_right_wheel_joint" type="continuous"',
         'name="rear_right_wheel_joint" type="fixed"', r"expected 2 continuous .* found"),
    ],
)  # fmt: skip
def test_four_wheels_out_of_line_are_refused(tmp_path, old, new, message):
    text = FOUR_WHEELS.read_text()
    assert text.count(old) == 1
    path = tmp_path / "bent.urdf"
    path.write_text(text.replace(old, new))
    with pytest.raises(RobotDescriptionError, match=message):
        load_robot_geometry(path)


def _hold(world, left: float, right: float, seconds: float = 2.0):
    for _ in range(round(seconds / world.timestep)):
        world.set_wheel_speeds(left, right)
        world.step()


def test_both_wheels_of_a_side_are_driven_alike(geometry):
    with World() as world:
        world.add_robot(geometry, (0.0, 0.0), 0.0)
        _hold(world, 5.0, 5.0)
        joints = pybullet.getJointStates(
            world.robot.body, world.robot.driven_joints, physicsClientId=world.client
        )
        assert [state[1] for state in joints] == pytest.approx([5.0] * 4, abs=1e-3)
        # Rolling straight, nothing slides: the body runs at the rims' speed.
        vx, vy, yaw_rate = world.robot_velocity()
        assert math.hypot(vx, vy) == pytest.approx(5.0 * geometry.wheel_radius, rel=1e-3)
        assert abs(yaw_rate) < 1e-3


def _steady_turn(world, geometry, speed: float, curvature: float, seconds: float = 4.0):
    """Hold the rims of the model's steady turn at `speed` and `curvature` from rest; after
    2 s, the body's curvature, speed and drift (its velocity's angle off its heading, out
    of the turn) at each step, and the motors' mean torque."""
    rims = SkidTurn.of(geometry).rim_speeds(curvature, speed)
    left, right = (rim / geometry.wheel_radius for rim in rims)
    _hold(world, left, right, seconds=2.0)
    rows, torques = [], []
    for _ in range(round(seconds / world.timestep)):
        world.set_wheel_speeds(left, right)
        world.step()
        vx, vy, yaw_rate = world.robot_velocity()
        heading = world.robot_pose()[2]
        forward = math.cos(heading) * vx + math.sin(heading) * vy
        sideways = -math.sin(heading) * vx + math.cos(heading) * vy
        rows.append((yaw_rate / forward, forward, -math.atan2(sideways, forward)))
        joints = pybullet.getJointStates(
            world.robot.body, world.robot.driven_joints, physicsClientId=world.client
        )
        torques.append([abs(state[3]) for state in joints])
    return np.array(rows), float(np.mean(torques))


def test_driving_on_a_turn_it_turns_as_its_sliding_wheels_balance(geometry):
    # Rims of the steady turn of 2 /m at 0.5 m/s on Coulomb friction (`sim.core.skid`):
    # the physics turns the robot as tight, without a swing, and each wheel works against
    # its sliding with r μ (m g / 4) (l / w) / sqrt(1 + (l / w)²). Under Bullet's own
    # friction the turn swung by ±15 % about a mean 10 % off (`sim.core.tyres`).
    with World() as world:
        world.add_robot(geometry, (0.0, 0.0), 0.0)
        rows, torque = _steady_turn(world, geometry, 0.5, 2.0)
    curvature, speed, drift = rows.T
    assert curvature.mean() == pytest.approx(2.0, rel=0.01)
    assert curvature.std() < 1e-3 * curvature.mean()
    assert speed.mean() == pytest.approx(0.5, rel=0.01)
    # It slides out of the turn, as the model says (measured: 12 % less).
    model_drift = SkidTurn.of(geometry).at(2.0, 0.5)[2]
    assert 0 < drift.mean() == pytest.approx(model_drift, rel=0.15)
    r, w, base = geometry.wheel_radius, geometry.track_width, geometry.wheelbase
    scrub = r * 1.0 * geometry.mass * GRAVITY / 4 * (base / w) / math.sqrt(1 + (base / w) ** 2)
    assert torque == pytest.approx(scrub, rel=0.03)
    assert DriveModel.of(geometry).scrub_torque == pytest.approx(2 * scrub, rel=1e-9)


def test_a_turn_the_other_way_is_its_mirror_image(geometry):
    with World() as world:
        world.add_robot(geometry, (0.0, 0.0), 0.0)
        left_turn, torque = _steady_turn(world, geometry, 0.5, 2.0, seconds=1.0)
    with World() as world:
        world.add_robot(geometry, (0.0, 0.0), 0.0)
        right_turn, mirrored = _steady_turn(world, geometry, 0.5, -2.0, seconds=1.0)
    # Bullet's contacts on the mirrored wheels differ a little (measured: 0.4 %).
    assert right_turn[:, 0] == pytest.approx(-left_turn[:, 0], rel=5e-3)
    assert right_turn[:, 1] == pytest.approx(left_turn[:, 1], rel=5e-3)
    assert right_turn[:, 2] == pytest.approx(-left_turn[:, 2], rel=5e-3)
    assert mirrored == pytest.approx(torque, rel=1e-3)


def test_the_profile_of_a_skid_steer_robot_keeps_its_turns_within_the_scrub(geometry):
    model = DriveModel.of(geometry)
    # The outer side's torque-speed line gives the scrub up to this rim speed; on an arc
    # of curvature κ the outer rim runs at v (1 + χ b κ).
    stall, no_load = 0.9 * 2 * geometry.stall_torque, geometry.no_load_speed
    rim = geometry.wheel_radius * no_load * (1 - model.scrub_torque / stall)
    kappa = 2.5
    chi_b = geometry.skid_factor * geometry.track_width / 2
    assert float(model.scrub_limit(kappa)) == pytest.approx(rim / (1 + chi_b * kappa))
    assert float(model.scrub_limit(0.0)) == math.inf
    assert model.torque_acceleration(0.99 * rim / (1 + chi_b * kappa), kappa) > 0
    assert model.torque_acceleration(1.01 * rim / (1 + chi_b * kappa), kappa) == 0.0
