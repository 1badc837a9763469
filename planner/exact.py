"""The `exact` method: the globally shortest path in the full tangent graph of the inflated disks.

The graph's nodes are tangent points with a direction of travel around their circle, so every
path in it is G1 by construction. Its edges (an arc along a circle, then a tangent line) are
never built in full: that would be O(n²) tangents each checked against n disks. Instead A*
expands only promising nodes, and the collision check of a tangent is deferred until its far
end is first pushed (in fields small enough to check many tangents at once against every
disk) or popped. All edges into a node share that node's tangent line, so one failed check
removes the node for good and laziness costs no optimality. The heuristic is the distance to
the goal, around any disk much larger than the rest (`_Search._to_goal`): consistent, so the
result is still optimal.

In worlds of many disks, a node's tangents are only generated toward disks it could see: the
nearest disks shadow every direction a tangent can leave in beyond some distance (`_sight`),
and no tangent longer than that can be free. Of the circles in sight, those hidden behind the
nearest disks are left out too: every tangent toward them would enter a nearer disk first
(`_hidden`). In a dense world this keeps each expansion local.
"""

from __future__ import annotations

import functools
import heapq
import math
from dataclasses import dataclass

import networkx as nx
import numpy as np

from planner._boundary import BoundaryTable
from planner.budget import Budget, checked_budget_options
from planner.frame import Frame
from planner.geometry import (
    TAU,
    clipped,
    distances_around_disk,
    segments_enter_disks,
    tangent_normals,
)
from planner.obstacles import ObstacleField
from planner.problem import Problem, SearchTree
from planner.trajectory import Arc, Line, Trajectory

__all__ = ["Options", "solve"]

SIDES = (1, -1)
_SIDES = np.array(SIDES)


@dataclass(frozen=True, slots=True)
class Options:
    """Parameters of `exact`: only the bounds every method takes.

    Attributes
    ----------
    max_nodes : int
        Bound on the nodes the search verifies; the search stops there without a path.
    time_limit : float or None
        Bound [s] on the planning time.
    """

    max_nodes: int = 1_000_000
    time_limit: float | None = None

    def __post_init__(self) -> None:
        checked_budget_options(self)


@dataclass(slots=True)
class _Fan:
    """Every tangent leaving one circle on one side (or leaving the start), not yet checked
    against distant disks. Row k is node ``offset + k``: the tangent's far end, reached on
    side ``sides[k]`` of circle ``circles[k]`` (-1: the goal)."""

    offset: int
    circles: np.ndarray
    sides: np.ndarray
    departure_angles: np.ndarray
    arrival_angles: np.ndarray
    starts: np.ndarray
    ends: np.ndarray
    lengths: np.ndarray
    to_goal: np.ndarray

    @property
    def node_ids(self) -> np.ndarray:
        return self.offset + np.arange(len(self.circles))


#: Tangents are checked at once against the disks nearest the circle they leave; most
#: blocked tangents are blocked there, and the rest are checked lazily when popped. (Those
#: nearest their far end too would cost more than the pops they save.)
LOCAL_DISKS = 8

#: How many of the nearest disks `_sight` tries to shadow every direction with, and how
#: many further ones shadow the directions those leave open.
SHADOW_DISKS = 160
FAR_SHADOW_DISKS = 1280

#: How many k-d queries of `_Search._nearest` are kept for reuse, at most.
NEAREST_KEPT = 4096

#: How many disks' neighbours are found in one k-d query, between checks of the time limit.
QUERY_CHUNK = 2048

#: In worlds of fewer disks than this, a fan to every disk costs less than finding which
#: ones are in sight.
SIGHT_FROM_DISKS = 1000


def _shadows(center, radius: float, side: int, centers, radii):
    """The directions [rad] in which a tangent ray leaving the circle (`center`, `radius`)
    on `side` (a point when radius is 0) enters each of the disks `centers`, `radii`
    (already shrunk by the tolerance): intervals (start, width), of width 0 for none.

    The ray leaving in direction theta starts at ``center - side * radius * n(theta)``
    (n the left normal); it enters disk k when the disk's centre lies ahead of it and its
    line passes within the radius: an interval of theta for each disk.
    """
    rel = centers - center
    d = np.hypot(rel[:, 0], rel[:, 1])
    phi = np.arctan2(rel[:, 1], rel[:, 0])
    safe = np.where(d > 0, d, 1.0)
    lo = np.arcsin(clipped((-radii - side * radius) / safe, -1.0, 1.0))
    hi = np.arcsin(clipped((radii - side * radius) / safe, -1.0, 1.0))
    width = np.where(d > 0, np.maximum(hi - lo, 0.0), 0.0)
    return np.mod(phi - hi, TAU), width


def _open_directions(begin, width):
    """The directions [rad] that none of the intervals (`begin`, `width`) covers:
    (starts, ends), empty when they cover every direction."""
    keep = width > 0
    begin, width = begin[keep] % TAU, width[keep]
    if not len(begin):
        return np.array([0.0]), np.array([TAU])
    order = np.argsort(begin)
    begin = np.concatenate([begin[order], begin[order] + TAU])
    end = begin + np.concatenate([width[order], width[order]])
    # Coverage carried over from the turn before counts too (an arc wrapping past 2 pi).
    reach = np.maximum(np.maximum.accumulate(end), end[: len(order)].max() - TAU)
    count = int(np.searchsorted(begin, begin[0] + TAU, side="right"))
    # A gap of zero width counts: the ray along it grazes two disks at most.
    gaps = begin[1:count] > reach[: count - 1] - 1e-12
    return reach[: count - 1][gaps] - 1e-12, begin[1:count][gaps]


#: Directions sampled to guess how many of the nearest disks shadow every direction.
COVER_SAMPLES = np.linspace(0.0, TAU, 64, endpoint=False)


def _samples_inside(begin, width) -> np.ndarray:
    """Which of `COVER_SAMPLES` lie in each interval (`begin` in [0, 2 pi), `width`): a
    sample lies ahead of the start by less than the width, or by less than it less a turn
    (without a floating-point modulo, which costs as much as the rest together)."""
    ahead = COVER_SAMPLES[None, :] - begin[:, None]
    width = width[:, None]
    return (ahead < width - TAU) | ((ahead >= 0.0) & (ahead < width))


def _covering_count(begin, width, blocked) -> int:
    """How many of the intervals (`begin`, `width`), taken in order, are needed with the
    `blocked` ones to cover each of `COVER_SAMPLES` (all of them when they do not): a
    guess at the prefix that covers every direction, to be checked exactly."""
    inside = _samples_inside(begin, width)
    inside = inside[:, ~_samples_inside(blocked[0] % TAU, blocked[1]).any(axis=0)]
    if not inside.shape[1]:
        return 0
    if not inside.any(axis=0).all():
        return len(begin)
    return int(inside.argmax(axis=0).max()) + 1


def _in_gaps(phi, width, gaps) -> np.ndarray:
    """Which directions ``phi ± width`` [rad] meet one of the intervals `gaps`."""
    starts, ends = gaps
    # Two arcs meet where one starts within the other (angles taken modulo a turn).
    low = (phi - width)[:, None]
    gap_in_range = (starts - low) % TAU <= 2.0 * width[:, None]
    range_in_gap = (low - starts) % TAU <= ends - starts
    return (gap_in_range | range_in_gap).any(axis=1)


#: How many of the nearest disks decide which circles are hidden from a fan (`_hidden`).
HIDING_DISKS = 32
#: Shadows are narrowed, and cones of departure widened, by this angle [rad] before a circle
#: is judged hidden: far more than the round-off of the angles, so that only circles surely
#: hidden are left out.
HIDDEN_SLACK = 1e-9


def _nearest_cover(begin, width, dist):
    """The lower envelope of the shadows (`begin`, `width`) [rad] of disks at centre
    distances `dist` (ascending): the directions split into cells at the shadows' ends, as
    the cells' first directions (ascending, from 0) and, per cell, the distance of the
    nearest disk whose shadow covers it (inf for none).

    Each shadow is narrowed by `HIDDEN_SLACK` at both ends first: a direction on the edge
    of two cells then lies inside every shadow that covers either of them.
    """
    keep = width > 2.0 * HIDDEN_SLACK
    if not keep.any():
        return np.zeros(1), np.full(1, np.inf)
    first = (begin[keep] + HIDDEN_SLACK) % TAU
    last = (first + (width[keep] - 2.0 * HIDDEN_SLACK)) % TAU
    starts = np.unique(np.concatenate([[0.0], first, last]))
    count = len(starts)
    # A shadow is narrower than a half turn, so it never covers every cell.
    lo = np.searchsorted(starts, first)
    span = (np.searchsorted(starts, last) - lo) % count
    inside = (np.arange(count)[:, None] - lo) % count < span
    cover = np.where(inside.any(axis=1), dist[keep][inside.argmax(axis=1)], np.inf)
    return starts, cover


def _hidden(cells, phi, half_width, reach) -> np.ndarray:
    """Which targets are hidden behind the disks of `cells` (from `_nearest_cover`): every
    direction a tangent toward the target can leave in (``phi ± half_width`` [rad]) enters
    a disk nearer than the target's `reach`, the least length such a tangent can have."""
    starts, cover = cells
    twice = np.concatenate([starts, starts + TAU])
    lo = (phi - half_width - HIDDEN_SLACK) % TAU
    hi = lo + 2.0 * (half_width + HIDDEN_SLACK)
    first = np.searchsorted(twice, lo, side="right") - 1
    last = np.searchsorted(twice, hi, side="right") - 1
    # The largest cover over cells first..last, for every target at once: a cone is
    # narrower than a turn, so last < len(twice), and the padding ends the last range.
    padded = np.concatenate([cover, cover, [np.inf]])
    bounds = np.column_stack([first, last + 1]).ravel()
    farthest = np.maximum.reduceat(padded, bounds)[::2]
    return farthest < reach


def _cone_half_widths(reach, distance) -> np.ndarray:
    """How far [rad] from the direction of a circle's centre, at `distance`, a tangent from
    a circle toward it can leave, for the sum of both radii `reach`: asin(reach /
    distance), a half turn's half where the circles touch or nearly do (there asin's
    round-off grows without bound)."""
    ratio = np.minimum(reach / np.maximum(distance, 1e-300), 1.0)
    return np.where(ratio > 1.0 - 1e-6, 0.5 * math.pi, np.arcsin(ratio))


#: Disks this many times larger than the median are planned around in the heuristic too.
LARGE_DISK_RATIO = 8.0
#: At most this many of them, the largest.
LARGE_DISKS = 8


def _large_disks(field: ObstacleField) -> np.ndarray:
    """The live disks that `_Search._to_goal` goes around: the largest few, if they are
    much larger than the median disk (one giant disk among small ones makes the straight
    line to the goal a poor guide, and the search would visit every small disk)."""
    radii = field.disks.radii
    if len(radii) < 2:
        return np.empty(0, dtype=np.int64)
    large = np.flatnonzero((radii >= LARGE_DISK_RATIO * np.median(radii)) & field.alive)
    return large[np.argsort(-radii[large], kind="stable")][:LARGE_DISKS]


@dataclass(frozen=True, slots=True)
class _Nearest:
    """Disks nearest a point, nearest first: centre distances, indices, and whether they
    are every disk (but the one the point is on)."""

    dist: np.ndarray
    idx: np.ndarray
    complete: bool


class _Search:
    def __init__(self, field: ObstacleField, budget: Budget) -> None:
        self.field = field
        self.frame = field.frame
        self.budget = budget
        self.start = field.start
        self.goal = field.goal
        n = len(field)
        self.n = n
        self.start_id = 0
        self.size = 1
        self.g_best = np.full(1024, np.inf)
        self.closed = np.zeros(1024, dtype=bool)
        # Per node, the best edge found so far: the node it comes from and the sweep of
        # its arc [rad]. Only entries with a finite g_best are meaningful.
        self.parent = np.zeros(1024, dtype=np.int64)
        self.parent_sweep = np.zeros(1024)
        self.fan_of = np.zeros(1024, dtype=np.int64)
        # Whether a node's tangent has been checked against the whole field (and found
        # clear, if the node is still open): in small fields, when it is first pushed.
        self.checked = np.zeros(1024, dtype=bool)
        self.check_when_pushed = field.tests_all_blockers
        self.fans: list[_Fan] = []
        self.fan_index: dict[tuple[int, int], int] = {}
        self.expanded = 0
        self.verified = 0
        self.nearest_kept: dict[tuple[int, int], _Nearest] = {}
        self.shrunk = np.maximum(field.disks.radii - field.tol, 0.0)
        # Circle -1 is the goal: a circle of radius 0 in the last row of these tables.
        centers = np.vstack([field.disks.centers, self.goal])
        self.centers = centers
        self.center_x, self.center_y = centers[:, 0].copy(), centers[:, 1].copy()
        self.radii = np.append(field.disks.radii, 0.0)
        if n:
            self.kdtree = field.disks.tree()
            # Each circle's nearest disks, as coordinates and squared reaches: a column a
            # circle.
            self.local_disks = self._local_disks(self._nearest_of_each(min(LOCAL_DISKS, n)))
        self.alive = np.flatnonzero(field.alive)
        budget.check_time()
        # Where a walk along a circle stops, in plain floats: once per expansion.
        self.boundary = BoundaryTable(field)
        budget.check_time()
        self.largest_radius = float(field.disks.radii.max(initial=0.0))
        self.large = _large_disks(field)
        # A fan's tangents end on rows of these tables, the same for every fan: each live
        # circle on side +1 and side -1, then the goal (a point: one tangent).
        self.row_circles = np.append(np.repeat(self.alive, 2), -1)
        self.row_sides = np.append(np.tile(_SIDES, len(self.alive)), 1)
        self.row_centers = self.centers[self.row_circles]
        self.row_flips = -self.row_sides
        self.row_radii = self.radii[self.row_circles]
        self.row_arcs = field.arc_rows(self.row_circles)
        # The first row of each live circle.
        self.first_row = np.full(n, -1, dtype=np.int64)
        self.first_row[self.alive] = 2 * np.arange(len(self.alive))

    def _nearest_of_each(self, k: int) -> np.ndarray:
        """The `k` disks nearest each disk's centre (itself among them), a column a disk;
        queried in chunks, each after a check of the time limit."""
        centers = self.field.disks.centers
        idx = np.empty((k, self.n), dtype=np.int64)
        for first in range(0, self.n, QUERY_CHUNK):
            self.budget.check_time()
            chunk = centers[first : first + QUERY_CHUNK]
            idx[:, first : first + len(chunk)] = self.kdtree.query(chunk, k=k)[1].reshape(-1, k).T
        return idx

    def _local_disks(self, idx: np.ndarray):
        """The disks `idx` as the tables `segments_enter_disks` takes: x, y and squared
        reach (the radius shrunk by the tolerance), each of the shape of `idx`."""
        centers = self.field.disks.centers
        return centers[idx, 0], centers[idx, 1], self.shrunk[idx] ** 2

    def _to_goal(self, points) -> np.ndarray:
        """A lower bound on the length [m] of the way from each of `points` to the goal, the
        search's heuristic: the straight line, or the way around a disk much larger than
        the rest where that is longer. Each is a true distance in a world of fewer
        obstacles, so their maximum is consistent and the search stays optimal."""
        bound = np.hypot(*(points - self.goal).T)
        for k in self.large:
            around = distances_around_disk(
                points, self.goal, self.field.disks.centers[k], self.shrunk[k]
            )
            bound = np.maximum(bound, around)
        return bound

    def _grow(self, count: int) -> int:
        """Room for `count` more nodes; the id of the first."""
        first = self.size
        self.size += count
        if self.size > len(self.g_best):
            capacity = max(self.size, 2 * len(self.g_best))
            extra = capacity - len(self.g_best)
            self.g_best = np.concatenate([self.g_best, np.full(extra, np.inf)])
            self.closed = np.concatenate([self.closed, np.zeros(extra, dtype=bool)])
            self.parent = np.concatenate([self.parent, np.zeros(extra, dtype=np.int64)])
            self.parent_sweep = np.concatenate([self.parent_sweep, np.zeros(extra)])
            self.fan_of = np.concatenate([self.fan_of, np.zeros(extra, dtype=np.int64)])
            self.checked = np.concatenate([self.checked, np.zeros(extra, dtype=bool)])
        return first

    def _node(self, node: int) -> tuple[_Fan, int]:
        fan = self.fans[self.fan_of[node]]
        return fan, node - fan.offset

    def is_goal(self, node: int) -> bool:
        fan, row = self._node(node)
        return bool(fan.circles[row] < 0)

    def _nearest(self, center, origin: int, count: int) -> _Nearest:
        """The `count` disks nearest `center`, other than `origin`.

        Each is kept for the fan of the circle's other side, its only other use, and handed
        out once (the oldest are dropped beyond `NEAREST_KEPT`)."""
        kept = self.nearest_kept.pop((origin, count), None)
        if kept is not None:
            return kept
        dist, idx = self.kdtree.query(center, k=min(count + 1, self.n))
        keep = np.atleast_1d(idx) != origin
        nearest = _Nearest(np.atleast_1d(dist)[keep], np.atleast_1d(idx)[keep], count + 1 >= self.n)
        if len(self.nearest_kept) >= NEAREST_KEPT:
            del self.nearest_kept[next(iter(self.nearest_kept))]
        self.nearest_kept[(origin, count)] = nearest
        return nearest

    def _shadows_of(self, center, radius: float, side: int, nearest: _Nearest):
        """The shadows of the `nearest` disks for tangents leaving (`center`, `radius`) on
        `side`, as `_shadows` gives them."""
        idx = nearest.idx
        return _shadows(center, radius, side, self.field.disks.centers[idx], self.shrunk[idx])

    def _sight(self, shadows, blocked, nearest: _Nearest, prefixes):
        """How long a free tangent can be, at most, judged from the `nearest` disks and
        their `shadows`: the distance within which they shadow every direction (a ray
        enters a disk no further than its centre's distance), and the directions they leave
        open (empty when none). The first of the counts of nearest disks that `prefixes`
        guesses from their shadows (ascending) that shadows every direction gives the
        distance."""
        dist = nearest.dist
        begin, width = shadows
        for count in (c for c in prefixes(begin, width) if c < len(begin)):
            gaps = _open_directions(
                np.concatenate([begin[:count], blocked[0]]),
                np.concatenate([width[:count], blocked[1]]),
            )
            if not len(gaps[0]):
                return (float(dist[count - 1]) if count else 0.0), gaps
        gaps = _open_directions(
            np.concatenate([begin, blocked[0]]), np.concatenate([width, blocked[1]])
        )
        return (float(dist[-1]) if len(dist) else 0.0), gaps

    def _within(self, center, distance: float, nearest: _Nearest) -> np.ndarray:
        """The live disks that come within `distance` of `center`, ascending, read from
        `nearest` when they are sure to hold them all."""
        disks, dist, idx = self.field.disks, nearest.dist, nearest.idx
        if nearest.complete or (len(dist) and distance + self.largest_radius < dist[-1]):
            rel = disks.centers[idx] - center
            near = np.sort(idx[np.hypot(rel[:, 0], rel[:, 1]) <= distance + disks.radii[idx]])
        else:
            near = disks.near(center, distance)
        return near[self.field.alive[near]]

    def _targets(self, center, radius: float, side: int, origin: int):
        """The live circles a tangent from here could reach free (each to be taken on both
        sides), and whether the goal could be: in large worlds those within sight, and
        beyond it those in a direction no near disk shadows, up to where further disks
        shadow those too; of those, every one not hidden behind the nearest disks."""
        if self.n <= SIGHT_FROM_DISKS:
            return self.alive, True
        nearest = self._nearest(center, origin, SHADOW_DISKS)
        shadows = self._shadows_of(center, radius, side, nearest)
        count = min(HIDING_DISKS, len(nearest.dist))
        cells = _nearest_cover(shadows[0][:count], shadows[1][:count], nearest.dist[:count])
        if np.isfinite(cells[1]).all():
            # The nearest disks alone shadow every direction within this distance.
            sight = float(cells[1].max()) + radius
            targets = self._within(center, sight, nearest)
            goal_seen = math.dist(self.goal, center) <= sight
        else:
            targets, goal_seen = self._in_sight(center, radius, side, origin, nearest, shadows)
        # The goal, if in sight, is the last row: a circle of radius 0.
        rows = np.append(targets, -1) if goal_seen else targets
        rel = self.centers[rows] - center
        d = np.hypot(rel[:, 0], rel[:, 1])
        reach = radius + self.radii[rows]
        # A tangent toward a circle is no shorter than sqrt(d² - (r + r_j)²): the distance
        # of the centres along it.
        shortest = np.sqrt(np.maximum(d * d - reach * reach, 0.0))
        hidden = _hidden(
            cells,
            np.arctan2(rel[:, 1], rel[:, 0]),
            _cone_half_widths(reach, d),
            shortest - self.field.tol,
        )
        if goal_seen:
            goal_seen, hidden = not hidden[-1], hidden[:-1]
        return targets[~hidden], goal_seen

    def _in_sight(self, center, radius: float, side: int, origin: int, nearest, shadows):
        """The live circles within sight of a fan, and beyond it those in a direction the
        `nearest` disks do not shadow, up to where further disks shadow those too; and
        whether the goal is among them."""
        # A tangent leaving from a blocked point of the circle is never taken.
        blocked = self.field.blocked_arcs(origin) if origin >= 0 else (np.empty(0),) * 2
        blocked = (blocked[0] + side * 0.5 * math.pi, blocked[1])
        sight, gaps = self._sight(
            shadows, blocked, nearest, lambda b, w: [_covering_count(b, w, blocked)]
        )
        goal_rel = self.goal - center
        goal_distance = math.hypot(*goal_rel)
        if not len(gaps[0]):
            return self._within(center, sight + radius, nearest), goal_distance <= sight + radius
        far_sight, far_gaps = math.inf, gaps
        far = nearest
        if not nearest.complete:
            far = self._nearest(center, origin, FAR_SHADOW_DISKS)
            far_sight, far_gaps = self._sight(
                self._shadows_of(center, radius, side, far),
                blocked,
                far,
                lambda b, w: [len(b) // 4, len(b) // 2],
            )
        near = self._within(center, sight + radius, far)
        if len(far_gaps[0]):
            far_sight, candidates = math.inf, self.alive
        else:
            candidates = self._within(center, far_sight + radius, far)
        # Beyond the sight, a tangent toward circle j leaves within asin((r + r_j) / d_j)
        # of the direction of its centre.
        rel = self.field.disks.centers[candidates] - center
        d = np.hypot(rel[:, 0], rel[:, 1])
        width = _cone_half_widths(radius + self.field.disks.radii[candidates], d)
        beyond = candidates[_in_gaps(np.arctan2(rel[:, 1], rel[:, 0]), width, gaps)]
        goal_width = _cone_half_widths(np.array([radius]), np.array([goal_distance]))
        goal_angle = np.array([math.atan2(goal_rel[1], goal_rel[0])])
        goal_seen = goal_distance <= sight + radius or (
            goal_distance <= far_sight + radius and bool(_in_gaps(goal_angle, goal_width, gaps)[0])
        )
        return np.union1d(near, beyond), goal_seen

    def _clear_near_origin(self, origin: int, c1, starts, ends) -> np.ndarray:
        """False for tangents that enter one of the disks nearest the circle they leave (or
        the start, `origin` -1, at `c1`)."""
        if self.n == 0:
            return np.ones(len(starts[0]), dtype=bool)
        if origin >= 0:
            near = tuple(table[:, origin] for table in self.local_disks)
        else:
            _, idx = self.kdtree.query(c1, k=min(LOCAL_DISKS, self.n))
            near = self._local_disks(np.atleast_1d(idx))
        return ~segments_enter_disks(*starts, *ends, *near)

    def _rows(self, targets, reach_goal: bool):
        """The rows of the fan tables toward `targets` (both sides of each) and the goal,
        if `reach_goal`: all of them, as a slice, when the targets are every live circle."""
        if len(targets) == len(self.alive) and reach_goal:
            return slice(None)
        rows = (self.first_row[targets, None] + np.arange(2)).reshape(-1)
        return np.append(rows, len(self.row_circles) - 1) if reach_goal else rows

    def _fan(self, origin: int, side: int) -> int:
        key = (origin, side)
        if key in self.fan_index:
            return self.fan_index[key]
        field = self.field
        if origin >= 0:
            c1, r1 = field.center(origin), field.radius(origin)
        else:
            c1, r1 = self.start, 0.0
        targets, reach_goal = self._targets(c1, r1, side, origin) if self.n else (self.alive, True)
        rows = self._rows(targets, reach_goal)
        circles, sides = self.row_circles[rows], self.row_sides[rows]
        nx, ny, ok = tangent_normals(
            c1, r1, side, self.row_centers[rows], self.row_radii[rows], sides, field.tol
        )
        # The tangent touches circle k where its direction from the centre is
        # u = -side_k * normal, and leaves the origin where it is v = -side * normal: at
        # neither may it be on another disk. (The origin's own rows have no tangent:
        # `tangent_normals` finds none between circles of one centre.)
        ux, uy = self.row_flips[rows] * nx, self.row_flips[rows] * ny
        arcs = self.row_arcs if isinstance(rows, slice) else field.arc_rows(circles)
        keep = np.flatnonzero(ok & ~field.directions_blocked_at(arcs, ux, uy))
        vx, vy = -side * nx[keep], -side * ny[keep]
        if origin >= 0:
            leaves = np.flatnonzero(~field.directions_blocked_on(origin, vx, vy))
            keep, vx, vy = keep[leaves], vx[leaves], vy[leaves]
        circles, ux, uy = circles[keep], ux[keep], uy[keep]
        start_xy = (c1[0] + r1 * vx, c1[1] + r1 * vy)
        radii = self.radii[circles]
        end_xy = (self.center_x[circles] + radii * ux, self.center_y[circles] + radii * uy)
        clear = self._clear_near_origin(origin, c1, start_xy, end_xy)
        keep, circles, ux, uy, vx, vy = (a[clear] for a in (keep, circles, ux, uy, vx, vy))
        starts = np.column_stack([start_xy[0][clear], start_xy[1][clear]])
        ends = np.column_stack([end_xy[0][clear], end_xy[1][clear]])
        departure = np.arctan2(vy, vx) if origin >= 0 else np.zeros(len(vx))
        arrival = np.where(circles >= 0, np.arctan2(uy, ux), 0.0)
        fan = _Fan(
            offset=self._grow(len(circles)),
            circles=circles,
            sides=sides[keep],
            departure_angles=departure,
            arrival_angles=arrival,
            starts=starts,
            ends=ends,
            lengths=np.hypot(*(ends - starts).T),
            to_goal=self._to_goal(ends),
        )
        self.fans.append(fan)
        self.fan_index[key] = len(self.fans) - 1
        self.fan_of[fan.offset : fan.offset + len(circles)] = self.fan_index[key]
        return self.fan_index[key]

    def _arrival(self, node: int) -> tuple[int, int, float]:
        fan, row = self._node(node)
        return int(fan.circles[row]), int(fan.sides[row]), float(fan.arrival_angles[row])

    def _clear_of(self, fan: _Fan, rows: np.ndarray, nodes: np.ndarray):
        """The `rows` of `fan` (its `nodes`) whose tangents are clear, checking at once
        against the whole field each not checked yet: in a small field that costs little
        more than checking one, as each would be when popped."""
        unchecked = ~self.checked[nodes]
        if unchecked.any():
            fresh, fresh_nodes = rows[unchecked], nodes[unchecked]
            clear = self.field.segments_clear(fan.starts[fresh], fan.ends[fresh])
            self.checked[fresh_nodes] = True
            self.closed[fresh_nodes[~clear]] = True
            keep = ~self.closed[nodes]
            rows, nodes = rows[keep], nodes[keep]
        return rows, nodes

    def _expand(self, node: int, heap: list) -> None:
        self.expanded += 1
        if node == self.start_id:
            fan = self.fans[self._fan(-1, 1)]
            sweep = np.zeros(len(fan.circles))
            reachable = np.ones(len(fan.circles), dtype=bool)
            radius = 0.0
        else:
            circle, side, angle = self._arrival(node)
            fan = self.fans[self._fan(circle, side)]
            sweep = self.field.sweep_between(angle, fan.departure_angles, side)
            reachable = sweep <= self.boundary.walk(circle, angle, side).sweep + 1e-12
            radius = self.field.radius(circle)
        cost = self.g_best[node] + radius * sweep + fan.lengths
        ids = fan.node_ids
        rows = np.flatnonzero(reachable & (cost < self.g_best[ids] - 1e-12) & ~self.closed[ids])
        if len(rows) == 0:
            return
        targets = ids[rows]
        if self.check_when_pushed:
            rows, targets = self._clear_of(fan, rows, targets)
            if len(rows) == 0:
                return
        self.g_best[targets] = cost[rows]
        self.parent[targets] = node
        self.parent_sweep[targets] = sweep[rows]
        # One heap entry per expansion: its candidates sorted by f, popped in turn.
        f = cost[rows] + fan.to_goal[rows]
        order = np.argsort(f, kind="stable")
        batch = (f[order], targets[order], cost[rows][order])
        heapq.heappush(heap, (float(batch[0][0]), self.expanded, 0, batch))

    def run(self) -> int | None:
        """Search; the goal node reached, or None."""
        self.g_best[self.start_id] = 0.0
        self.closed[self.start_id] = True
        heap: list = []
        self._expand(self.start_id, heap)
        while heap and not self.budget.out_of_time():
            _, tie, position, batch = heapq.heappop(heap)
            f, nodes, costs = batch
            if position + 1 < len(f):
                heapq.heappush(heap, (float(f[position + 1]), tie, position + 1, batch))
            node = int(nodes[position])
            if self.closed[node] or costs[position] > self.g_best[node]:
                continue
            self.closed[node] = True
            fan, row = self._node(node)
            if not self.checked[node] and not self.field.segment_clear(
                fan.starts[row], fan.ends[row]
            ):
                self.g_best[node] = np.inf
                continue
            self.verified += 1
            if self.is_goal(node):
                return node
            if self.budget.full(self.verified + 1):
                return None
            self._expand(node, heap)
        return None

    # ---- results ------------------------------------------------------------------------

    def edges(self, nodes: list[int]) -> _Edges:
        """The edges into `nodes` (the start has none), read out of a search that has run."""

        # Node n > 0 is row n - 1 of the fans' tables laid end to end in the order they were
        # made, each taking the next ids; the start's fan is always made.
        def column(name: str) -> np.ndarray:
            return np.concatenate([getattr(fan, name) for fan in self.fans])

        rows = np.asarray(nodes, dtype=np.int64) - 1
        parents = self.parent[rows + 1]
        sweeps = self.parent_sweep[rows + 1]
        # The circle, side and angle at which each parent arrives (the start arrives at none).
        turns = sweeps > 0
        arrive = np.where(turns, parents - 1, 0)
        every_circle = column("circles")
        circles = np.where(turns, every_circle[arrive], 0)
        return _Edges(
            nodes=list(nodes),
            parents=parents.tolist(),
            centers=self.centers[circles],
            radii=self.radii[circles],
            angles=np.where(turns, column("arrival_angles")[arrive], 0.0),
            sweeps=np.where(turns, column("sides")[arrive], 1) * sweeps,
            starts=column("starts")[rows],
            ends=column("ends")[rows],
            goal=every_circle[rows] < 0,
        )

    def trajectory(self, goal_node: int) -> Trajectory:
        chain = [goal_node]
        while self.parent[chain[-1]] != self.start_id:
            chain.append(int(self.parent[chain[-1]]))
        edges = self.edges(chain[::-1])
        return Trajectory.from_segments(s for k in range(len(chain)) for s in edges.segments(k))

    def tree(self, found: bool) -> SearchTree:
        """The verified part of the search, drawn when first asked for: every node whose
        tangent passed its check, and the edge into it."""
        size = self.size
        verified = np.flatnonzero(self.closed[:size] & np.isfinite(self.g_best[:size]))
        edges = self.edges(verified[verified != self.start_id].tolist())
        start = (self.start_id, self.frame.point_to_world(self.start))
        return SearchTree.deferred(
            functools.partial(edges.graph, start, self.frame),
            nodes=len(edges.nodes) + 1,
            edges=len(edges.nodes),
            paths=1 if found else 0,
            cut=self.budget.cut,
        )


@dataclass(frozen=True, slots=True)
class _Edges:
    """The edges into some nodes of a search, in the field's frame: for node k, its parent,
    the arc it first turns along its parent's circle (`centers`, `radii`, start `angles`,
    signed `sweeps`; a sweep of 0 for none), the tangent line it then runs (`starts`,
    `ends`), and whether it is the goal."""

    nodes: list[int]
    parents: list[int]
    centers: np.ndarray
    radii: np.ndarray
    angles: np.ndarray
    sweeps: np.ndarray
    starts: np.ndarray
    ends: np.ndarray
    goal: np.ndarray

    def segments(self, k: int, frame: Frame | None = None) -> list:
        """The arc and the line of edge k, in the field's frame or, through `frame`, in
        metres."""
        to = frame.point_to_world if frame is not None else (lambda p: p.tolist())
        scale = frame.scale if frame is not None else 1.0
        segments: list[Line | Arc] = []
        if self.sweeps[k] != 0:  # never from the start: a point
            radius = float(self.radii[k]) * scale
            arc = Arc(to(self.centers[k]), radius, float(self.angles[k]), float(self.sweeps[k]))
            segments.append(arc)
        start, end = self.starts[k], self.ends[k]
        if (start != end).any():
            segments.append(Line(to(start), to(end)))
        return segments

    def graph(self, start: tuple[int, tuple[float, float]], frame: Frame) -> nx.DiGraph:
        """The tree of these edges from the node `start` (its id and position [m]), in
        metres."""
        graph = nx.DiGraph()
        graph.add_node(start[0], pos=start[1], kind="start")
        for k, node in enumerate(self.nodes):
            kind = "goal" if self.goal[k] else "tangent"
            graph.add_node(node, pos=frame.point_to_world(self.ends[k]), kind=kind)
        for k, node in enumerate(self.nodes):
            segments = tuple(self.segments(k, frame))
            length = sum(s.length for s in segments)
            graph.add_edge(self.parents[k], node, segments=segments, length=length)
        return graph


def solve(problem: Problem, options: Options) -> tuple[Trajectory | None, SearchTree]:
    """Shortest collision-free path for `problem`; None when the goal is unreachable."""
    budget = Budget.of(options)
    field = ObstacleField(problem, budget)
    search = _Search(field, budget)
    goal_node = search.run()
    tree = search.tree(goal_node is not None)
    if goal_node is None:
        return None, tree
    return field.frame.trajectory_to_world(search.trajectory(goal_node)), tree
