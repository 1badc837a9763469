"""The lidar: its exact 2-D casting against a brute-force second implementation and against
PyBullet's rayTestBatch on BARN worlds with walls, its seeded noise, and its rate in a run."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.core.loop import RobotState
from sim.core.runner import drive
from sim.core.scenario import parse_scenario
from sim.core.sensors import LIDAR, Lidar, LidarScan, cast_exact, lidar_for
from sim.core.world import World
from sim.experiments.challenge import barn_jobs
from sim.experiments.worlds.barn import bundled_worlds
from tests import StepLog


def _brute(origin, directions, centers, radii, walls, range_max):
    """Each beam against each disk and wall, one at a time."""
    out = np.full(len(directions), np.inf)
    for k, angle in enumerate(directions):
        u = np.array([math.cos(angle), math.sin(angle)])
        for center, radius in zip(centers, radii, strict=True):
            to_center = np.asarray(center) - origin
            if to_center @ to_center <= radius * radius:
                continue
            along = u @ to_center
            discriminant = along * along - (to_center @ to_center - radius * radius)
            if discriminant >= 0 and along > 0:
                out[k] = min(out[k], along - math.sqrt(discriminant))
        if walls is not None:
            xmin, ymin, xmax, ymax = walls
            for component, low, high, at in ((u[0], xmin, xmax, origin[0]),
                                              (u[1], ymin, ymax, origin[1])):  # fmt: skip
                if component > 0:
                    out[k] = min(out[k], float(high - at) / float(component))
                elif component < 0:
                    out[k] = min(out[k], float(low - at) / float(component))
    out[out > range_max] = np.inf
    return out


@settings(max_examples=60, deadline=None)
@given(
    disks=st.lists(
        st.tuples(st.floats(-6, 6), st.floats(-6, 6), st.floats(0.02, 1.5)), max_size=25
    ),
    origin=st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
    heading=st.floats(-math.pi, math.pi),
    fov=st.sampled_from([math.radians(270), 2 * math.pi, 1.0, 0.05]),
    beams=st.integers(2, 500),
    walls=st.booleans(),
)
def test_exact_casting_equals_each_beam_against_each_disk(
    disks, origin, heading, fov, beams, walls
):
    centers = np.array([d[:2] for d in disks]).reshape(-1, 2)
    radii = np.array([d[2] for d in disks])
    full = fov >= 2 * math.pi - 1e-9
    directions = heading + np.linspace(-fov / 2, fov / 2, beams, endpoint=not full)
    bounds = (-7.0, -7.0, 7.0, 7.0) if walls else None
    got = cast_exact(origin, directions, centers, radii, bounds, 8.0)
    want = _brute(np.array(origin), directions, centers, radii, bounds, 8.0)
    assert np.array_equal(np.isinf(got), np.isinf(want))
    np.testing.assert_allclose(got[np.isfinite(got)], want[np.isfinite(want)], atol=1e-9)


def test_a_disk_straight_ahead_is_at_its_distance_less_its_radius():
    directions = np.linspace(-0.1, 0.1, 3)
    ranges = cast_exact((1.0, 2.0), directions, np.array([[4.0, 2.0]]), np.array([0.5]), None, 30)
    assert ranges[1] == pytest.approx(2.5, abs=1e-12)
    # Off the centre line by 0.1 rad: the chord's near end, by the law of cosines.
    assert ranges[0] == pytest.approx(
        3 * math.cos(0.1) - math.sqrt(0.25 - (3 * math.sin(0.1)) ** 2)
    )


BARN = bundled_worlds()
BOUNDS = [-5.0, -1.0, 0.6, 15.0]


@pytest.mark.parametrize("world", [0, 100, 249])
def test_exact_casting_equals_pybullet_s_rays_on_barn_worlds_with_walls(world):
    (job,) = barn_jobs(
        BARN, [world], "exact",
        overrides={"sensor.lidar.noise": 0.0, "field.bounds": BOUNDS,
                   "sensor.lidar.height": 0.2},
    )  # fmt: skip
    scenario = job.world.load()
    lidar = lidar_for(scenario)
    plan = scenario.plan("exact")
    poses = plan.trajectory.sample(plan.trajectory.length / 5)
    centers = np.array([o.center for o in scenario.obstacles])
    radii = np.array([o.radius for o in scenario.obstacles])
    # Bullet's ray test on a cylinder is off by up to about a millimetre where the ray
    # grazes it, so that it may hit a disk the exact ray just passes, or miss one it just
    # touches: the exact ranges of disks 1.5 mm larger and smaller bracket such beams.
    grown, shrunk = (
        Lidar(lidar.spec, centers, radii + d, scenario.field.bounds) for d in (1.5e-3, -1.5e-3)
    )
    footprint = scenario.robot.geometry.footprint_radius
    agreeing = walls_seen = within = 0
    with World(scenario.sim.timestep, scenario.obstacles, bounds=scenario.field.bounds) as w:
        w.add_robot(scenario.robot.geometry, scenario.robot.start, scenario.robot.heading)
        for x, y, heading in poses:
            state = RobotState(x, y, heading, 0, 0, 0, (0, 0), (0, 0))
            ours = lidar.true_ranges(w, state)
            theirs = w.ray_ranges((x, y), heading + lidar.angles, 0.2, lidar.spec.range_max)
            low, high = grown.true_ranges(w, state), shrunk.true_ranges(w, state)
            # PyBullet's rays start outside the footprint, so they miss a disk within it.
            seen = low > footprint + 2e-3
            assert np.all(theirs[seen] >= low[seen] - 1e-3)
            assert np.all(theirs[seen] <= high[seen] + 1e-3)
            # Not grazing: the bracket spans little more than the 3 mm the radii changed by
            # (a beam that meets the disk within about 40 degrees of its normal).
            sharp = seen & (high - low < 4.5e-3)
            # Bullet's own ray test is off the closed form by a millimetre or two near grazing
            # (see the isolated cylinder below): 1.5 mm bounds every beam that is not
            # grazing, and 1 mm holds for nearly all.
            difference = np.abs(ours[sharp] - theirs[sharp])
            assert difference.max() <= 1.5e-3
            within += (difference <= 1e-3).sum()
            agreeing += sharp.sum()
            walls_seen += (
                np.isfinite(theirs).sum()
                - np.isfinite(
                    cast_exact((x, y), heading + lidar.angles, centers, radii, None, 30.0)
                ).sum()
            )
        beams = len(poses) * lidar.spec.beams
    # Most beams are not grazing, and the walls catch those that leave the field.
    assert agreeing > 0.6 * beams
    assert within >= 0.95 * agreeing
    assert walls_seen > 50


def test_bullet_s_ray_on_an_isolated_cylinder_is_what_bounds_the_cross_check():
    import pybullet

    client = pybullet.connect(pybullet.DIRECT)
    try:
        shape = pybullet.createCollisionShape(
            pybullet.GEOM_CYLINDER, radius=0.075, height=1.0, physicsClientId=client
        )
        pybullet.createMultiBody(0, shape, basePosition=[2, 0, 0.5], physicsClientId=client)
        offsets = np.linspace(0.0, 0.074, 38)
        froms = [[0.0, float(y), 0.2] for y in offsets]
        tos = [[30.0, float(y), 0.2] for y in offsets]
        hits = pybullet.rayTestBatch(froms, tos, physicsClientId=client)
    finally:
        pybullet.disconnect(client)
    bullet = np.array([hit[2] * 30.0 for hit in hits])
    closed_form = 2.0 - np.sqrt(0.075**2 - offsets**2)
    disk, radius = np.array([[2.0, 0.0]]), np.array([0.075])
    ours = np.array([cast_exact((0.0, y), np.zeros(1), disk, radius, None, 30)[0] for y in offsets])
    np.testing.assert_allclose(ours, closed_form, atol=1e-12)
    error = np.abs(bullet - closed_form)
    # Exact head-on, a millimetre or two off where the ray grazes the cylinder.
    assert error[0] < 1e-9 and 1e-3 < error.max() < 3e-3


def test_the_noise_is_seeded_and_of_its_stated_size():
    data = {"robot": {"start": [0, 0]}, "goal": {"position": [1, 0]},
            "field": {"bounds": [-5, -5, 5, 5]}, "sensor": {"lidar": {"noise": 0.01}}}  # fmt: skip
    scenario = parse_scenario(data, "n.toml")
    state = RobotState(0.0, 0.0, 0.3, 0, 0, 0, (0, 0), (0, 0))
    first, second = (lidar_for(scenario).read(None, state, 0.0) for _ in range(2))
    np.testing.assert_array_equal(first.ranges, second.ranges)
    truth = lidar_for(scenario).true_ranges(None, state)
    errors = first.ranges - truth
    assert abs(errors.std() - 0.01) < 0.001 and abs(errors.mean()) < 0.002
    other = parse_scenario(data, "n.toml", {"sensor.lidar.seed": 1})
    assert not np.array_equal(lidar_for(other).read(None, state, 0.0).ranges, first.ranges)


def test_a_run_reads_the_lidar_at_its_rate_and_the_scan_sees_the_walls():
    data = {"robot": {"start": [0, 0], "speed": 0.5}, "goal": {"position": [1.5, 0]},
            "field": {"bounds": [-1, -1, 2.5, 1]},
            "sensor": {"lidar": {"rate": 20.0, "noise": 0.0, "beams": 360}}}  # fmt: skip
    scenario = parse_scenario(data, "l.toml")
    log = StepLog()

    class Still:
        period = 1 / 240

        def command(self, observation):
            from sim.core.loop import WheelCommand

            return WheelCommand(0.0, 0.0)

    driven = drive(scenario, Still(), max_time=0.5, observers=[log])
    times = sorted({o.readings[LIDAR].time for o, _ in log.steps})
    assert times == pytest.approx([k * 12 / 240 for k in range(len(times))])
    assert len(times) == 10 and driven.loop.steps == 120
    scan = log.steps[-1][0].readings[LIDAR].value
    # Standing at the origin facing +x: the xmax wall 2.5 m ahead, the ymax wall 1 m left.
    assert scan.ranges[len(scan.ranges) // 2] == pytest.approx(2.5, abs=2e-3)
    left = np.argmin(np.abs(scan.angles - math.pi / 2))
    assert scan.ranges[left] == pytest.approx(1.0, abs=2e-3)


def test_a_lidar_needs_the_world_to_cast_with_pybullet():
    data = {"robot": {"start": [0, 0]}, "goal": {"position": [1, 0]},
            "sensor": {"lidar": {"caster": "pybullet"}}}  # fmt: skip
    lidar = lidar_for(parse_scenario(data, "p.toml"))
    assert isinstance(lidar, Lidar)
    with pytest.raises(ValueError, match="needs the world"):
        lidar.true_ranges(None, RobotState(0, 0, 0, 0, 0, 0, (0, 0), (0, 0)))


def _spec(**changes):
    from sim.core.scenario import LidarSpec

    fields = {"beams": 8, "fov": math.pi, "range_min": 0.05, "range_max": 10.0, "rate": 10.0,
              "noise": 0.0, "seed": 0, "mount": (0.0, 0.0), "mount_yaw": 0.0, "height": 0.2,
              "caster": "exact"}  # fmt: skip
    return LidarSpec(**{**fields, **changes})


def _ring(count: int, distance: float, radius: float, phase: float = 0.0):
    bearings = phase + np.arange(count) * 2 * math.pi / count
    centers = distance * np.column_stack([np.cos(bearings), np.sin(bearings)])
    return centers, np.full(count, radius)


@pytest.mark.parametrize("heading", [-10.0, -math.pi, 0.0, 3.0, math.pi, 10.0, 25.0])
@pytest.mark.parametrize(
    ("fov", "beams"), [(2 * math.pi, 360), (math.radians(270), 271), (1.0, 41)]
)
def test_a_turned_scan_sees_what_each_of_its_beams_sees(heading, fov, beams):
    full = fov >= 2 * math.pi - 1e-9
    directions = heading + np.linspace(-fov / 2, fov / 2, beams, endpoint=not full)
    # Disks all round, one of them straddling the back of the scan.
    centers, radii = _ring(12, 3.0, 0.4, heading + 0.05)
    behind = heading + math.pi - 0.02
    back = 2.5 * np.array([[math.cos(behind), math.sin(behind)]])
    centers, radii = np.vstack([centers, back]), np.append(radii, 0.5)
    got = cast_exact((0.0, 0.0), directions, centers, radii, None, 8.0)
    want = _brute(np.zeros(2), directions, centers, radii, None, 8.0)
    assert np.array_equal(np.isinf(got), np.isinf(want))
    np.testing.assert_allclose(got[np.isfinite(got)], want[np.isfinite(want)], atol=1e-9)
    # The same scene turned by a quarter gives the same ranges.
    turn = np.array([[0.0, -1.0], [1.0, 0.0]])
    turned = cast_exact((0.0, 0.0), directions + math.pi / 2, centers @ turn.T, radii, None, 8.0)
    np.testing.assert_allclose(turned, got, atol=1e-9)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_beam_tangent_to_a_disk_touches_it_and_one_past_it_misses(side):
    # The beam along +x grazes the disk of radius 1 at (5, ±1) at (5, 0).
    directions = np.linspace(-0.5, 0.5, 11)
    assert directions[5] == 0.0
    centers, radii = np.array([[5.0, side]]), np.array([1.0])
    ranges = cast_exact((0.0, 0.0), directions, centers, radii, None, 10.0)
    assert ranges[5] == 5.0
    assert np.isinf(ranges[5 - int(side)])  # turned away from the disk
    # Turned away by 1e-12 rad, within the culling's slack: a miss, not a NaN.
    away = cast_exact((0.0, 0.0), directions - side * 1e-12, centers, radii, None, 10.0)
    assert np.isinf(away[5]) and not np.isnan(away).any()


def test_a_disk_at_the_range_limit_is_seen_and_one_beyond_it_is_not():
    directions = np.array([0.0, 0.1])
    at = cast_exact((0.0, 0.0), directions, np.array([[3.0, 0.0]]), np.array([1.0]), None, 2.0)
    assert at[0] == 2.0
    beyond = cast_exact(
        (0.0, 0.0), directions, np.array([[3.0 + 1e-9, 0.0]]), np.array([1.0]), None, 2.0
    )
    assert np.isinf(beyond).all()


def test_a_single_beam_casts_along_its_direction():
    ranges = cast_exact((1.0, 1.0), np.array([math.pi / 2]), np.array([[1.0, 4.0]]),
                        np.array([0.5]), (-2.0, -2.0, 2.0, 6.0), 10.0)  # fmt: skip
    assert ranges.tolist() == [2.5]
    wall = cast_exact((1.0, 1.0), np.array([-math.pi / 2]), np.array([[1.0, 4.0]]),
                      np.array([0.5]), (-2.0, -2.0, 2.0, 6.0), 10.0)  # fmt: skip
    assert wall.tolist() == [pytest.approx(3.0)]


def test_the_scan_s_points_are_where_its_beams_hit():
    scan = LidarScan((1.0, -2.0, 0.5), np.array([-0.25, 0.0, 1.0]), np.array([2.0, np.inf, 0.5]))
    points = scan.points()
    np.testing.assert_allclose(
        points,
        [[1.0 + 2.0 * math.cos(0.25), -2.0 + 2.0 * math.sin(0.25)],
         [1.0 + 0.5 * math.cos(1.5), -2.0 + 0.5 * math.sin(1.5)]],
        rtol=1e-12,
    )  # fmt: skip
    # A scan of a ring of disks: every point lies on a disk's surface.
    centers, radii = _ring(6, 3.0, 0.5)
    lidar = Lidar(_spec(beams=720, fov=2 * math.pi), centers, radii)
    state = RobotState(0.5, -0.25, 2.0, 0, 0, 0, (0, 0), (0, 0))
    points = lidar.read(None, state, 0.0).points()
    assert len(points) > 50
    gaps = np.hypot(*(points[:, None, :] - centers[None, :, :]).transpose(2, 0, 1)) - radii
    np.testing.assert_allclose(np.abs(gaps).min(axis=1), 0.0, atol=1e-9)


@pytest.mark.parametrize(
    ("fov", "beams", "angles"),
    [
        (math.pi, 5, [-math.pi / 2, -math.pi / 4, 0.0, math.pi / 4, math.pi / 2]),
        (2 * math.pi, 4, [-math.pi, -math.pi / 2, 0.0, math.pi / 2]),
        (2 * math.pi - 1e-10, 4, [-math.pi, -math.pi / 2, 0.0, math.pi / 2]),
        (2 * math.pi - 1e-9, 4, [-math.pi, -math.pi / 2, 0.0, math.pi / 2]),
        (2 * math.pi - 1e-8, 3, [-math.pi, 0.0, math.pi]),
        (1.0, 1, [0.0]),
        (2 * math.pi, 1, [0.0]),
    ],
)
def test_the_beams_spread_over_the_field_of_view(fov, beams, angles):
    lidar = Lidar(_spec(fov=fov, beams=beams), np.empty((0, 2)), np.empty(0))
    np.testing.assert_allclose(lidar.angles, angles, atol=1e-8)
    assert lidar.period == 0.1


def test_the_mounted_lidar_looks_from_its_mount_and_drops_short_readings():
    spec = _spec(beams=1, fov=0.0, mount=(0.25, 0.125), mount_yaw=math.pi / 2, range_min=1.0)
    # Facing +y, the lidar is at (1 - 0.125, 2 + 0.25), looking along -x at a disk.
    lidar = Lidar(spec, np.array([[-3.0, 2.25]]), np.array([0.5]))
    state = RobotState(1.0, 2.0, math.pi / 2, 0, 0, 0, (0, 0), (0, 0))
    x, y, heading = lidar.origin(state)
    assert (x, y, heading) == pytest.approx((0.875, 2.25, math.pi))
    assert lidar.read(None, state, 0.0).ranges.tolist() == [pytest.approx(3.375)]
    near = Lidar(spec, np.array([[0.0, 2.25]]), np.array([0.5]))
    assert np.isinf(near.read(None, state, 0.0).ranges).all()  # 0.375 m, below range_min


@pytest.mark.parametrize("heading", [0.3, 2.0, -2.5])
def test_the_mount_turns_with_the_robot(heading):
    spec = _spec(beams=1, fov=0.0, mount=(0.25, 0.125), mount_yaw=0.5)
    lidar = Lidar(spec, np.empty((0, 2)), np.empty(0))
    state = RobotState(1.0, -2.0, heading, 0, 0, 0, (0, 0), (0, 0))
    # The mount offset turned by the heading: its length and its bearing are kept.
    x, y, yaw = lidar.origin(state)
    offset = np.array([x - 1.0, y + 2.0])
    assert np.hypot(*offset) == pytest.approx(math.hypot(0.25, 0.125))
    bearing = math.atan2(offset[1], offset[0]) - heading
    assert math.remainder(bearing - math.atan2(0.125, 0.25), 2 * math.pi) == pytest.approx(0.0)
    assert yaw == pytest.approx(heading + 0.5)


def test_the_scenario_s_lidar_casts_against_its_obstacles_and_walls():
    data = {"robot": {"start": [0, 0]}, "goal": {"position": [1, 0]},
            "obstacles": [{"center": [0.0, 2.0], "radius": 0.5}],
            "field": {"bounds": [-3, -3, 3, 3]},
            "sensor": {"lidar": {"noise": 0.0, "beams": 4, "fov": 2 * math.pi}}}  # fmt: skip
    lidar = lidar_for(parse_scenario(data, "s.toml"))
    ranges = lidar.true_ranges(None, RobotState(0, 0, 0, 0, 0, 0, (0, 0), (0, 0)))
    np.testing.assert_allclose(ranges, [3.0, 3.0, 3.0, 1.5])  # at -pi, -pi / 2, 0, pi / 2
    assert lidar_for(parse_scenario({k: v for k, v in data.items() if k != "sensor"}, "s")) is None


@pytest.mark.parametrize("radius", [0.1512167147265983, 0.3, 1 / 3, 0.7071067811865476, 2.5])
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_beam_grazing_a_disk_is_a_hit_whatever_the_round_off(radius, side):
    # The beam along +x touches the disk of `radius` centred `radius` off the axis at x = 4.
    centers = np.array([[4.0, side * radius]])
    ranges = cast_exact((0.0, 0.0), np.array([-2.0, 0.0, 2.0]), centers, np.array([radius]),
                        None, 8.0)  # fmt: skip
    assert ranges[1] == 4.0
