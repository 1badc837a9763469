"""The Coulomb friction of a skid-steer robot's wheels (`sim.core.tyres`) against closed
forms, and the steady turn it leads to (`sim.core.skid`) against a second solution."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pybullet
import pytest

from sim.core.robot import GRAVITY, ROBOT_MODELS, load_robot_geometry
from sim.core.skid import SkidTurn, turn_forces
from sim.core.tyres import SLIP_SPEED, WheelFriction
from sim.core.world import World

FOUR_WHEELS = ROBOT_MODELS["jackal"]


@pytest.fixture(scope="module")
def geometry():
    return load_robot_geometry(FOUR_WHEELS)


def _settled(world, geometry, seconds: float = 1.0):
    world.add_robot(geometry, (0.0, 0.0), 0.0)
    for _ in range(round(seconds / world.timestep)):
        world.set_wheel_speeds(0.0, 0.0)
        world.step()


def test_a_robot_at_rest_stays_where_it_stands(geometry):
    # Below the slip speed the friction is a stiff damper, not a lock: the robot may creep,
    # by micrometres (measured: 10 µm in 2 s).
    with World() as world:
        _settled(world, geometry)
        before = world.robot_pose()
        for _ in range(round(2.0 / world.timestep)):
            world.set_wheel_speeds(0.0, 0.0)
            world.step()
        after = world.robot_pose()
    assert math.dist(before[:2], after[:2]) < 5e-5 and abs(after[2] - before[2]) < 1e-6


def test_a_robot_sliding_sideways_stops_where_coulomb_friction_stops_it(geometry):
    # Wheels held, the body thrown sideways at 1 m/s: each step the friction takes
    # μ g min(1, v / v_s) dt off its speed, and it moves by the new speed times dt
    # (Bullet's semi-implicit Euler), until it stops: (v0² + v_s²) / (2 μ g) less half a
    # step's travel at each speed.
    speed, mu = 1.0, geometry.wheel_friction
    with World() as world:
        _settled(world, geometry)
        start = world.robot_pose()
        pybullet.resetBaseVelocity(
            world.robot.body, [0.0, speed, 0.0], [0.0, 0.0, 0.0], physicsClientId=world.client
        )
        for _ in range(round(1.0 / world.timestep)):
            world.set_wheel_speeds(0.0, 0.0)
            world.step()
        end = world.robot_pose()
        dt = world.timestep
    v, travel = speed, 0.0
    for _ in range(round(1.0 / dt)):
        v -= mu * GRAVITY * min(1.0, v / SLIP_SPEED) * dt
        travel += v * dt
    assert travel == pytest.approx((speed**2 + SLIP_SPEED**2) / (2 * mu * GRAVITY), abs=dt)
    assert end[1] - start[1] == pytest.approx(travel, abs=2e-4)
    assert abs(end[0] - start[0]) < 1e-4 and abs(end[2] - start[2]) < 1e-4


def test_the_wheels_hand_their_friction_to_the_forces(geometry):
    with World() as world:
        _settled(world, geometry)
        robot = world.robot
        for link in robot.driven_joints:
            info = pybullet.getDynamicsInfo(robot.body, link, physicsClientId=world.client)
            assert info[1] == 0.0  # Bullet's lateral friction
        forces = WheelFriction(world.client, robot.body, robot.driven_joints, 1.0).forces()
    # At rest, on four wheels: one contact each, and no force to speak of.
    assert sorted(link for link, _, _ in forces) == sorted(robot.driven_joints)
    assert max(math.hypot(*force) for _, force, _ in forces) < 1e-3


@pytest.mark.parametrize(("friction", "slip_speed"), [(-1.0, 0.05), (math.nan, 0.05),
                                                      (1.0, 0.0), (1.0, math.inf)])  # fmt: skip
def test_wheel_friction_refuses_what_is_not_a_friction(geometry, friction, slip_speed):
    with World() as world:
        robot = world.add_robot(geometry, (0.0, 0.0), 0.0)
        with pytest.raises(ValueError, match=r"friction|slip_speed"):
            WheelFriction(world.client, robot.body, robot.driven_joints, friction, slip_speed)


def _balance(l2, b, grip, lift, curvature, speed, track, speed_factor, drift):
    """A second solution's residual: each wheel's Coulomb force at the rims and drift
    `SkidTurn.at` gives, summed in plain Python against the turn's inertia."""
    v, w = speed, speed * curvature
    d = drift / curvature
    q = v * abs(w) / grip
    rims = {+1: v * speed_factor - w * track * b, -1: v * speed_factor + w * track * b}
    fx = fy = moment = 0.0
    for x in (l2, -l2):
        for side, y in ((+1, b), (-1, -b)):
            load = 0.25 * (1 - side * math.copysign(1, curvature) * q * lift / b)
            sx, sy = v - w * y - rims[side], w * (x - d)
            norm = math.hypot(sx, sy)
            fx -= load * sx / norm
            fy -= load * sy / norm
            moment += x * (-load * sy / norm) - y * (-load * sx / norm)
    return fx - w * w * d / grip, fy - v * w / grip, moment


@pytest.mark.parametrize("turn", [1, 10, 40, 80])
@pytest.mark.parametrize("grip", [1, 9, 20])
def test_the_steady_turn_balances_at_its_grid_points(geometry, turn, grip):
    table = SkidTurn.of(geometry)
    l2, b = geometry.wheelbase / 2, geometry.track_width / 2
    mu = geometry.wheel_friction
    curvature = turn * 2.0 / 80 / b  # the grid's κ b runs from 0 to 2 in 81 points
    q = grip * 0.9 / 45  # and q from 0 to 0.9 in 46
    speed = math.sqrt(q * mu * GRAVITY / curvature)
    track, speed_factor, drift = table.at(curvature, speed)
    lift = mu * geometry.com_height
    residual = _balance(l2, b, mu * GRAVITY, lift, curvature, speed, track, speed_factor, drift)
    if table.steady[turn, grip]:
        assert np.abs(residual).max() < 1e-8
        assert abs(drift / curvature) < l2  # the turn's centre between the axles
    else:  # past the steady turns: held at the last one
        last = np.flatnonzero(table.steady[turn])[-1]
        assert last < grip and table.drift[turn, grip] == table.drift[turn, last]
    mirrored = table.at(-curvature, speed)
    assert mirrored == pytest.approx((track, speed_factor, -drift), abs=0, rel=0)


def test_a_gentle_turn_is_the_skid_factor_s():
    # No grip spent on the circle: the centre of the turn is the middle, the rims run χ
    # times a two-wheeled robot's, and their mean is the body's speed.
    l2, b = 0.131, 0.1878
    table = SkidTurn.solve(l2, b, 1.0)
    chi = 1 + (l2 / b) ** 2
    assert table.track_factor[:, 0] == pytest.approx(chi, rel=1e-9)
    assert table.speed_factor[:, 0] == pytest.approx(1.0, abs=1e-9)
    assert table.drift[:, 0] == pytest.approx(0.0, abs=1e-12)
    forces = turn_forces(l2, b, 2.0, [1 - 2.0 * chi * b, 1 + 2.0 * chi * b], 0.0)
    assert forces == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)


def test_a_tighter_grip_on_the_circle_slides_the_body_further_out(geometry):
    table = SkidTurn.of(geometry)
    drifts = [table.at(2.0, v)[2] for v in (0.2, 0.4, 0.6, 0.8)]
    tracks = [table.at(2.0, v)[0] for v in (0.2, 0.4, 0.6, 0.8)]
    assert all(a < b for a, b in itertools.pairwise(drifts))
    assert all(a > b for a, b in itertools.pairwise(tracks))
    assert drifts[0] > 0 and tracks[0] < geometry.skid_factor


def test_every_steady_turn_has_its_centre_between_the_axles_and_the_rest_are_held(geometry):
    table = SkidTurn.of(geometry)
    b = geometry.track_width / 2
    kappa = np.linspace(0.0, 2.0, table.drift.shape[0])[1:, None] / b
    offsets = table.drift[1:] / kappa  # d = δ / κ
    steady = table.steady[1:]
    assert np.all(np.abs(offsets[steady]) < geometry.wheelbase / 2)
    # Past q ≈ 0.3 a tight turn has no steady solution: the grid's right edge is held.
    assert not steady[-1].all()
    # The table is a value: none of its arrays can be written to.
    for array in (table.track_factor, table.speed_factor, table.drift, table.steady):
        with pytest.raises(ValueError, match="read-only"):
            array[0, 0] = array[0, 0]


def test_the_wheels_forces_take_one_turn_for_many_rims_and_none_without_slip():
    l2, b = 0.131, 0.1878
    rims = np.array([[1.0, 1.0], [0.9, 1.1], [0.5, 1.5]])
    # One curvature and one offset for every pair of rims: one row of sums per pair.
    many = turn_forces(l2, b, 1.0, rims, 0.0)
    assert many.shape == (3, 3)
    for row, pair in zip(many, rims, strict=True):
        assert row == pytest.approx(turn_forces(l2, b, 1.0, pair, 0.0), abs=1e-15)
    # Straight ahead on rims at the body's speed no wheel slips, and none is pushed.
    with np.errstate(all="raise"):
        still = turn_forces(l2, b, 0.0, [1.0, 1.0], 0.0)
    assert still.tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("curvature", [0.3, 2.0, 12.0])
def test_a_turn_beyond_the_grid_is_held_at_its_edge(geometry, curvature):
    table = SkidTurn.of(geometry)
    edge = math.sqrt(0.9 * table.grip / curvature)  # q = v² κ / (μ g) = 0.9, the last column
    assert table.at(curvature, 3.0 * edge) == table.at(curvature, edge)
    wide = 2.0 / table.half_track  # κ b = 2, the last row
    assert table.at(2.0 * wide, 0.5) == table.at(wide, 0.5)
