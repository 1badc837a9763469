"""Field walls: a bounded corridor is planned inside by every method and driven without
touching the walls; a robot driven into a wall makes a wall contact."""

from __future__ import annotations

import numpy as np
import pytest

import planner
from sim.core.robot import load_robot_geometry
from sim.core.runner import run
from sim.core.scenario import load_scenario
from sim.core.status import RunStatus
from sim.core.world import WALLS, World
from tests import StepLog

BOUNDS = (0.0, 0.0, 10.0, 2.6)


def _corridor_text() -> str:
    """A 10 m x 2.6 m corridor of 40 cylinders: 30 seeded ones, and a row of 10 at x = 5 from
    the top wall down to a gap at the bottom. Start and goal lie high, so that without walls
    the shortest way passes over the row's top end, outside the corridor."""
    rng = np.random.default_rng(7)
    obstacles = [(5.0, 0.45 + 0.233 * k, 0.13) for k in range(10)]
    while len(obstacles) < 40:
        x, y, r = rng.uniform(1.0, 9.0), rng.uniform(0.2, 2.4), rng.uniform(0.05, 0.12)
        if abs(x - 5.0) > 0.8 and all(
            np.hypot(x - ox, y - oy) > r + orr + 0.35 for ox, oy, orr in obstacles
        ):
            obstacles.append((x, y, r))
    cylinders = "".join(
        f"\n[[obstacles]]\ncenter = [{x:.3f}, {y:.3f}]\nradius = {r:.3f}\n" for x, y, r in obstacles
    )
    return f"""
name = "corridor"

[robot]
start = [0.4, 2.0]
heading = 0.0
speed = 0.4

[goal]
position = [9.6, 2.0]

[planner]
clearance = 0.03

[field]
bounds = {list(BOUNDS)}

[sim]
max_time = 80.0
{cylinders}"""


@pytest.fixture(scope="module")
def corridor(tmp_path_factory):
    path = tmp_path_factory.mktemp("corridor") / "corridor.toml"
    path.write_text(_corridor_text())
    return load_scenario(path)


def _beyond_walls(points: np.ndarray, margin: float) -> float:
    """How far [m] the points come to the walls' inner faces shrunk by `margin`; > 0 inside."""
    xmin, ymin, xmax, ymax = BOUNDS
    x, y = points[:, 0], points[:, 1]
    return float(np.minimum.reduce([x - xmin, y - ymin, xmax - x, ymax - y]).min() - margin)


@pytest.mark.parametrize("method", planner.METHODS)
def test_every_method_plans_the_corridor_inside_and_drives_it_without_a_touch(corridor, method):
    plan = corridor.plan(method)
    assert plan.found
    inflation = plan.problem.inflation
    # Sampled every 5 mm, the centre keeps the inflated footprint inside the walls.
    assert _beyond_walls(plan.trajectory.sample(0.005)[:, :2], inflation) >= -1e-9
    log = StepLog()
    result = run(corridor, plan=plan, observers=[log])
    xs = [observation.state.position for observation, _ in log.steps]
    assert result.status == RunStatus.ARRIVED, result.status
    assert result.contacts == ()
    footprint = corridor.robot.geometry.footprint_radius
    # From the physics' own poses: the body's footprint never reaches a wall.
    assert _beyond_walls(np.array(xs), footprint) > 0.0
    assert 0.0 < result.min_clearance <= corridor.planner.clearance + 0.02


def test_without_walls_every_method_leaves_the_corridor(tmp_path):
    """The same obstacles without walls: each path passes over the row, outside."""
    path = tmp_path / "open.toml"
    path.write_text(_corridor_text().replace(f"[field]\nbounds = {list(BOUNDS)}\n", ""))
    scenario = load_scenario(path)
    outside = []
    for method in planner.METHODS:
        plan = scenario.plan(method)
        points = plan.trajectory.sample(0.005)[:, :2]
        outside.append(_beyond_walls(points, plan.problem.inflation) < -1e-6)
    assert all(outside)


def test_driving_into_a_wall_is_a_contact_with_that_wall():
    geometry = load_robot_geometry()
    with World(bounds=BOUNDS) as world:
        world.add_robot(geometry, (9.6, 1.3), 0.0)
        wheel = 0.3 / geometry.wheel_radius
        touched = set()
        for k in range(480):
            share = min(1.0, k / 120)
            world.set_wheel_speeds(share * wheel, share * wheel)
            x, y, _ = world.robot_pose()
            world.step()
            touched |= {c.obstacle for c in world.obstacle_contacts(near=(x, y))}
        assert touched == {-1 - WALLS.index("xmax")}
        x, y, _ = world.robot_pose()
        # The wall holds: the footprint stops at the face at x = 10 (within Bullet's margin).
        assert (
            10.0 - geometry.footprint_radius - 0.01 < x < 10.0 - geometry.footprint_radius + 0.005
        )
        assert world.clearances([(x, y)])[0] == pytest.approx(10.0 - x)
