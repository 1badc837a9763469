"""`exact` against an independent tangent visibility graph, on fixed worlds chosen to reach
every path of its search: length, reachability, clearance, G1 joints and the field's walls."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import pytest

from planner import Arc, Disk, Line, Problem, plan
from tests.planner.reference import World, shortest_length

#: Relative agreement of lengths: both solve the same geometry in floating point, and
#: agree to about 1e-15 here; a wrong turn anywhere costs far more than 1e-9.
LENGTH_REL = 1e-9
#: Joints and ends, relative to the world's size, and the heading gap [rad] at a joint.
POSITION_REL = 1e-9
HEADING_TOL = 1e-9
#: How deep, relative to the world's size, a path may run into a disk: `exact` lets a
#: segment graze a disk by its contact tolerance (2e-8 of half the world's size).
DEPTH_REL = 1e-8


@dataclass(frozen=True)
class Case:
    """A named world, and what it is there to show: ``"no-path"`` (walled in),
    ``"straight"`` (the goal in plain sight) or ``"wraps"`` (an arc of more than half a
    circle), or None."""

    name: str
    problem: Problem
    shows: str | None = None


def _disks(rng, count: int, low, high, radii=(0.15, 0.8)) -> list[Disk]:
    """`count` disks with centres uniform in the square [low, high]²."""
    centers = rng.uniform(low, high, (count, 2))
    return [Disk(tuple(c), r) for c, r in zip(centers, rng.uniform(*radii, count), strict=True)]


def _clusters(rng, groups: int, size: int, half: float) -> list[Disk]:
    """Disks crowded round points on the diagonal from (-half, -half) to (half, half): they
    overlap into walls, notches and pockets across the way."""
    disks = []
    for _ in range(groups):
        middle = np.full(2, rng.uniform(-0.7, 0.7) * half) + rng.uniform(-0.2, 0.2, 2) * half
        spread = rng.uniform(0.4, 1.2)
        offsets = rng.uniform(-spread, spread, (size, 2))
        radii = rng.uniform(0.2, 0.6, size)
        disks += [Disk(tuple(middle + o), r) for o, r in zip(offsets, radii, strict=True)]
    return disks


def _free_point(rng, disks, inflation, low, high, bounds=None) -> tuple[float, float]:
    """A point at least 1e-3 outside every inflated disk (and inside the walls)."""
    centers = np.array([d.center for d in disks]).reshape(-1, 2)
    radii = np.array([d.radius for d in disks]) + inflation
    lo, hi = np.array(low, float), np.array(high, float)
    if bounds is not None:
        lo = np.maximum(lo, np.array(bounds[:2]) + inflation + 1e-3)
        hi = np.minimum(hi, np.array(bounds[2:]) - inflation - 1e-3)
    while True:
        p = rng.uniform(lo, hi)
        if (np.hypot(*(centers - p).T) - radii >= 1e-3).all():
            return (float(p[0]), float(p[1]))


def _random_world(name, seed, scattered, groups=0, size=0, inflation=0.1, half=5.0, bounds=None):
    """Scattered disks and clusters in a square of side 2 `half`, start and goal drawn near
    opposite corners so that the way between them crosses it."""
    rng = np.random.default_rng(seed)
    disks = _disks(rng, scattered, -half, half) + _clusters(rng, groups, size, half)
    corner = (-half, -half * 0.6)
    start = _free_point(rng, disks, inflation, (corner[0],) * 2, (corner[1],) * 2, bounds)
    goal = _free_point(rng, disks, inflation, (-corner[1],) * 2, (-corner[0],) * 2, bounds)
    return Case(name, Problem(start, goal, tuple(disks), inflation, bounds))


def _ring(center, radius: float, count: int, disk_radius: float, skip=()) -> list[Disk]:
    angles = np.linspace(0, 2 * math.pi, count, endpoint=False)
    return [
        Disk((center[0] + radius * math.cos(a), center[1] + radius * math.sin(a)), disk_radius)
        for k, a in enumerate(angles)
        if k not in skip
    ]


def _clear_line(seed: int) -> Case:
    rng = np.random.default_rng(seed)
    start, goal = np.array([-4.0, -3.0]), np.array([4.0, 2.5])
    direction = (goal - start) / np.linalg.norm(goal - start)
    disks = []
    for disk in _disks(rng, 40, -5, 5):
        offset = np.asarray(disk.center) - start
        off_line = abs(offset[0] * direction[1] - offset[1] * direction[0])
        if off_line > disk.radius + 0.15:
            disks.append(disk)
    return Case("clear-line", Problem(tuple(start), tuple(goal), tuple(disks), 0.1), "straight")


def _walled_in(seed: int, enclose: str) -> Case:
    """The start or the goal inside a ring of overlapping disks, others scattered outside."""
    rng = np.random.default_rng(seed)
    wall = _ring((1.0, 0.5), 1.6, 14, 0.35)
    outside = [d for d in _disks(rng, 12, -5, 5) if math.dist(d.center, (1.0, 0.5)) > 3.0]
    inner, outer = (1.2, 0.3), (-4.5, -4.0)
    start, goal = (inner, outer) if enclose == "start" else (outer, inner)
    problem = Problem(start, goal, tuple(wall + outside), 0.05)
    return Case(f"walled-in-{enclose}", problem, "no-path")


def _ring_with_gap(seed: int) -> Case:
    """The goal inside a ring of overlapping disks with one left out: the way is its gap."""
    rng = np.random.default_rng(seed)
    wall = _ring((0.0, 0.0), 2.0, 16, 0.45, skip=(5,))
    outside = [d for d in _disks(rng, 20, -6, 6) if math.dist(d.center, (0, 0)) > 3.4]
    return Case("ring-with-gap", Problem((5.5, -5.0), (0.2, -0.1), tuple(wall + outside), 0.08))


def _near_disks(seed: int) -> Case:
    """Start and goal 1e-3 off a disk: their tangents leave almost along its boundary."""
    rng = np.random.default_rng(seed)
    start, goal = (-3.0 + 1.0 + 1e-3, 0.0), (3.0 - 0.8 - 1e-3, 0.4)
    around = [
        d
        for d in _disks(rng, 12, -2.5, 2.5)
        if min(d.signed_distance(start), d.signed_distance(goal)) > 0.5
    ]
    disks = (Disk((-3.0, 0.0), 0.9), Disk((3.0, 0.4), 0.7), *around)
    return Case("start-and-goal-near-disks", Problem(start, goal, disks, 0.1))


def _nested() -> Case:
    """Disks inside others, one touching its holder from within, one nearly a duplicate."""
    disks = (
        Disk((0.0, 0.0), 1.5),
        Disk((0.5, 0.2), 0.6),
        Disk((-0.9, 0.0), 0.6),  # touches the big disk from inside at (-1.5, 0)
        Disk((2.6, 1.2), 0.8),
        Disk((2.6, 1.2 + 1e-4), 0.8),
        Disk((2.8, 1.0), 0.3),
        Disk((-2.4, -1.6), 0.9),
        Disk((-2.2, -1.5), 0.4),
    )
    return Case("nested-disks", Problem((-4.0, 1.5), (4.5, -0.5), disks, 0.0))


def _touching_wall() -> Case:
    """Disks touching exactly in a vertical wall; the line through a pinch is blocked."""
    wall = tuple(Disk((0.0, 2.0 * k), 1.0) for k in range(-3, 4))
    return Case("touching-wall", Problem((-3.0, 1.0), (3.0, 1.0), wall, 0.0))


def _pinch(offset: float) -> Case:
    """Unit disks touching at (1, 0), start and goal straight above and below the pinch,
    `offset` to its left: hugging the left disk through the pinch would be shortest, but
    the way is round that disk's far side."""
    pair = (Disk((0.0, 0.0), 1.0), Disk((2.0, 0.0), 1.0))
    start, goal = (1.0 - offset, 2.0), (1.0 - offset, -2.0)
    return Case(f"pinch-{offset:g}", Problem(start, goal, pair, 0.0))


def _tiny_arc() -> Case:
    """A middle disk poking 3e-7 m above the common tangent of its neighbours: the path
    bends round it by an arc of 3e-7 rad, which a G1 path cannot leave out."""
    row = (Disk((-2.0, 0.0), 0.5), Disk((0.0, 0.0), 0.5 + 3e-7), Disk((2.0, 0.0), 0.5))
    return Case("tiny-arc", Problem((-3.0, 0.3), (3.0, 0.3), row, 0.0))


def _wrap() -> Case:
    """A wall from the side of a big disk: start and goal either side of it near the disk,
    so the way goes round the far side of the disk, more than half of it."""
    wall = tuple(Disk((1.25 + 0.3 * k, 0.0), 0.2) for k in range(14))
    return Case(
        "wraps-round-a-disk",
        Problem((1.5, 0.5), (1.5, -0.5), (Disk((0, 0), 1.2), *wall), 0.0),
        "wraps",
    )


def _giant(seed: int) -> Case:
    """One disk more than eight times the median among small ones, between start and goal:
    `exact`'s heuristic then takes the way round it."""
    rng = np.random.default_rng(seed)
    small = [
        d for d in _disks(rng, 30, -5, 5, radii=(0.1, 0.3)) if math.dist(d.center, (0, 0)) > 2.9
    ]
    disks = (Disk((0.0, 0.0), 2.5), *small)
    return Case("giant-disk", Problem((-4.5, 0.3), (4.5, -0.2), disks, 0.05))


def _peanut() -> Case:
    """Overlapping disks on the way: the path runs along both, joined by their outer tangent."""
    disks = (Disk((-0.7, 0.0), 1.0), Disk((0.7, 0.1), 1.0), Disk((0.0, -2.6), 0.5))
    return Case("overlapping-pair", Problem((-4.0, 0.3), (4.0, 0.0), disks, 0.1))


def _corridor(seed: int) -> Case:
    """A corridor whose walls cut through some disks."""
    rng = np.random.default_rng(seed)
    bounds = (0.0, 0.0, 12.0, 3.0)
    disks = [
        Disk((x, rng.uniform(-0.3, 3.3)), rng.uniform(0.3, 0.7)) for x in np.arange(1.5, 11, 1.3)
    ]
    start = _free_point(rng, disks, 0.15, (0.2, 0.2), (1.0, 2.8), bounds)
    goal = _free_point(rng, disks, 0.15, (11.0, 0.2), (11.8, 2.8), bounds)
    return Case(f"corridor-{seed}", Problem(start, goal, tuple(disks), 0.15, bounds))


def _closed_corridor() -> Case:
    """Two overlapping disks that reach from wall to wall: no way past them."""
    disks = (Disk((3.0, 1.0), 0.6), Disk((6.0, 0.3), 1.05), Disk((6.0, 2.2), 0.5))
    return Case(
        "corridor-closed",
        Problem((1.0, 1.0), (9.0, 1.5), disks, 0.2, (0.0, 0.0, 10.0, 3.0)),
        "no-path",
    )


def _narrow_corridor() -> Case:
    """Two disks that reach from the walls, 0.05 m apart: the way is between them."""
    disks = (Disk((3.0, 1.0), 0.6), Disk((6.0, 0.3), 0.95), Disk((6.0, 2.2), 0.5))
    return Case("corridor-gap", Problem((1.0, 1.0), (9.0, 1.5), disks, 0.2, (0.0, 0.0, 10.0, 3.0)))


CASES = [
    _clear_line(1),
    Case("one-disk", Problem((-3.0, 0.0), (3.0, 0.0), (Disk((0.0, 0.0), 0.95),), 0.05)),
    _random_world("scattered-10", 11, 10, inflation=0.0, half=3.0),
    _random_world("scattered-16", 12, 16, inflation=0.3),
    _random_world("scattered-24", 13, 24, inflation=0.05),
    _random_world("scattered-32", 14, 32, inflation=0.1),
    _random_world("scattered-40", 15, 40, inflation=0.2),
    _random_world("dense-40", 16, 40, inflation=0.1, half=3.5),
    _random_world("clusters-3x6", 21, 4, groups=3, size=6, inflation=0.1),
    _random_world("clusters-4x8", 22, 6, groups=4, size=8, inflation=0.05),
    _random_world("clusters-2x12", 23, 10, groups=2, size=12, inflation=0.2),
    _random_world("clusters-5x6", 24, 0, groups=5, size=6, inflation=0.0, half=3.5),
    _walled_in(31, "goal"),
    _walled_in(32, "start"),
    _ring_with_gap(33),
    _near_disks(34),
    _nested(),
    _touching_wall(),
    _pinch(1e-4),
    _pinch(5e-4),
    _tiny_arc(),
    _wrap(),
    _peanut(),
    _giant(35),
    _corridor(41),
    _corridor(42),
    _closed_corridor(),
    _narrow_corridor(),
    _random_world("bounded-20", 43, 20, inflation=0.1, half=4.0, bounds=(-4.0, -3.0, 4.0, 3.0)),
    _random_world(
        "bounded-clusters",
        44,
        6,
        groups=3,
        size=6,
        inflation=0.15,
        half=4.0,
        bounds=(-4.5, -4.0, 4.5, 4.0),
    ),
]


def _heading(segment, at_end: bool) -> np.ndarray:
    """Unit direction of travel at the segment's start or end."""
    if isinstance(segment, Line):
        d = np.subtract(segment.end, segment.start)
        return d / np.linalg.norm(d)
    angle = segment.start_angle + (segment.sweep if at_end else 0.0)
    return math.copysign(1.0, segment.sweep) * np.array([-math.sin(angle), math.cos(angle)])


def _distances(segment, points: np.ndarray) -> np.ndarray:
    """Distances [m] from each of `points` (n, 2) to the segment, exactly."""
    if isinstance(segment, Line):
        a, b = np.array(segment.start), np.array(segment.end)
        t = np.clip((points - a) @ (b - a) / max((b - a) @ (b - a), 1e-300), 0.0, 1.0)
        return np.hypot(*(points - (a + t[:, None] * (b - a))).T)
    # The nearest point of the circle, if the arc holds it, else the nearer end.
    rel = points - np.array(segment.center)
    towards = np.arctan2(rel[:, 1], rel[:, 0])
    low = min(segment.start_angle, segment.start_angle + segment.sweep)
    on_arc = (towards - low) % (2 * math.pi) <= abs(segment.sweep)
    ends = np.array([segment.start, segment.end])
    to_ends = np.hypot(*(points[:, None, :] - ends[None]).transpose(2, 0, 1)).min(axis=1)
    return np.where(on_arc, np.abs(np.hypot(*rel.T) - segment.radius), to_ends)


def _extent(segment) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest x and y the segment reaches."""
    points = [segment.start, segment.end]
    if isinstance(segment, Arc):
        low = min(segment.start_angle, segment.start_angle + segment.sweep)
        for k in range(4):
            if (k * math.pi / 2 - low) % (2 * math.pi) <= abs(segment.sweep):
                points.append(segment.point_at_angle(k * math.pi / 2))
    return np.min(points, axis=0), np.max(points, axis=0)


def _faults(problem: Problem, trajectory) -> list[str]:
    """What is wrong with a planned path, checked without the planner's own code."""
    world = World.of(problem)
    tol = POSITION_REL * world.scale
    segments = trajectory.segments
    faults = []
    if math.dist(segments[0].start, problem.start) > tol:
        faults.append(f"starts at {segments[0].start}, not {problem.start}")
    if math.dist(segments[-1].end, problem.goal) > tol:
        faults.append(f"ends at {segments[-1].end}, not {problem.goal}")
    for k, (a, b) in enumerate(itertools.pairwise(segments)):
        gap = math.dist(a.end, b.start)
        u, v = _heading(a, at_end=True), _heading(b, at_end=False)
        turn = abs(math.atan2(u[0] * v[1] - u[1] * v[0], u @ v))
        if gap > tol or turn > HEADING_TOL:
            faults.append(f"joint {k}: {gap:.3g} m apart, heading turns {turn:.3g} rad")
    for k, segment in enumerate(segments):
        if len(world.radii):
            depth = world.radii - _distances(segment, world.centers)
            if depth.max() > DEPTH_REL * world.scale:
                faults.append(f"segment {k} runs {depth.max():.3g} m into disk {depth.argmax()}")
        if isinstance(segment, Arc):
            off = np.hypot(*(world.centers - segment.center).T) + abs(world.radii - segment.radius)
            if not len(off) or off.min() > tol:
                faults.append(f"arc {k} lies on no obstacle's circle")
        if world.box is not None:
            low, high = _extent(segment)
            if (low < world.box[:2] - tol).any() or (high > world.box[2:] + tol).any():
                faults.append(f"segment {k} leaves the field: {low}..{high}")
    return faults


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_exact_is_the_reference_shortest_path(case):
    problem = case.problem
    expected = shortest_length(problem)
    result = plan(problem, "exact")
    if case.shows == "no-path":
        assert expected == math.inf, "the world was meant to be walled in"
    assert result.found == math.isfinite(expected), (expected, result.length)
    if not result.found:
        assert result.trajectory is None
        return
    trajectory = result.trajectory
    assert result.length == pytest.approx(expected, rel=LENGTH_REL, abs=0)
    assert sum(s.length for s in trajectory.segments) == pytest.approx(result.length, rel=1e-12)
    assert _faults(problem, trajectory) == []
    if case.shows == "straight":
        assert expected == pytest.approx(math.dist(problem.start, problem.goal), rel=1e-12)
        assert len(trajectory.segments) == 1
    if case.shows == "wraps":
        assert max(abs(s.sweep) for s in trajectory.segments if isinstance(s, Arc)) > math.pi


@pytest.mark.parametrize(("d", "radius"), [(3.0, 1.0), (2.0, 1.9)])
def test_the_reference_gives_the_closed_form_round_one_disk(d, radius):
    # Tangent, arc, tangent round a disk of radius R midway between points d from its centre.
    problem = Problem((-d, 0.0), (d, 0.0), (Disk((0.0, 0.0), radius),))
    expected = 2 * math.sqrt(d * d - radius**2) + radius * (math.pi - 2 * math.acos(radius / d))
    assert shortest_length(problem) == pytest.approx(expected, rel=1e-12)
