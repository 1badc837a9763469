"""Inflated obstacles prepared for fast validity queries on segments, arcs and boundary walks.

Everything here is in the problem's unit frame (`planner.frame`): `CONTACT_TOL` and the
other tolerances are fractions of the world's half-extent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from planner.budget import Budget
from planner.frame import CONTACT_TOL, Frame
from planner.geometry import (
    TAU,
    Disk,
    DiskSet,
    arc_min_distances,
    clipped,
    covered_arcs,
    segment_distances,
    segment_entry,
    segments_enter_disks,
    tangent_points,
    walk_reaches,
)
from planner.problem import Problem
from planner.trajectory import Arc

__all__ = [
    "CONTACT_TOL",
    "DUPLICATE_TOL",
    "PINCH_TOL",
    "ObstacleField",
    "merge_near_duplicates",
]

#: A segment or arc passing closer than this to the touching point of two disks (or of a
#: disk and a wall) is taken to slip between them, and is blocked.
PINCH_TOL = 10 * CONTACT_TOL

#: Disks whose centres and radii differ by less than this in all (unit frame) are planned
#: around as one, their enclosing disk; it grows them by no more than this.
DUPLICATE_TOL = 4 * CONTACT_TOL

#: Fields of fewer disks and pinches than this test a segment against all of them: below it,
#: finding the few near the segment costs more than testing them all.
ALL_BLOCKERS_BELOW = 512

#: Outward normals of the field's walls: x <= xmax, y <= ymax, x >= xmin, y >= ymin.
_WALL_ANGLES = np.array([0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi])


def _no_limit() -> None:
    """The time check of a field built without a budget."""


def _segment_enters(px, py, dx, dy, cx, cy, reach2) -> bool:
    """True if the segment from (px, py) along (dx, dy) comes closer to a centre (`cx`, `cy`)
    than its reach, given squared (`reach2`)."""
    wx = cx - px
    wy = cy - py
    dd = dx * dx + dy * dy
    t = clipped((wx * dx + wy * dy) / dd, 0.0, 1.0) if dd > 0 else 0.0
    wx -= t * dx
    wy -= t * dy
    return bool((wx * wx + wy * wy < reach2).any())


def _merged(disks: DiskSet, tol: float) -> DiskSet:
    """`disks` with each group of disks within `tol` of each other (centres and radii)
    replaced by their enclosing disk, in the order of each group's first member; `disks`
    itself, with the k-d trees its queries use, when no two are that close."""
    centers, radii = disks.centers, disks.radii
    # Two disks that merge below lie within twice `tol` in the plane (in one cell, or each
    # the first of its cell and within `tol`): without such a pair, found with the k-d
    # tree of the disks' own queries, none merge.
    if len(radii) < 2 or not len(disks.tree().query_pairs(2.0 * tol, output_type="ndarray")):
        return disks
    spots = np.column_stack([centers, radii])
    cells, first, cell_of = np.unique(
        np.floor(spots / tol).astype(np.int64),
        axis=0,
        return_index=True,
        return_inverse=True,
    )
    cell_of = cell_of.reshape(-1)
    # Disks in one cell, or in neighbouring cells and close enough, are one group.
    spots = spots[first]
    pairs = cKDTree(spots).query_pairs(tol, p=1, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(cells),) * 2)
    _, group_of_cell = connected_components(graph, directed=False)
    group = group_of_cell[cell_of]
    if group.max() + 1 == len(radii):
        return disks
    groups, order = np.unique(group, return_index=True)
    rank = np.empty(len(groups), dtype=np.int64)
    rank[np.argsort(order, kind="stable")] = np.arange(len(groups))
    label = rank[np.searchsorted(groups, group)]
    count = np.bincount(label)
    center = np.column_stack(
        [np.bincount(label, centers[:, 0]) / count, np.bincount(label, centers[:, 1]) / count]
    )
    reach = np.hypot(*(centers - center[label]).T) + radii
    radius = np.zeros(len(groups))
    np.maximum.at(radius, label, reach)
    return DiskSet.of_arrays(center, radius)


def merge_near_duplicates(disks, tol: float = DUPLICATE_TOL) -> list[Disk]:
    """`disks` with each group of near-duplicates (within `tol`) replaced by one disk
    enclosing them; a group's disk is where its first member was.

    Examples
    --------
    >>> merged = merge_near_duplicates([Disk((0, 0), 1), Disk((1e-8, 0), 1), Disk((5, 0), 1)])
    >>> [(round(d.center[0], 6), round(d.radius, 6)) for d in merged]
    [(0.0, 1.0), (5.0, 1.0)]
    """
    merged = _merged(DiskSet(list(disks)), tol)
    return [Disk(tuple(c), float(r)) for c, r in zip(merged.centers, merged.radii, strict=True)]


@dataclass(frozen=True, slots=True)
class ArcRows:
    """The blocked arcs of some circles, one after another: for each arc its row (its
    circle's place among those asked for), its mid direction (ax, ay) and the cosine of its
    inner half width (2 where none of it is blocked beyond the tolerance: never reached)."""

    count: int
    rows: np.ndarray
    ax: np.ndarray
    ay: np.ndarray
    cos_inner: np.ndarray


def _wall_intervals(centers, radii, box, tol):
    """The arcs of each circle beyond the walls of `box` (xmin, ymin, xmax, ymax): circle
    indices, mid angle, half width with the tolerance and half width beyond it."""
    n = len(radii)
    # Distance from each centre to each wall, along that wall's outward normal.
    h = np.column_stack(
        [
            box[2] - centers[:, 0],
            box[3] - centers[:, 1],
            centers[:, 0] - box[0],
            centers[:, 1] - box[1],
        ]
    )
    r = radii[:, None]
    # A circle wholly beyond a wall has a half width of pi there (the clip makes it so).
    outer = np.arccos(np.clip((h - tol) / r, -1, 1))
    inner = np.arccos(np.clip((h + tol) / r, -1, 1))
    inner = np.where((h + tol) / r >= 1.0, -1.0, inner)
    crosses = (h - tol) / r < 1.0
    circle = np.broadcast_to(np.arange(n)[:, None], h.shape)[crosses]
    mid = np.broadcast_to(_WALL_ANGLES, h.shape)[crosses]
    return circle, mid, outer[crosses], inner[crosses], h


class ObstacleField:
    """The problem's inflated disks in its unit frame, with their overlaps precomputed.

    Disks that touch or overlap form walls: the part of a circle inside a neighbour (or
    beyond the field's bounds) is blocked for boundary walks, and the touching points
    ("pinches") block any segment or arc that would slip through them. `start`, `goal`,
    the disks and `box` (the bounds shrunk by the inflation, or None) are frame values.
    """

    __slots__ = (
        "_arc_counts",
        "_ax",
        "_ay",
        "_bitangents",
        "_blocker_reach2",
        "_blocker_x",
        "_blocker_y",
        "_blockers",
        "_cos_inner",
        "_first",
        "_half",
        "_inner_half",
        "_mid",
        "_owner",
        "_pinch_x",
        "alive",
        "box",
        "disks",
        "frame",
        "goal",
        "pinches",
        "start",
        "tol",
    )

    def __init__(self, problem: Problem, budget: Budget | None = None) -> None:
        # Between its stages, building a large field checks the time limit: each stage is
        # linear in the disks, so a limit is overshot by at most one stage
        # (benchmarks/plan_time_limit.py measures by how much).
        check_time = budget.check_time if budget is not None else _no_limit
        raw = DiskSet(problem.obstacles)
        check_time()
        inflated = raw.radii + problem.inflation
        self.frame = Frame.of_world(
            raw.centers, inflated, problem.start, problem.goal, problem.bounds
        )
        scale = self.frame.scale
        self.tol = CONTACT_TOL
        self.start = self.frame.to_frame(problem.start)
        self.goal = self.frame.to_frame(problem.goal)
        self.box = None
        if problem.bounds is not None:
            lo = self.frame.to_frame(np.asarray(problem.bounds[:2]) + problem.inflation)
            hi = self.frame.to_frame(np.asarray(problem.bounds[2:]) - problem.inflation)
            self.box = np.concatenate([lo, hi])
        check_time()
        unit_disks = DiskSet.of_arrays(self.frame.to_frame(raw.centers), inflated / scale)
        unit_disks.tree()  # the k-d trees of its queries: a stage of its own
        check_time()
        self.disks = _merged(unit_disks, DUPLICATE_TOL)
        check_time()
        self._intervals(check_time)
        # The branching methods ask for the same bitangents from many points of a circle.
        self._bitangents: dict[tuple[int, int, int, int], tuple] = {}

    def _intervals(self, check_time) -> None:
        tol = self.tol
        n = len(self.disks)
        centers, radii = self.disks.centers, self.disks.radii
        pairs = self.disks.overlapping_pairs(tol)
        check_time()
        i, j = pairs[:, 0], pairs[:, 1]
        d = np.hypot(*(centers[j] - centers[i]).T)
        # Each disk of a pair blocks the arc of the other's circle that it covers; a disk
        # inside another (touching it from within, or a duplicate) blocks none of it.
        circle, other = np.concatenate([i, j]), np.concatenate([j, i])
        spacing = np.concatenate([d, d])
        inside = spacing + radii[other] <= radii[circle] + tol
        circle, other = circle[~inside], other[~inside]
        # A walk stops where its circle crosses into the neighbour; at a touching point it
        # stops within tol of it, so that no walk slips through. Points on the circle
        # within tol of the neighbour are on its edge, not inside it (`inner`).
        touch = spacing[~inside] >= radii[circle] + radii[other] - 3 * tol
        edge_tol = np.where(touch, tol, 0.0)
        arcs_of = (centers[circle], radii[circle], centers[other], radii[other])
        check_time()
        mid, half = covered_arcs(*arcs_of, edge_tol)
        check_time()
        _, inner = covered_arcs(*arcs_of, -tol)
        covers = half >= 0
        circle, other, mid, half, inner = (a[covers] for a in (circle, other, mid, half, inner))
        check_time()
        # Disks that overlap by up to 2 * tol still let a segment through their lens
        # without entering either by tol: they pinch, like disks that just touch.
        touching = d >= radii[i] + radii[j] - 3 * tol
        pinches = (
            centers[i[touching]]
            + (centers[j[touching]] - centers[i[touching]])
            * (radii[i[touching]] / d[touching])[:, None]
        ).reshape(-1, 2)
        if self.box is not None:
            wall_circle, wall_mid, wall_half, wall_inner, h = _wall_intervals(
                centers, radii, self.box, tol
            )
            circle = np.concatenate([circle, wall_circle])
            other = np.concatenate([other, np.full(len(wall_circle), -1)])
            mid = np.concatenate([mid, wall_mid])
            half = np.concatenate([half, wall_half])
            inner = np.concatenate([inner, wall_inner])
            grazing = np.abs(h - radii[:, None]) <= 3 * tol
            k, wall = np.nonzero(grazing)
            normal = np.column_stack([np.cos(_WALL_ANGLES[wall]), np.sin(_WALL_ANGLES[wall])])
            pinches = np.concatenate([pinches, centers[k] + h[k, wall, None] * normal])
        check_time()
        order = np.argsort(circle, kind="stable")
        self._owner, self._mid, self._half, self._inner_half = (
            a[order] for a in (other, mid, half, inner)
        )
        self._ax, self._ay = np.cos(self._mid), np.sin(self._mid)
        self._cos_inner = np.where(self._inner_half >= 0, np.cos(self._inner_half), 2.0)
        counts = np.bincount(circle, minlength=n)
        self._first = np.concatenate([[0], np.cumsum(counts)])
        # One entry more than circles: index -1, a point (the exact search's goal), has none.
        self._arc_counts = np.append(counts, 0)
        self.alive = np.bincount(circle, weights=half >= math.pi, minlength=n) == 0
        by_x = np.argsort(pinches[:, 0], kind="stable")
        self.pinches = pinches[by_x]
        self._pinch_x = self.pinches[:, 0]
        # What a segment must not come near: the disks, by their radii less the tolerance
        # (none for a disk no larger), and the pinches, by `PINCH_TOL`.
        reach = np.maximum(radii - tol, 0.0)
        reaches = np.concatenate([reach[reach > 0], np.full(len(pinches), PINCH_TOL)])
        points = np.concatenate([centers[reach > 0], self.pinches])
        self._blockers = DiskSet.of_arrays(points, reaches)
        self._blocker_x, self._blocker_y = points[:, 0].copy(), points[:, 1].copy()
        self._blocker_reach2 = reaches**2

    def __len__(self) -> int:
        return len(self.disks)

    # ---- point and circle queries -------------------------------------------------------

    def center(self, i: int) -> np.ndarray:
        return self.disks.centers[i]

    def radius(self, i: int) -> float:
        return float(self.disks.radii[i])

    def point_on(self, i: int, angle) -> np.ndarray:
        angle = np.asarray(angle, dtype=float)
        offset = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        return self.disks.centers[i] + self.disks.radii[i] * offset

    def angle_of(self, i: int, point) -> float:
        rel = np.asarray(point, dtype=float) - self.disks.centers[i]
        return float(math.atan2(rel[1], rel[0]))

    def angles_of(self, circles: np.ndarray, points: np.ndarray) -> np.ndarray:
        rel = points - self.disks.centers[circles]
        return np.arctan2(rel[..., 1], rel[..., 0])

    def boundary_blocked(self, circles, angles) -> np.ndarray:
        """True where the point at `angles` on circle `circles` lies in a neighbour disk
        (or beyond a wall) by more than the tolerance."""
        angles = np.asarray(angles, dtype=float)
        return self.directions_blocked(circles, np.cos(angles), np.sin(angles))

    def blocked_arcs(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """The arcs of circle `i` inside a neighbour (or beyond a wall) by more than the
        tolerance: (start angles, widths) [rad]."""
        span = slice(self._first[i], self._first[i + 1])
        inner = self._inner_half[span]
        keep = inner > 0
        return (self._mid[span] - inner)[keep], 2.0 * inner[keep]

    def point_blocked(self, i: int, angle: float) -> bool:
        """`boundary_blocked` for one point: at `angle` on circle `i`."""
        span = slice(self._first[i], self._first[i + 1])
        dot = math.cos(angle) * self._ax[span] + math.sin(angle) * self._ay[span]
        return bool((dot > self._cos_inner[span]).any())

    def directions_blocked_on(self, i: int, ux, uy) -> np.ndarray:
        """`directions_blocked` for many points of one circle, `i`."""
        span = slice(self._first[i], self._first[i + 1])
        dot = np.multiply.outer(ux, self._ax[span]) + np.multiply.outer(uy, self._ay[span])
        return (dot > self._cos_inner[span]).any(axis=-1)

    def directions_blocked(self, circles, ux, uy) -> np.ndarray:
        """`boundary_blocked` for points given by their unit directions from the centre;
        circle -1 stands for a point, where nothing is blocked."""
        circles = np.asarray(circles, dtype=np.int64).reshape(-1)
        ux = np.broadcast_to(np.asarray(ux, dtype=float), circles.shape)
        uy = np.broadcast_to(np.asarray(uy, dtype=float), circles.shape)
        return self.directions_blocked_at(self.arc_rows(circles), ux, uy)

    def arc_rows(self, circles) -> ArcRows:
        """The blocked arcs of `circles` (-1: a point, which has none), for
        `directions_blocked_at`: built once, they serve every query of the same circles."""
        circles = np.asarray(circles, dtype=np.int64)
        first, counts = self._first[circles], self._arc_counts[circles]
        rows = np.repeat(np.arange(len(circles)), counts)
        slot = np.repeat(first - np.cumsum(counts) + counts, counts) + np.arange(len(rows))
        return ArcRows(len(circles), rows, self._ax[slot], self._ay[slot], self._cos_inner[slot])

    @staticmethod
    def directions_blocked_at(arcs: ArcRows, ux, uy) -> np.ndarray:
        """`directions_blocked` for one direction per row of `arcs`."""
        rows = arcs.rows
        hit = ux[rows] * arcs.ax + uy[rows] * arcs.ay > arcs.cos_inner
        blocked = np.zeros(arcs.count, dtype=bool)
        blocked[rows[hit]] = True
        return blocked

    def _walk(self, i: int, angle: float, side: int) -> tuple[np.ndarray, slice]:
        span = slice(self._first[i], self._first[i + 1])
        reaches = walk_reaches(
            angle, side, self._mid[span], self._half[span], self._inner_half[span]
        )
        return reaches, span

    def free_sweep(self, i: int, angle: float, side: int) -> float:
        """How far [rad] one can walk along circle `i` from `angle` on `side` (in numpy:
        the reference `BoundaryTable.walk` is tested against)."""
        reaches, _ = self._walk(i, angle, side)
        return float(min(reaches.min(), TAU)) if len(reaches) else TAU

    def first_blocker_of_walk(self, i: int, angle: float, side: int) -> int:
        """The neighbour disk a walk along circle `i` from `angle` on `side` runs into
        (-1 when it runs into a wall)."""
        reaches, span = self._walk(i, angle, side)
        return int(self._owner[span][int(np.argmin(reaches))])

    def outside_box(self, point) -> bool:
        """True if `point` lies beyond the field's bounds by more than the tolerance."""
        if self.box is None:
            return False
        x, y = float(point[0]), float(point[1])
        box, tol = self.box, self.tol
        return x < box[0] - tol or y < box[1] - tol or x > box[2] + tol or y > box[3] + tol

    @staticmethod
    def sweep_between(from_angle, to_angle, side: int):
        """Sweep [rad, in 0..2pi) walking on `side` from `from_angle` to `to_angle`."""
        sweep = (side * (np.asarray(to_angle) - from_angle)) % TAU
        return np.where(sweep > TAU - 1e-9, 0.0, sweep)

    def arc(self, i: int, start_angle: float, signed_sweep: float) -> Arc:
        return Arc(self.disks.centers[i].tolist(), self.radius(i), start_angle, signed_sweep)

    # ---- segment and arc queries --------------------------------------------------------

    def _pinches_near(self, lo: float, hi: float) -> np.ndarray:
        a, b = np.searchsorted(self._pinch_x, (lo - PINCH_TOL, hi + PINCH_TOL))
        return self.pinches[a:b]

    def segment_clear(self, p, q) -> bool:
        """True if the segment p-q enters no disk, slips through no pinch and stays in the
        field's bounds.

        In large fields only the disks and pinches near the ball around the segment are
        tested: this runs once per node the exact search pops, so it is written for one
        segment.
        """
        if self.outside_box(p) or self.outside_box(q):
            return False
        px, py = float(p[0]), float(p[1])
        dx, dy = float(q[0]) - px, float(q[1]) - py
        near: slice | np.ndarray = slice(None)
        if len(self._blockers) >= ALL_BLOCKERS_BELOW:
            near = self._blockers.around_segment(p, q)
        x, y, reach2 = self._blocker_x[near], self._blocker_y[near], self._blocker_reach2[near]
        return not _segment_enters(px, py, dx, dy, x, y, reach2)

    @property
    def tests_all_blockers(self) -> bool:
        """True when `segment_clear` tests a segment against every disk and pinch: then
        `segments_clear` tests many at once for little more than one."""
        return len(self._blockers) < ALL_BLOCKERS_BELOW

    def segments_clear(self, starts, ends) -> np.ndarray:
        """`segment_clear` for each segment from a row of `starts` to the same row of
        `ends` (each of shape (m, 2)), in a field that `tests_all_blockers`."""
        if not self.tests_all_blockers:
            raise ValueError("segments_clear is for fields that test all blockers at once")
        px, py, qx, qy = starts[:, 0], starts[:, 1], ends[:, 0], ends[:, 1]
        clear = ~segments_enter_disks(
            px, py, qx, qy, self._blocker_x, self._blocker_y, self._blocker_reach2
        )
        if self.box is not None:
            (x0, y0), (x1, y1) = self.box[:2] - self.tol, self.box[2:] + self.tol
            for x, y in ((px, py), (qx, qy)):
                clear &= ~((x < x0) | (y < y0) | (x > x1) | (y > y1))
        return clear

    def first_hit(self, p, q) -> int:
        """Index of the first disk the segment p-q enters (or slips past at a pinch), or -1."""
        lo, hi = min(p[0], q[0]), max(p[0], q[0])
        idx = self.disks.reaching_x(lo, hi)
        reach = np.maximum(self.disks.radii[idx] - self.tol, 0.0)
        entry = segment_entry(p, q, self.disks.centers[idx], reach)
        best = int(idx[np.argmin(entry)]) if len(entry) else -1
        best_t = entry.min() if len(entry) else np.inf
        pinches = self._pinches_near(lo, hi)
        if len(pinches):
            d = segment_distances(p, q, pinches)
            close = np.flatnonzero(d < PINCH_TOL)
            if len(close):
                direction = np.asarray(q, float) - np.asarray(p, float)
                t = (pinches[close] - p) @ direction / max(direction @ direction, 1e-300)
                k = int(np.argmin(t))
                if t[k] < best_t:
                    rel = self.disks.centers - pinches[close[k]]
                    gap = np.abs(np.hypot(rel[:, 0], rel[:, 1]) - self.disks.radii)
                    return int(np.argmin(gap))
        return best if np.isfinite(best_t) else -1

    def _arc_depths(self, arc: Arc) -> tuple[np.ndarray, np.ndarray]:
        """Disks near `arc` and how far outside each the arc stays (negative: inside)."""
        idx = self.disks.near(arc.center, arc.radius)
        d = arc_min_distances(
            arc.center, arc.radius, arc.start_angle, arc.sweep, self.disks.centers[idx]
        )
        return idx, d - self.disks.radii[idx]

    def arc_leaves_box(self, arc: Arc) -> bool:
        """True if `arc` goes beyond the field's bounds by more than the tolerance."""
        if self.box is None:
            return False
        covered = (_WALL_ANGLES - min(arc.start_angle, arc.start_angle + arc.sweep)) % TAU
        extreme = np.where(covered <= abs(arc.sweep), arc.radius, -np.inf)
        ends = np.array([arc.start_angle, arc.start_angle + arc.sweep])
        along = arc.radius * np.cos(ends[:, None] - _WALL_ANGLES[None, :]).max(axis=0)
        reach = np.maximum(extreme, along)
        c = arc.center
        limit = np.array(
            [self.box[2] - c[0], self.box[3] - c[1], c[0] - self.box[0], c[1] - self.box[1]]
        )
        return bool((reach > limit + self.tol).any())

    def arc_clear(self, arc: Arc) -> bool:
        """True if `arc` (not on an obstacle circle, but ending on one) enters no disk and
        slips through no pinch before its end, and stays in the field's bounds."""
        _, depth = self._arc_depths(arc)
        if (depth < -self.tol).any() or self.arc_leaves_box(arc):
            return False
        if len(self.pinches):
            dp = arc_min_distances(arc.center, arc.radius, arc.start_angle, arc.sweep, self.pinches)
            rel = self.pinches[dp < PINCH_TOL] - arc.end
            # A pinch at the end is the touching point it lands on.
            return bool((np.hypot(rel[:, 0], rel[:, 1]) < 50 * self.tol).all())
        return True

    def arc_blocker(self, arc: Arc, touching: int) -> int:
        """The disk `arc` enters most deeply (other than `touching`, which it may graze)."""
        idx, depth = self._arc_depths(arc)
        depth = np.where(idx == touching, np.maximum(depth, 0.0), depth)
        return int(idx[np.argmin(depth)])

    # ---- tangents -----------------------------------------------------------------------

    def departure_toward(self, i: int, side: int, target) -> np.ndarray | None:
        """Where the tangent from circle `i`, left on `side`, to point `target` leaves the
        circle; None when the tangent does not exist (target inside the circle)."""
        p1, _, ok = tangent_points(self.center(i), self.radius(i), side, target, 0.0, 1, self.tol)
        return p1 if ok else None

    def tangent_from_point(self, point, j: int, side: int):
        """Tangent from `point` to circle `j`, arriving on `side`: (arrival point, ok)."""
        _, p2, ok = tangent_points(point, 0.0, 1, self.center(j), self.radius(j), side, self.tol)
        return p2, bool(ok)

    def bitangent(self, i: int, side_i: int, j: int, side_j: int):
        """Tangent leaving circle `i` on `side_i` and reaching `j` on `side_j`."""
        key = (i, side_i, j, side_j)
        if key not in self._bitangents:
            self._bitangents[key] = self._bitangent(i, side_i, j, side_j)
        return self._bitangents[key]

    def _bitangent(self, i: int, side_i: int, j: int, side_j: int):
        p1, p2, ok = tangent_points(
            self.center(i), self.radius(i), side_i, self.center(j), self.radius(j), side_j, self.tol
        )
        return p1, p2, bool(ok)

    # ---- plain values, for queries on one point of one circle ---------------------------

    def blocked_arc_columns(self) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """Every circle's blocked arcs as columns: ``(first, columns)``, where circle i has
        rows ``first[i]:first[i + 1]`` of each column, in the order `free_sweep` and
        `point_blocked` scan them. The columns are the mid angle, the half width and the
        inner half width [rad], the owner (-1: a wall), the cos and sin of the mid angle,
        the cos of the inner half width (2 when no part of the arc is inside by more than
        the tolerance), and whether the owner is a disk that touches the circle, within
        three tolerances as pinches are."""
        circle = np.repeat(np.arange(len(self)), np.diff(self._first))
        owner = self._owner
        centers, radii = self.disks.centers, self.disks.radii
        other = np.maximum(owner, 0)
        spacing = np.hypot(*(centers[other] - centers[circle]).T)
        touching = (owner >= 0) & (spacing >= radii[circle] + radii[other] - 3 * self.tol)
        columns = (
            self._mid, self._half, self._inner_half, owner,
            self._ax, self._ay, self._cos_inner, touching,
        )  # fmt: skip
        return self._first, columns
