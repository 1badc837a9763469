"""A robot that skid-steers on four wheels: read from its URDF, driven side by side, its
effective track and the torque its sliding wheels need, measured in the physics."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from planner import Arc, Line, Trajectory
from planner.dda import dda
from sim.core.controller import speed_profile
from sim.core.drive import DriveModel
from sim.core.robot import GRAVITY, ROBOT_MODELS, RobotDescriptionError, load_robot_geometry
from sim.core.skid import DRIFT_DEVIATION, MAX_DRIFT, SkidTurn
from sim.core.world import World
from tests import ROOT

FOUR_WHEELS = ROBOT_MODELS["jackal"]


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
    # The same Jackal as its two-wheel model, seen from above and on the scales.
    two = load_robot_geometry(ROOT / "benchmarks" / "jackal_2wd.urdf")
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


def _largest_speed_that_keeps_the_drift(turn, before, after, alpha, top, deviation):
    # The deviation of the drift's step, scanned over a grid of speeds from rest.
    speeds = np.linspace(0.0, top, 20001)
    steps = np.array([abs(turn.at(after, v)[2] - turn.at(before, v)[2]) for v in speeds])
    kept = speeds * steps**1.5 <= deviation * np.sqrt([alpha(v) for v in speeds])
    return float(speeds[np.argmin(kept)] if not kept.all() else top), speeds[1]


# (3.4, 4.05) and (5.78, 6.9): both sides turn the same way, and the step in drift shrinks
# again at speeds at which the tighter turn's has stopped growing.
@pytest.mark.parametrize(("before", "after"), [(0.0, 2.33), (0.0, -2.33), (2.33, 0.0),
                                                (1.0, -1.0), (0.5, 4.0), (3.4, 4.05),
                                                (5.78, 6.9)])  # fmt: skip
def test_a_curvature_step_slows_a_skid_steer_robot_to_turn_its_drift_within_the_budget(
    geometry, before, after
):
    turn = SkidTurn.of(geometry)
    model = DriveModel.of(geometry)
    found = turn.step_limit(before, after, model.yaw_acceleration, model.rim_speed)
    scanned, spacing = _largest_speed_that_keeps_the_drift(
        turn, before, after, model.yaw_acceleration, model.rim_speed, DRIFT_DEVIATION
    )
    assert 0.0 < found < model.rim_speed
    assert found == pytest.approx(scanned, abs=spacing)
    # The step's two sides, and its mirror image, slide alike.
    assert turn.step_limit(after, before, model.yaw_acceleration, model.rim_speed) == found
    assert turn.step_limit(-before, -after, model.yaw_acceleration, model.rim_speed) == (
        pytest.approx(found, rel=1e-9)
    )


@pytest.mark.parametrize("curvature", [0.5, 1.0, 2.33, -2.33, 5.0])
def test_a_steady_skid_turn_is_held_to_the_speed_at_which_it_drifts_by_max_drift(
    geometry, curvature
):
    turn = SkidTurn.of(geometry)
    found = turn.drift_limit(curvature, 2.0)
    speeds = np.linspace(0.0, 2.0, 20001)
    kept = np.array([abs(turn.at(curvature, v)[2]) <= MAX_DRIFT for v in speeds])
    scanned = float(speeds[np.argmin(kept)]) if not kept.all() else 2.0
    assert found == pytest.approx(scanned, abs=speeds[1])
    if found < 2.0:
        assert abs(turn.at(curvature, found)[2]) == pytest.approx(MAX_DRIFT, rel=1e-6)


def test_without_yaw_acceleration_no_speed_turns_the_drift_in(geometry):
    turn = SkidTurn.of(geometry)
    assert turn.step_limit(0.0, 2.33, lambda speed: 0.0, 2.0) == 0.0
    assert turn.step_limit(0.0, 2.33, lambda speed: -1.0, 2.0) == 0.0


def test_a_budget_four_times_as_large_allows_the_drift_of_a_gentle_step_at_a_higher_speed(
    geometry,
):
    # For a drift that grows as v² (a gentle turn, far below the grip that holds it), the
    # budget v |Δδ|^(3/2) ∝ v⁴ at a constant yaw acceleration: 4 times the budget, 4^(1/4)
    # times the speed.
    turn = SkidTurn.of(geometry)
    alpha = lambda speed: 10.0  # noqa: E731
    low = turn.step_limit(0.0, 0.3, alpha, 10.0, deviation=1e-5)
    high = turn.step_limit(0.0, 0.3, alpha, 10.0, deviation=4e-5)
    assert turn.at(0.3, high)[2] < 0.02
    assert high / low == pytest.approx(4.0**0.25, rel=0.02)


def test_the_skid_steer_jackal_slows_for_the_drift_where_a_line_meets_a_tight_arc(geometry):
    arc = Arc((2.0, 0.43), 0.43, -math.pi / 2, math.pi / 2)
    trajectory = Trajectory([Line((0.0, 0.0), (2.0, 0.0)), arc, Line(arc.end, (0.0, 0.86))])
    path = dda(trajectory, 0.01)
    profile = speed_profile(trajectory, path, geometry, speed=2.0, accel=2.0)
    model = DriveModel.of(geometry)
    turn = SkidTurn.of(geometry)
    step = turn.step_limit(0.0, 1 / 0.43, model.yaw_acceleration, 2.0)
    steady = turn.drift_limit(1 / 0.43, 2.0)
    assert step < steady < 2.0
    cut = next(cut for cut in profile.cuts if cut.limit == "drift")
    assert cut.allowed == pytest.approx(step, rel=1e-9)
    # At the steps, the step's limit; along the arc, the steady turn's.
    for join in profile.joins:
        at_step = np.interp(join.arc_length, profile.arc_length, profile.speed)
        assert at_step <= step + 1e-9
    on_arc = path.segment_index == 1
    assert profile.speed[1:][on_arc].max() == pytest.approx(steady, rel=1e-6)
    # The two-wheel model has no drift, and no such bound.
    two_wheels = load_robot_geometry(ROOT / "benchmarks" / "jackal_2wd.urdf")
    assert "drift" not in {cut.limit for cut in speed_profile(
        trajectory, path, two_wheels, speed=2.0, accel=2.0).cuts}  # fmt: skip
