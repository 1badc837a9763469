"""Inflated obstacles prepared for fast validity queries on segments, arcs and boundary walks."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.geometry import (
    CONTACT_TOL,
    TAU,
    Disk,
    DiskSet,
    arc_min_distances,
    covered_arcs,
    free_sweep,
    segment_distances,
    segment_entry,
    tangent_segment,
)
from planner.problem import Problem
from planner.trajectory import Arc, Line

__all__ = ["DUPLICATE_FRACTION", "PINCH_TOL", "Leave", "ObstacleField", "merge_near_duplicates"]

#: A segment or arc passing closer than this [m] to the touching point of two disks is taken
#: to slip between them, and is blocked.
PINCH_TOL = 10 * CONTACT_TOL


@dataclass(frozen=True, slots=True)
class Leave:
    """A tangent leaving circle `circle` on `side` after an arc of `sweep` [rad] from `angle`."""

    circle: int
    side: int
    angle: float
    sweep: float
    point: np.ndarray
    end: np.ndarray

    def segments(self, field: ObstacleField) -> list[Arc | Line]:
        """The arc on the circle, then the tangent line."""
        out: list[Arc | Line] = []
        if self.sweep > 0:
            out.append(field.arc(self.circle, self.angle, self.side * self.sweep))
        out.append(Line(self.point, self.end))
        return out


def _segment_enters(px, py, dx, dy, centers, radii) -> bool:
    """True if the segment from (px, py) along (dx, dy) comes closer to a center than its
    radius less `CONTACT_TOL` (radius 0: closer than `PINCH_TOL`, for the pinch points)."""
    wx = centers[:, 0] - px
    wy = centers[:, 1] - py
    dd = dx * dx + dy * dy
    t = np.clip((wx * dx + wy * dy) / dd, 0.0, 1.0) if dd > 0 else 0.0
    wx -= t * dx
    wy -= t * dy
    reach = np.where(radii > 0, radii - CONTACT_TOL, PINCH_TOL)
    return bool((wx * wx + wy * wy < reach * reach).any())


#: Disks whose centres and radii differ by less than this fraction of their radius are
#: planned around as one: their smallest enclosing disk. Closer than that, each one's
#: tolerance band hides the points where a path would pass from one boundary to the other.
DUPLICATE_FRACTION = 1e-3


def _near_duplicate_pairs(disks: DiskSet, pairs: np.ndarray) -> np.ndarray:
    i, j = pairs[:, 0], pairs[:, 1]
    spread = np.hypot(*(disks.centers[i] - disks.centers[j]).T)
    spread += np.abs(disks.radii[i] - disks.radii[j])
    return pairs[spread <= DUPLICATE_FRACTION * np.maximum(disks.radii[i], disks.radii[j])]


def merge_near_duplicates(disks) -> list[Disk]:
    """`disks` with each group of near-duplicates replaced by its smallest enclosing disk.

    Examples
    --------
    >>> merged = merge_near_duplicates([Disk((0, 0), 1), Disk((1e-4, 0), 1), Disk((5, 0), 1)])
    >>> [(round(d.center[0], 6), round(d.radius, 6)) for d in merged]
    [(5e-05, 1.00005), (5.0, 1.0)]
    """
    merged = list(disks)
    while True:
        found = DiskSet(merged)
        near = _near_duplicate_pairs(found, found.overlapping_pairs())
        if not len(near):
            return merged
        i, j = near[0]
        merged[i] = _enclosing(merged[i], merged[j])
        del merged[j]


def _enclosing(a: Disk, b: Disk) -> Disk:
    """The smallest disk containing disks `a` and `b`."""
    d = math.dist(a.center, b.center)
    if d + b.radius <= a.radius:
        return a
    if d + a.radius <= b.radius:
        return b
    radius = 0.5 * (d + a.radius + b.radius)
    t = (radius - a.radius) / d
    center = (
        a.center[0] + t * (b.center[0] - a.center[0]),
        a.center[1] + t * (b.center[1] - a.center[1]),
    )
    return Disk(center, radius)


class ObstacleField:
    """The problem's inflated disks with their overlaps precomputed.

    Disks that touch or overlap form walls: the part of a circle inside a neighbour is
    blocked for boundary walks, and the touching points ("pinches") block any segment or
    arc that would slip through them.
    """

    __slots__ = (
        "_by_x",
        "_interval_axes",
        "_interval_cos",
        "_reach",
        "_sorted_x",
        "alive",
        "disks",
        "half",
        "mid",
        "pinches",
    )

    def __init__(self, problem: Problem) -> None:
        self.disks = DiskSet(problem.inflated_obstacles)
        pairs = self.disks.overlapping_pairs()
        if len(_near_duplicate_pairs(self.disks, pairs)):
            self.disks = DiskSet(merge_near_duplicates(problem.inflated_obstacles))
            pairs = self.disks.overlapping_pairs()
        n = len(self.disks)
        centers, radii = self.disks.centers, self.disks.radii
        i, j = pairs[:, 0], pairs[:, 1]
        d = np.hypot(*(centers[j] - centers[i]).T)
        # Each disk of a pair blocks the arc of the other's circle that it covers; a disk
        # inside another (touching it from within, or a duplicate) blocks none of it.
        circle, other = np.concatenate([i, j]), np.concatenate([j, i])
        spacing = np.concatenate([d, d])
        inside = spacing + radii[other] <= radii[circle] + CONTACT_TOL
        circle, other = circle[~inside], other[~inside]
        mid, half = covered_arcs(centers[circle], radii[circle], centers[other], radii[other])
        covers = half >= 0
        circle, mid, half = circle[covers], mid[covers], half[covers]
        order = np.argsort(circle, kind="stable")
        circle, mid, half = circle[order], mid[order], half[order]
        counts = np.bincount(circle, minlength=n)
        splits = np.cumsum(counts)[:-1]
        self.mid: list[np.ndarray] = np.split(mid, splits)
        self.half: list[np.ndarray] = np.split(half, splits)
        self.alive = np.bincount(circle, weights=half >= math.pi, minlength=n) == 0
        # Disks that overlap by up to 2 * CONTACT_TOL still let a segment through their lens
        # without entering either by CONTACT_TOL: they pinch, like disks that just touch.
        touching = d >= radii[i] + radii[j] - 3 * CONTACT_TOL
        self.pinches = (
            centers[i[touching]]
            + (centers[j[touching]] - centers[i[touching]])
            * (radii[i[touching]] / d[touching])[:, None]
        ).reshape(-1, 2)
        # Disks sorted by x, so a segment is checked only against those within its x-range.
        self._by_x = np.argsort(centers[:, 0], kind="stable")
        self._sorted_x = centers[self._by_x, 0]
        self._reach = float(radii.max()) if n else 0.0
        # A point at unit direction u on circle i is blocked when u . axis >= cos(half) for
        # one of its intervals: no angles to wrap. Padding never blocks (cos > 1).
        width = max(int(counts.max()) if n else 0, 1)
        slot = np.arange(len(circle)) - np.repeat(np.cumsum(counts) - counts, counts)
        self._interval_axes = np.zeros((n, width, 2))
        self._interval_cos = np.full((n, width), 2.0)
        self._interval_axes[circle, slot] = np.stack([np.cos(mid), np.sin(mid)], axis=-1)
        self._interval_cos[circle, slot] = np.cos(half)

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
        """True where the point at `angles` on circle `circles` lies in a neighbour disk."""
        angles = np.asarray(angles, dtype=float)
        return self.directions_blocked(circles, np.cos(angles), np.sin(angles))

    def directions_blocked(self, circles, ux, uy) -> np.ndarray:
        """`boundary_blocked` for points given by their unit directions from the centre."""
        circles = np.asarray(circles, dtype=int)
        axes = self._interval_axes[circles]
        dot = np.asarray(ux)[..., None] * axes[..., 0] + np.asarray(uy)[..., None] * axes[..., 1]
        return (dot >= self._interval_cos[circles]).any(axis=-1)

    def free_sweep(self, i: int, angle: float, side: int) -> float:
        """How far [rad] one can walk along circle `i` from `angle` on `side`."""
        return free_sweep(angle, side, self.mid[i], self.half[i])

    def first_blocker_of_walk(self, i: int, angle: float, side: int) -> int:
        """The neighbour disk a walk along circle `i` from `angle` on `side` runs into."""
        edge = self.mid[i] - side * self.half[i]
        k = int(np.argmin((side * (edge - angle)) % TAU))
        rel = self.disks.centers - self.point_on(i, edge[k])
        dist = np.hypot(rel[:, 0], rel[:, 1]) - self.disks.radii
        dist[i] = np.inf
        return int(np.argmin(dist))

    @staticmethod
    def sweep_between(from_angle, to_angle, side: int):
        """Sweep [rad, in 0..2pi) walking on `side` from `from_angle` to `to_angle`."""
        sweep = (side * (np.asarray(to_angle) - from_angle)) % TAU
        return np.where(sweep > TAU - 1e-9, 0.0, sweep)

    def arc(self, i: int, start_angle: float, signed_sweep: float) -> Arc:
        return Arc(tuple(self.disks.centers[i]), self.radius(i), start_angle, signed_sweep)

    # ---- segment and arc queries --------------------------------------------------------

    def segment_clear(self, p, q) -> bool:
        """True if the segment p-q enters no disk and slips through no pinch.

        Only the disks whose x-range meets the segment's are tested: this runs once per
        node the exact search pops, so it is written for one segment and few disks.
        """
        px, py = float(p[0]), float(p[1])
        dx, dy = float(q[0]) - px, float(q[1]) - py
        lo, hi = np.searchsorted(
            self._sorted_x, (min(px, px + dx) - self._reach, max(px, px + dx) + self._reach)
        )
        idx = self._by_x[lo:hi]
        if _segment_enters(px, py, dx, dy, self.disks.centers[idx], self.disks.radii[idx]):
            return False
        return not (
            len(self.pinches)
            and _segment_enters(px, py, dx, dy, self.pinches, np.full(len(self.pinches), 0.0))
        )

    def first_hit(self, p, q) -> int:
        """Index of the first disk the segment p-q enters (or slips past at a pinch), or -1."""
        entry = segment_entry(p, q, self.disks.centers, self.disks.radii - CONTACT_TOL)
        best = int(np.argmin(entry)) if len(entry) else -1
        best_t = entry[best] if best >= 0 else np.inf
        if len(self.pinches):
            d = segment_distances(p, q, self.pinches)
            close = np.flatnonzero(d < PINCH_TOL)
            if len(close):
                direction = np.asarray(q, float) - np.asarray(p, float)
                t = (self.pinches[close] - p) @ direction / max(direction @ direction, 1e-300)
                k = int(np.argmin(t))
                if t[k] < best_t:
                    rel = self.disks.centers - self.pinches[close[k]]
                    gap = np.abs(np.hypot(rel[:, 0], rel[:, 1]) - self.disks.radii)
                    return int(np.argmin(gap))
        return best if np.isfinite(best_t) else -1

    def arc_clear(self, arc: Arc, touching: int = -1) -> bool:
        """True if `arc` (not on an obstacle circle) enters no disk and no pinch.

        The disk `touching` may be touched at the arc's end, where the arc joins it.
        """
        d = arc_min_distances(
            arc.center, arc.radius, arc.start_angle, arc.sweep, self.disks.centers
        )
        if (d < self.disks.radii - CONTACT_TOL).any():
            return False
        if len(self.pinches):
            dp = arc_min_distances(arc.center, arc.radius, arc.start_angle, arc.sweep, self.pinches)
            near = dp < PINCH_TOL
            if touching >= 0 and near.any():
                rel = self.pinches[near] - arc.end
                near_end = np.hypot(rel[:, 0], rel[:, 1]) < 1e-6
                return bool(near_end.all())
            return not near.any()
        return True

    def arc_blocker(self, arc: Arc, touching: int = -1) -> int:
        """The disk `arc` enters most deeply (other than `touching`, which it may graze)."""
        d = arc_min_distances(
            arc.center, arc.radius, arc.start_angle, arc.sweep, self.disks.centers
        )
        depth = d - self.disks.radii
        if touching >= 0:
            depth[touching] = max(depth[touching], 0.0)
        return int(np.argmin(depth))

    # ---- tangents -----------------------------------------------------------------------

    def leave_toward(self, i: int, angle: float, side: int, target) -> Leave | None:
        """The tangent from circle `i` (walked on `side` from `angle`) to point `target`.

        None when the tangent does not exist (target inside the circle).
        """
        p1, _, ok = tangent_segment(self.center(i), self.radius(i), side, target, 0.0, 1)
        if not ok:
            return None
        departure = self.angle_of(i, p1)
        sweep = float(self.sweep_between(angle, departure, side))
        return Leave(i, side, angle, sweep, p1, np.asarray(target, dtype=float))

    def walk_clear(self, leave: Leave) -> bool:
        """True if the arc of `leave` stays on free boundary."""
        return leave.sweep <= self.free_sweep(leave.circle, leave.angle, leave.side) + 1e-12

    def tangent_from_point(self, point, j: int, side: int):
        """Tangent from `point` to circle `j`, arriving on `side`: (arrival point, ok)."""
        _, p2, ok = tangent_segment(point, 0.0, 1, self.center(j), self.radius(j), side)
        return p2, bool(ok)

    def bitangent(self, i: int, side_i: int, j: int, side_j: int):
        """Tangent leaving circle `i` on `side_i` and reaching `j` on `side_j`."""
        p1, p2, ok = tangent_segment(
            self.center(i), self.radius(i), side_i, self.center(j), self.radius(j), side_j
        )
        return p1, p2, bool(ok)
