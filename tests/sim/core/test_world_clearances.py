"""The world's geometry numbers: clearances to disks and walls, the wall boxes, ray ranges,
the compact grouping of cylinders and which bodies a contact query asks about."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from planner import Disk
from sim.core.robot import load_robot_geometry
from sim.core.world import (
    WALL_HEIGHT,
    WALL_THICKNESS,
    WALLS,
    World,
    _spatial_groups,
    surface_clearances,
)

BOUNDS = (-1.0, 2.0, 3.0, 7.5)


def _brute_clearance(point, centers, radii, bounds) -> float:
    """The same clearance by a plain loop: each surface's distance, then the least."""
    x, y = point
    gaps = [math.hypot(x - cx, y - cy) - r for (cx, cy), r in zip(centers, radii, strict=True)]
    if bounds is not None:
        xmin, ymin, xmax, ymax = bounds
        gaps += [x - xmin, y - ymin, xmax - x, ymax - y]
    return min(gaps, default=math.inf)


def _rotated(points, quarter_turns: int) -> np.ndarray:
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    for _ in range(quarter_turns):
        points = np.column_stack([-points[:, 1], points[:, 0]])
    return points


def _rotated_bounds(bounds, quarter_turns: int):
    xmin, ymin, xmax, ymax = bounds
    for _ in range(quarter_turns):
        xmin, ymin, xmax, ymax = -ymax, xmin, -ymin, xmax
    return xmin, ymin, xmax, ymax


@pytest.fixture(scope="module")
def field():
    rng = np.random.default_rng(3)
    centers = rng.uniform((-1.0, 2.0), (3.0, 7.5), size=(25, 2))
    radii = rng.uniform(0.05, 0.4, size=25)
    points = rng.uniform((-1.5, 1.5), (3.5, 8.0), size=(60, 2))
    return centers, radii, points


@pytest.mark.parametrize("bounds", [None, BOUNDS])
def test_clearances_match_a_plain_loop(field, bounds):
    centers, radii, points = field
    got = surface_clearances(points, centers, radii, bounds)
    want = [_brute_clearance(p, centers, radii, bounds) for p in points]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    # Some points lie outside the walls or inside a disk: those are negative.
    assert (got < 0).any() and (got > 0).any()


@pytest.mark.parametrize("quarter_turns", [1, 2, 3])
def test_a_rotated_field_has_the_same_clearances(field, quarter_turns):
    centers, radii, points = field
    original = surface_clearances(points, centers, radii, BOUNDS)
    turned = surface_clearances(
        _rotated(points, quarter_turns), _rotated(centers, quarter_turns), radii,
        _rotated_bounds(BOUNDS, quarter_turns),
    )  # fmt: skip
    np.testing.assert_allclose(turned, original, rtol=0, atol=1e-12)


def test_a_mirrored_field_has_the_same_clearances(field):
    centers, radii, points = field
    original = surface_clearances(points, centers, radii, BOUNDS)
    xmin, ymin, xmax, ymax = BOUNDS
    mirror = np.array([-1.0, 1.0])
    mirrored = surface_clearances(
        points * mirror, centers * mirror, radii, (-xmax, ymin, -xmin, ymax)
    )
    np.testing.assert_allclose(mirrored, original, rtol=0, atol=1e-12)


def test_each_wall_face_alone_sets_the_clearance_near_it():
    # (-1, 2)-(3, 7.5): points 0.25 inside each face, midway along it, and 0.25 beyond.
    inside = [(-0.75, 4.75), (1.0, 2.25), (2.75, 4.75), (1.0, 7.25)]
    outside = [(-1.25, 4.75), (1.0, 1.75), (3.25, 4.75), (1.0, 7.75)]
    np.testing.assert_allclose(surface_clearances(inside, (), (), BOUNDS), [0.25] * 4)
    np.testing.assert_allclose(surface_clearances(outside, (), (), BOUNDS), [-0.25] * 4)
    with World(bounds=BOUNDS) as world:
        np.testing.assert_allclose(world.wall_clearances(inside), [0.25] * 4)
        np.testing.assert_allclose(world.clearances(outside), [-0.25] * 4)
    with World() as world:
        assert np.isinf(world.wall_clearances(inside)).all()


def test_a_disk_and_a_wall_each_win_where_they_are_nearer():
    disks = [Disk((1.0, 4.0), 0.5)]
    with World(obstacles=disks, bounds=BOUNDS) as world:
        # 0.1 from the disk (1.5 from a wall); 0.2 from the wall at ymin (1.3 from the disk).
        got = world.clearances([(1.0, 4.6), (1.0, 2.2)])
        np.testing.assert_allclose(got, [0.1, 0.2], atol=1e-12)
        # The disk's interior: 0.5 deep at its centre.
        assert world.clearances([(1.0, 4.0)])[0] == pytest.approx(-0.5)


def test_many_points_over_many_disks_are_computed_in_blocks():
    # 300 001 disks make blocks of 3 points: 10 points take four blocks, the last short.
    centers = np.column_stack([np.arange(300_001) * 1.0 + 10.0, np.zeros(300_001)])
    radii = np.full(300_001, 0.25)
    points = np.column_stack([np.arange(10) * 0.5, np.ones(10)])
    got = surface_clearances(points, centers, radii)
    # The nearest disk is the first, at (10, 0).
    want = np.hypot(points[:, 0] - 10.0, 1.0) - 0.25
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_more_disks_than_a_block_holds_points_still_answer():
    # Over a million disks: a block of one point each.
    count = 1_000_001
    centers = np.column_stack([np.full(count, 5.0), np.zeros(count)])
    radii = np.full(count, 1.0)
    got = surface_clearances([(0.0, 0.0), (8.0, 0.0)], centers, radii)
    np.testing.assert_allclose(got, [4.0, 2.0])


def test_groups_are_compact_quarters_of_a_square_grid():
    # An 8 x 8 grid halved across x, then each half across y: four 4 x 4 blocks.
    xs, ys = np.meshgrid(np.arange(8.0), np.arange(8.0))
    centers = np.column_stack([xs.ravel(), ys.ravel()])
    groups = _spatial_groups(centers, 16)
    assert len(groups) == 4
    for group in groups:
        points = centers[group]
        assert len(group) == 16
        np.testing.assert_array_equal(points.max(axis=0) - points.min(axis=0), [3.0, 3.0])
    np.testing.assert_array_equal(np.sort(np.concatenate(groups)), np.arange(64))


@pytest.mark.parametrize("along", [0, 1])
def test_a_row_of_cylinders_is_cut_into_consecutive_runs(along):
    # 40 points on a line far from the origin, in shuffled order: groups of 16, 16 and 8,
    # each a run of neighbours along the line, whichever axis the line follows.
    rng = np.random.default_rng(5)
    position = rng.permutation(40).astype(float)
    centers = np.full((40, 2), 100.0)
    centers[:, along] = position
    groups = _spatial_groups(centers, 16)
    assert sorted(len(g) for g in groups) == [8, 16, 16]
    runs = sorted(sorted(position[g].tolist()) for g in groups)
    assert runs == [list(range(0, 16)), list(range(16, 32)), list(range(32, 40))]


def test_few_cylinders_make_one_group_and_none_make_none():
    assert [g.tolist() for g in _spatial_groups(np.zeros((16, 2)), 16)] == [list(range(16))]
    assert _spatial_groups(np.zeros((0, 2)), 16) == []
    # 17: one full group and one of a single cylinder.
    centers = np.column_stack([np.arange(17.0), np.zeros(17)])
    assert sorted(len(g) for g in _spatial_groups(centers, 16)) == [1, 16]


def test_walls_are_boxes_outside_the_bounds_closing_the_corners():
    xmin, ymin, xmax, ymax = BOUNDS
    t = WALL_THICKNESS
    want = {  # (low x, low y, high x, high y) of each wall's box
        "xmin": (xmin - t, ymin - t, xmin, ymax + t),
        "ymin": (xmin - t, ymin - t, xmax + t, ymin),
        "xmax": (xmax, ymin - t, xmax + t, ymax + t),
        "ymax": (xmin - t, ymax, xmax + t, ymax + t),
    }
    with World(bounds=BOUNDS) as world:
        assert len(world.wall_bodies) == 4
        for name, body in zip(WALLS, world.wall_bodies, strict=True):
            client = world.client
            (x, y, z), _ = pybullet.getBasePositionAndOrientation(body, physicsClientId=client)
            (shape,) = pybullet.getCollisionShapeData(body, -1, physicsClientId=client)
            assert shape[2] == pybullet.GEOM_BOX
            dx, dy, dz = shape[3]  # full extents
            low_x, low_y, high_x, high_y = want[name]
            assert (x - dx / 2, y - dy / 2, x + dx / 2, y + dy / 2) == pytest.approx(
                (low_x, low_y, high_x, high_y), abs=1e-9
            ), name
            assert (z - dz / 2, z + dz / 2) == pytest.approx((0.0, WALL_HEIGHT), abs=1e-9)
            assert pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[0] == 0.0


def _ray_to_walls(origin, angle, bounds) -> float:
    """Distance from `origin` inside `bounds` along `angle` to the first wall face."""
    x, y = origin
    xmin, ymin, xmax, ymax = bounds
    c, s = math.cos(angle), math.sin(angle)
    times = []
    if c > 1e-12:
        times.append((xmax - x) / c)
    if c < -1e-12:
        times.append((xmin - x) / c)
    if s > 1e-12:
        times.append((ymax - y) / s)
    if s < -1e-12:
        times.append((ymin - y) / s)
    return min(times)


def test_rays_measure_the_distance_to_the_walls_in_every_direction():
    # More rays than one rayTestBatch call answers (16 383), so the last come from a second.
    origin = (0.2, 3.1)
    angles = np.linspace(-math.pi, math.pi, 16_384 + 21, endpoint=False)
    with World(bounds=BOUNDS) as world:
        got = world.ray_ranges(origin, angles, 0.1, 20.0)
    want = [_ray_to_walls(origin, a, BOUNDS) for a in angles]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-4)


def test_rays_beyond_their_range_or_over_a_low_wall_see_nothing():
    origin = (0.2, 3.1)
    angles = np.array([0.0, math.pi / 2, math.pi, -math.pi / 2])
    # Gaps: 2.8 to xmax, 4.4 to ymax, 1.2 to xmin, 1.1 to ymin.
    with World(bounds=BOUNDS) as world:
        got = world.ray_ranges(origin, angles, 0.1, 2.0)
        np.testing.assert_allclose(got, [math.inf, math.inf, 1.2, 1.1], atol=1e-4)
        above = world.ray_ranges(origin, angles, WALL_HEIGHT + 0.05, 20.0)
        assert np.isinf(above).all()


def test_rays_from_a_robot_start_outside_it_and_still_measure_from_its_centre():
    geometry = load_robot_geometry()
    disk = Disk((1.5, 0.0), 0.25)
    with World(obstacles=[disk], bounds=(-3.0, -2.0, 4.0, 2.0)) as world:
        world.add_robot(geometry, (0.0, 0.0), 0.0)
        angles = np.array([0.0, math.pi / 2, math.pi])
        got = world.ray_ranges((0.0, 0.0), angles, 0.05, 10.0)
        np.testing.assert_allclose(got, [1.25, 2.0, 3.0], atol=1e-4)
        # A ray passing 0.15 from the disk's centre enters it 0.2 before the nearest point.
        angle = math.asin(0.1)
        want = 1.5 * math.cos(angle) - math.sqrt(0.25**2 - 0.15**2)
        got = world.ray_ranges((0.0, 0.0), [angle], 0.05, 10.0)[0]
        # Bullet's cylinder is met up to a millimetre off where the ray meets it obliquely.
        assert got == pytest.approx(want, abs=2e-3)


def _dense_world_and_walk():
    rng = np.random.default_rng(11)
    disks = [
        Disk((float(x), float(y)), float(r))
        for x, y, r in zip(
            rng.uniform(0.0, 6.0, 120), rng.uniform(0.0, 3.0, 120), rng.uniform(0.03, 0.2, 120),
            strict=True,
        )
    ]  # fmt: skip
    steps = rng.normal(0.0, 0.09, size=(400, 2))
    walk = np.cumsum(steps, axis=0) + np.array([3.0, 1.5])
    walk[:, 0] = np.clip(walk[:, 0], -0.2, 6.2)
    walk[:, 1] = np.clip(walk[:, 1], -0.2, 3.2)
    return disks, walk


def test_the_bodies_within_reach_are_those_a_plain_search_finds():
    geometry = load_robot_geometry()
    disks, walk = _dense_world_and_walk()
    centers = np.array([d.center for d in disks])
    radii = np.array([d.radius for d in disks])
    bounds = (0.0, 0.0, 6.0, 3.0)
    with World(obstacles=disks, bounds=bounds) as world:
        world.add_robot(geometry, (-1.0, -1.0), 0.0)
        reach = geometry.footprint_radius + 0.01
        body_of = {int(i): body for body, group in world._members.items() for i in group}
        seen_walls = seen_bodies = 0
        for x, y in walk:
            got = world._bodies_within_reach(float(x), float(y))
            gaps = np.hypot(centers[:, 0] - x, centers[:, 1] - y) - radii
            want = {body_of[int(i)] for i in np.nonzero(gaps <= reach)[0]}
            xmin, ymin, xmax, ymax = bounds
            wall_gaps = (x - xmin, y - ymin, xmax - x, ymax - y)
            walls = {w for w, gap in zip(world.wall_bodies, wall_gaps, strict=True) if gap <= reach}
            assert len(got) == len(set(got))
            assert set(got) == want | walls, (x, y)
            seen_walls += bool(walls)
            seen_bodies += bool(want)
        assert seen_walls > 10 and seen_bodies > 50


def test_reach_is_the_footprint_plus_the_margin_on_each_side_of_it():
    geometry = load_robot_geometry()
    reach = geometry.footprint_radius + 0.01
    disk = Disk((0.0, 0.0), 0.3)
    bounds = (-2.0, -2.0, 2.0, 2.0)
    with World(obstacles=[disk], bounds=bounds) as world:
        world.add_robot(geometry, (5.0, 5.0), 0.0)
        (body,) = world.obstacle_bodies
        assert world._bodies_within_reach(0.3 + reach - 1e-6, 0.0) == [body]
        assert world._bodies_within_reach(0.3 + reach + 1e-6, 0.0) == []
        xmax_wall = world.wall_bodies[WALLS.index("xmax")]
        ymin_wall = world.wall_bodies[WALLS.index("ymin")]
        assert world._bodies_within_reach(2.0 - reach + 1e-6, 0.0) == [xmax_wall]
        assert world._bodies_within_reach(2.0 - reach - 1e-6, 0.0) == []
        assert world._bodies_within_reach(1.0, -2.0 + reach - 1e-6) == [ymin_wall]


def test_a_contact_point_names_the_cylinder_whose_surface_it_is_on():
    # A large disk and a small one whose centre lies near the large one's surface.
    disks = [Disk((0.0, 0.0), 1.0), Disk((1.3, 0.0), 0.1), Disk((-3.0, 0.0), 0.5)]
    with World(obstacles=disks) as world:
        candidates = np.arange(3)
        assert world._nearest_surface((1.0, 0.0, 0.1), candidates) == 0
        assert world._nearest_surface((1.2, 0.0, 0.1), candidates) == 1
        assert world._nearest_surface((1.4, 0.0, 0.1), candidates) == 1
        assert world._nearest_surface((-2.5, 0.0, 0.1), candidates) == 2
        assert world._nearest_surface((-3.5, 0.0, 0.1), candidates) == 2
        # Among the candidates given only.
        assert world._nearest_surface((1.2, 0.0, 0.1), np.array([0, 2])) == 0
        assert world._nearest_surface((0.0, 1.0, 0.1), np.array([2, 1, 0])) == 0
