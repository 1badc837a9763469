"""The PyBullet world: its own client, obstacles in one body, contacts and clearance."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pybullet
import pytest

from planner import Disk
from sim.core.robot import load_robot_geometry
from sim.core.world import CONTACT_DISTANCE, World
from tests import ROOT


@pytest.fixture(scope="module")
def geometry():
    return load_robot_geometry()


def _drive(world, speed: float, duration: float, ramp: float = 0.5):
    """Drive straight at `speed` [m/s] for `duration` [s], ramping the wheels up over `ramp`
    [s] (a step in wheel speed makes the wheels slip); yields after every step."""
    wheel = speed / world.robot.geometry.wheel_radius
    for k in range(round(duration / world.timestep)):
        share = min(1.0, k * world.timestep / ramp)
        world.set_wheel_speeds(share * wheel, share * wheel)
        yield k


def test_close_is_idempotent_and_works_as_context_manager():
    with World() as world:
        client = world.client
        assert pybullet.isConnected(physicsClientId=client)
    assert world.closed
    assert not pybullet.isConnected(physicsClientId=client)
    world.close()
    assert "closed" in repr(world)


def test_time_counts_fixed_steps():
    with World(timestep=0.01) as world:
        for _ in range(25):
            world.step()
        assert world.steps == 25
        assert world.time == pytest.approx(0.25)
        assert pybullet.getPhysicsEngineParameters(physicsClientId=world.client)[
            "fixedTimeStep"
        ] == pytest.approx(0.01)


def test_obstacles_are_grouped_in_fixed_bodies_of_16():
    disks = [Disk((0.5 * (i % 20), 0.5 * (i // 20)), 0.2) for i in range(300)]
    with World(obstacles=disks) as world:
        assert world.obstacle_count == 300
        assert len(world.obstacle_bodies) == math.ceil(300 / 16)
        # The ground and the obstacle bodies: nothing else.
        assert pybullet.getNumBodies(physicsClientId=world.client) == 1 + len(world.obstacle_bodies)
        for body in world.obstacle_bodies:
            assert pybullet.getDynamicsInfo(body, -1, physicsClientId=world.client)[0] == 0.0
            low, high = pybullet.getAABB(body, physicsClientId=world.client)
            # Nearby cylinders share a body: each covers about 1/19 of the 10 m x 7.5 m field.
            assert (high[0] - low[0]) * (high[1] - low[1]) < 6.0


def test_worlds_in_one_process_are_independent(geometry):
    first = World(obstacles=[Disk((1.0, 0.0), 0.3)])
    second = World(obstacles=[Disk((-1.0, 0.0), 0.3), Disk((0.0, 2.0), 0.5)])
    try:
        assert first.client != second.client
        first.add_robot(geometry, (0.0, 0.0), 0.0)
        second.add_robot(geometry, (0.0, 0.0), math.pi / 2)
        before = second.robot_pose()
        for _ in _drive(first, 0.5, 1.0):
            first.step()
        assert second.steps == 0
        assert second.robot_pose() == before
        x, y, heading = first.robot_pose()
        assert x == pytest.approx(0.5 * (1.0 - 0.25), abs=0.01)  # 1 s at 0.5 m/s, 0.5 s ramp
        assert abs(y) < 1e-3 and abs(heading) < 1e-3
        first.close()
        second.step()
        assert second.robot_pose()[2] == pytest.approx(math.pi / 2, abs=1e-3)
        assert second.obstacle_count == 2
    finally:
        first.close()
        second.close()


def test_pose_is_the_axle_midpoint_and_velocity_its_speed(geometry):
    with World() as world:
        world.add_robot(geometry, (0.3, -0.2), 1.0)
        x, y, heading = world.robot_pose()
        assert (x, y, heading) == pytest.approx((0.3, -0.2, 1.0), abs=1e-6)
        for _ in _drive(world, 0.4, 1.0):
            world.step()
        vx, vy, yaw_rate = world.robot_velocity()
        assert math.hypot(vx, vy) == pytest.approx(0.4, rel=0.01)
        assert math.atan2(vy, vx) == pytest.approx(1.0, abs=1e-3)
        assert abs(yaw_rate) < 0.01


def test_a_second_robot_is_refused(geometry):
    with World() as world:
        world.add_robot(geometry, (0.0, 0.0), 0.0)
        with pytest.raises(RuntimeError):
            world.add_robot(geometry, (1.0, 0.0), 0.0)


@pytest.mark.parametrize("use_position", [False, True])
@pytest.mark.parametrize("target", [0, 7, 16, 33])
def test_contacts_name_the_obstacle_touched(geometry, target, use_position):
    # A ring of 40 cylinders in three bodies; the robot drives straight into one of them.
    angles = np.linspace(0.0, 2.0 * math.pi, 40, endpoint=False)
    disks = [Disk((2.0 * math.cos(a), 2.0 * math.sin(a)), 0.15) for a in angles]
    with World(obstacles=disks) as world:
        world.add_robot(geometry, (0.0, 0.0), float(angles[target]))
        touched = ()
        for _ in _drive(world, 0.5, 8.0):
            x, y, _ = world.robot_pose()
            world.step()
            touched = world.obstacle_contacts((x, y) if use_position else None)
            if touched:
                break
        assert touched, "the robot never reached the obstacle"
        assert {contact.obstacle for contact in touched} == {target}
        point = touched[0].point
        assert math.dist(point[:2], disks[target].center) == pytest.approx(0.15, abs=2e-3)
        # Every point either pushes or lies within CONTACT_DISTANCE.
        assert all(
            contact.distance <= CONTACT_DISTANCE or contact.normal_force > 0 for contact in touched
        )


def test_no_contact_while_clear(geometry):
    with World(obstacles=[Disk((0.5, 0.0), 0.3)]) as world:
        # 5 mm between the footprint and the cylinder, beyond CONTACT_DISTANCE.
        world.add_robot(geometry, (0.5 - 0.3 - 0.1 - 0.005, 0.0), 0.0)
        for _ in range(50):
            world.step()
            assert world.obstacle_contacts() == ()
            assert world.obstacle_contacts(world.robot_pose()[:2]) == ()


def test_clearances_are_distances_to_the_nearest_surface():
    disks = [Disk((0.0, 0.0), 1.0), Disk((5.0, 0.0), 0.5)]
    with World(obstacles=disks) as world:
        got = world.clearances([[2.0, 0.0], [4.0, 0.0], [0.0, 0.5]])
        np.testing.assert_allclose(got, [1.0, 0.5, -0.5])
    with World() as world:
        assert np.isinf(world.clearances([[0.0, 0.0]])).all()


def test_invalid_inputs_are_refused():
    with pytest.raises(ValueError, match="timestep"):
        World(timestep=0.0)
    with pytest.raises(ValueError, match="obstacles"):
        World(obstacles=[type("Bad", (), {"center": (0.0, 0.0), "radius": -1.0})()])


def test_visuals_are_added_once():
    disks = [Disk((float(i), 0.0), 0.2) for i in range(40)]
    with World(obstacles=disks) as world:
        bodies = pybullet.getNumBodies(physicsClientId=world.client)
        world.add_visuals()
        added = pybullet.getNumBodies(physicsClientId=world.client) - bodies
        assert added == math.ceil(40 / 16)
        world.add_visuals()
        assert pybullet.getNumBodies(physicsClientId=world.client) - bodies == added


def test_importing_the_world_prints_nothing():
    # pybullet announces its build time on stderr; a command's diagnostics must stay one line.
    done = subprocess.run(
        [sys.executable, "-c", "import sim.core.world"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert done.stdout == "" and done.stderr == ""
