"""Disks and the tangent, bitangent and intersection queries the planners are built from.

Obstacles are closed disks. Two disks that touch or overlap form a wall: no path passes
between them. A path may graze a disk it is tangent to; every other disk must be kept at
least `CONTACT_TOL` away, so that a line through the touching point of two disks is blocked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from planner.checks import finite, point
from planner.errors import InvalidProblemError

__all__ = [
    "CONTACT_TOL",
    "Disk",
    "DiskSet",
    "arc_min_distances",
    "clipped",
    "covered_arcs",
    "distances_around_disk",
    "free_sweep",
    "segment_distances",
    "segments_enter_disks",
    "tangent_normals",
    "tangent_points",
    "tangent_segment",
    "walk_reaches",
    "wrap_angle",
]

#: Distance [m] under which a point is taken to touch a disk.
CONTACT_TOL = 1e-7
TAU = 2.0 * math.pi


def clipped(values, lo, hi):
    """`values` limited to [lo, hi], as `np.clip` but without its overhead, which on the
    small arrays of a search costs several times the arithmetic."""
    return np.minimum(np.maximum(values, lo), hi)


def wrap_angle(angle):
    """Wrap angles [rad] to [-pi, pi); a float stays a float (cheap in a control loop),
    anything else becomes an array."""
    if isinstance(angle, float | int):
        return (angle + math.pi) % TAU - math.pi
    return (np.asarray(angle) + math.pi) % TAU - math.pi


@dataclass(frozen=True, slots=True)
class Disk:
    """A disk with `center` [m] and `radius` [m].

    Examples
    --------
    >>> Disk((0, 0), 1.0).inflated(0.5)
    Disk(center=(0.0, 0.0), radius=1.5)
    """

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        x, y = point(self.center, "disk.center", InvalidProblemError)
        radius = finite(self.radius, "disk.radius", InvalidProblemError)
        if radius <= 0:
            raise InvalidProblemError(f"must be > 0, got {radius}", "disk.radius")
        object.__setattr__(self, "center", (x, y))
        object.__setattr__(self, "radius", radius)

    def inflated(self, margin: float) -> Disk:
        """The disk grown by `margin` [m] (the robot radius plus clearance)."""
        return Disk(self.center, self.radius + margin)

    def signed_distance(self, point: tuple[float, float]) -> float:
        """Distance [m] from `point` to the boundary: negative inside."""
        return math.dist(point, self.center) - self.radius


class DiskSet:
    """Disks as arrays, for vectorised queries: `centers` (n, 2) and `radii` (n,) [m].

    Neighbour queries group the disks by size (from the smallest up, radii within a factor
    of eight of the group's smallest), each group with its own k-d tree and x order, so that
    one large disk does not make every query reach as far as it does.
    """

    __slots__ = ("_groups", "_tree", "centers", "radii")

    def __init__(self, disks: tuple[Disk, ...] | list[Disk]) -> None:
        self._set(
            np.array([d.center for d in disks], dtype=float).reshape(-1, 2),
            np.array([d.radius for d in disks], dtype=float),
        )

    @classmethod
    def of_arrays(cls, centers, radii) -> DiskSet:
        disks = cls.__new__(cls)
        disks._set(np.array(centers, dtype=float).reshape(-1, 2), np.array(radii, dtype=float))
        return disks

    def _set(self, centers: np.ndarray, radii: np.ndarray) -> None:
        self.centers, self.radii = centers, radii
        self.centers.setflags(write=False)
        self.radii.setflags(write=False)
        self._groups: list[_SizeGroup] | None = None
        self._tree: cKDTree | None = None

    def __len__(self) -> int:
        return len(self.radii)

    def __repr__(self) -> str:
        return f"DiskSet(<{len(self)} disks>)"

    def groups(self) -> list[_SizeGroup]:
        """The disks by size, smallest first."""
        if self._groups is None:
            order = np.argsort(self.radii, kind="stable")
            radii = self.radii[order]
            self._groups, first = [], 0
            while first < len(order):
                end = int(np.searchsorted(radii, 8.0 * radii[first], side="left"))
                end = max(end, first + 1)
                self._groups.append(_SizeGroup(self.centers, self.radii, np.sort(order[first:end])))
                first = end
        return self._groups

    def tree(self) -> cKDTree:
        """A k-d tree of every centre, its indices the disks': the size group's own when
        all the disks are of one size."""
        if self._tree is None:
            groups = self.groups()
            self._tree = groups[0].tree if len(groups) == 1 else cKDTree(self.centers)
        return self._tree

    def signed_distances(self, point) -> np.ndarray:
        """Distance [m] from `point` to each disk's boundary, negative inside."""
        return np.hypot(*(self.centers - np.asarray(point, float)).T) - self.radii

    def near(self, point, distance: float) -> np.ndarray:
        """Indices, ascending, of the disks that come within `distance` [m] of `point`."""
        point = np.asarray(point, dtype=float)
        found = [
            group.members[
                np.asarray(
                    group.tree.query_ball_point(point, distance + group.reach), dtype=np.int64
                )
            ]
            for group in self.groups()
        ]
        idx = np.sort(np.concatenate([np.empty(0, dtype=np.int64), *found]).astype(np.int64))
        return idx[np.hypot(*(self.centers[idx] - point).T) <= distance + self.radii[idx]]

    def around_segment(self, p, q) -> np.ndarray:
        """Indices of the disks that may meet the segment p-q (a superset: those that come
        within their size group's largest radius of the ball around it)."""
        mid = (0.5 * (float(p[0]) + float(q[0])), 0.5 * (float(p[1]) + float(q[1])))
        half = 0.5 * math.dist(p, q)
        found = [
            group.members[group.tree.query_ball_point(mid, half + group.reach, return_sorted=False)]
            for group in self.groups()
        ]
        return found[0] if len(found) == 1 else np.concatenate([np.empty(0, np.int64), *found])

    def reaching_x(self, lo: float, hi: float) -> np.ndarray:
        """Indices of the disks whose x-extent may meet [lo, hi] [m] (a superset)."""
        parts = []
        for group in self.groups():
            a, b = np.searchsorted(group.xs, (lo - group.reach, hi + group.reach))
            parts.append(group.by_x[a:b])
        return np.concatenate(parts) if parts else np.empty(0, dtype=np.int64)

    def overlapping_pairs(self, tol: float = CONTACT_TOL) -> np.ndarray:
        """Index pairs ``(i, j)``, i < j, of disks that touch or overlap, shape (m, 2)."""
        if len(self) < 2:
            return np.empty((0, 2), dtype=int)
        groups = self.groups()
        found = []
        for index, big in enumerate(groups):
            pairs = big.tree.query_pairs(2.0 * big.reach + tol, output_type="ndarray")
            found.append(big.members[pairs.reshape(-1, 2)])
            for small in groups[:index]:
                hits = small.tree.query_ball_point(
                    self.centers[big.members], self.radii[big.members] + small.reach + tol
                )
                counts = np.fromiter((len(h) for h in hits), dtype=np.int64, count=len(hits))
                if counts.sum():
                    flat = np.concatenate([np.asarray(h, dtype=np.int64) for h in hits])
                    found.append(
                        np.stack([np.repeat(big.members, counts), small.members[flat]], axis=1)
                    )
        pairs = np.concatenate(found).astype(np.int64)
        i, j = pairs[:, 0], pairs[:, 1]
        d = np.hypot(*(self.centers[i] - self.centers[j]).T)
        touch = d <= self.radii[i] + self.radii[j] + tol
        i, j = np.minimum(i[touch], j[touch]), np.maximum(i[touch], j[touch])
        order = np.argsort(i * len(self) + j)
        return np.column_stack([i[order], j[order]])


class _SizeGroup:
    """Disks of one size class: their indices, k-d tree, x order and largest radius."""

    __slots__ = ("by_x", "members", "reach", "tree", "xs")

    def __init__(self, centers: np.ndarray, radii: np.ndarray, members: np.ndarray) -> None:
        self.members = members
        self.tree = cKDTree(centers[members])
        self.reach = float(radii[members].max())
        self.by_x = members[np.argsort(centers[members, 0], kind="stable")]
        self.xs = centers[self.by_x, 0]


def tangent_normals(c1, r1, s1, c2, r2, s2, tol: float = CONTACT_TOL):
    """Directed common tangents from circle 1 to circle 2, vectorised over any argument, as
    the left normal of each tangent's direction of travel.

    `s` is the side of travel: +1 when the circle lies to the left of the direction of
    motion (counter-clockwise around it), -1 when it lies to the right. A radius of zero makes
    the circle a point, where `s` does not matter. For each combination there is at most one
    tangent that leaves circle 1 on side `s1` and reaches circle 2 on side `s2`; the outer
    tangents have ``s1 == s2``, the inner ones ``s1 != s2``. The tangent touches circle k at
    ``c_k - s_k * r_k * normal``.

    Returns
    -------
    nx, ny : ndarray
        The components of the unit normal.
    valid : ndarray of bool
        False where that tangent does not exist (one circle inside the other, or the inner
        tangent of circles that touch or overlap).
    """
    c1 = np.asarray(c1, dtype=float)
    c2 = np.asarray(c2, dtype=float)
    dx = c2[..., 0] - c1[..., 0]
    dy = c2[..., 1] - c1[..., 1]
    # Coincident centres give NaN, which fails every comparison: no tangent.
    dist = np.hypot(dx, dy)
    dist = np.where(dist > 0, dist, np.nan)
    offset = s2 * r2 - s1 * r1
    k = offset / dist
    ux, uy = dx / dist, dy / dist
    valid = np.abs(k) < 1.0
    k = clipped(k, -1.0, 1.0)
    point1, point2 = np.equal(r1, 0), np.equal(r2, 0)
    if point1.any() or point2.any():
        # A point on the circle (as a start or goal may be) has one tangent: the point.
        valid |= (point1 | point2) & (np.abs(offset) <= dist + tol)
    # Inner tangents of touching disks degenerate to the touching point: treat as a wall.
    inner = np.not_equal(s1, s2) & ~point1 & ~point2
    valid &= ~(inner & (dist <= r1 + r2 + tol))
    m = np.sqrt(1.0 - k * k)
    return k * ux - m * uy, k * uy + m * ux, valid


def tangent_segment(c1, r1, s1, c2, r2, s2, tol: float = CONTACT_TOL):
    """The tangents of `tangent_normals` as segments.

    Returns
    -------
    p1, p2 : ndarray, shape (..., 2)
        Tangent points on circle 1 and circle 2 [m].
    valid : ndarray of bool
        False where that tangent does not exist.

    Examples
    --------
    >>> p1, p2, ok = tangent_segment((0, 0), 1, 1, (4, 0), 1, 1)
    >>> p1.round(6).tolist(), p2.round(6).tolist(), bool(ok)
    ([0.0, -1.0], [4.0, -1.0], True)
    """
    nx, ny, valid = tangent_normals(c1, r1, s1, c2, r2, s2, tol)
    normal = np.stack([nx, ny], axis=-1)
    p1 = (
        np.asarray(c1, dtype=float)
        - (np.asarray(s1) * np.asarray(r1, dtype=float))[..., None] * normal
    )
    p2 = (
        np.asarray(c2, dtype=float)
        - (np.asarray(s2) * np.asarray(r2, dtype=float))[..., None] * normal
    )
    return p1, p2, valid


def tangent_points(c1, r1: float, s1: int, c2, r2: float, s2: int, tol: float = CONTACT_TOL):
    """`tangent_segment` for one tangent, in plain floats: the branching methods ask for
    thousands one at a time, where numpy's per-call cost would dominate.

    Returns ``(p1, p2, valid)`` with `p1`, `p2` arrays of shape (2,).
    """
    dx, dy = float(c2[0]) - float(c1[0]), float(c2[1]) - float(c1[1])
    dist = math.hypot(dx, dy)
    offset = s2 * r2 - s1 * r1
    if dist == 0:
        return np.asarray(c1, dtype=float), np.asarray(c2, dtype=float), False
    k = offset / dist
    on_circle = (r1 == 0 or r2 == 0) and abs(offset) <= dist + tol
    valid = abs(k) < 1.0 or on_circle
    if s1 != s2 and r1 > 0 and r2 > 0 and dist <= r1 + r2 + tol:
        valid = False
    k = min(max(k, -1.0), 1.0)
    m = math.sqrt(1.0 - k * k)
    ux, uy = dx / dist, dy / dist
    nx, ny = k * ux - m * uy, k * uy + m * ux
    p1 = np.array([c1[0] - s1 * r1 * nx, c1[1] - s1 * r1 * ny], dtype=float)
    p2 = np.array([c2[0] - s2 * r2 * nx, c2[1] - s2 * r2 * ny], dtype=float)
    return p1, p2, valid


def distances_around_disk(points, goal, center, radius: float) -> np.ndarray:
    """Length [m] of the shortest way from each of `points` (m, 2) to `goal` that does not
    enter the one disk (`center`, `radius`): the straight line where it misses the disk,
    else a tangent, an arc and a tangent. Points inside the disk get the straight line.

    Examples
    --------
    >>> around = distances_around_disk([[-2.0, 0.0]], (2.0, 0.0), (0.0, 0.0), 1.0)
    >>> bool(abs(around[0] - (2 * math.sqrt(3) + math.pi / 3)) < 1e-12)
    True
    """
    points = np.asarray(points, dtype=float)
    goal = np.asarray(goal, dtype=float)
    straight = np.hypot(*(points - goal).T)
    to_point = points - np.asarray(center, dtype=float)
    to_goal = goal - np.asarray(center, dtype=float)
    d_point = np.hypot(to_point[:, 0], to_point[:, 1])
    d_goal = math.hypot(to_goal[0], to_goal[1])
    if d_goal <= radius:
        return straight
    outside = d_point > radius
    safe = np.where(outside, d_point, 2.0 * radius)
    # The angle at the centre between point and goal, less the parts the tangents cover.
    between = np.arccos(clipped((to_point @ to_goal) / (safe * d_goal), -1.0, 1.0))
    arc = between - np.arccos(radius / safe) - math.acos(radius / d_goal)
    around = np.sqrt(safe * safe - radius * radius) + math.sqrt(d_goal**2 - radius**2)
    return np.where(outside & (arc > 0), around + radius * arc, straight)


def segment_distances(p, q, centers) -> np.ndarray:
    """Distance [m] from each center to the segment p-q; broadcasts over segments and centers.

    Examples
    --------
    >>> segment_distances((0, 0), (2, 0), [[1, 1], [3, 0], [-1, 0]]).tolist()
    [1.0, 1.0, 1.0]
    """
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    centers = np.asarray(centers, dtype=float)
    d = q - p
    w = centers - p
    dd = (d * d).sum(axis=-1)
    t = np.where(dd > 0, (w * d).sum(axis=-1) / np.where(dd > 0, dd, 1.0), 0.0)
    t = clipped(t, 0.0, 1.0)
    closest = p + t[..., None] * d
    diff = centers - closest
    return np.hypot(diff[..., 0], diff[..., 1])


def segments_enter_disks(px, py, qx, qy, cx, cy, reach2) -> np.ndarray:
    """Which of m segments, from (`px`, `py`) to (`qx`, `qy`) (each of shape (m,)), come
    closer than the reach to one of their disks: centres (`cx`, `cy`) and squared reaches
    `reach2`, of shape (k, m) (disk i of segment j at [i, j]), or (k,) for disks that every
    segment is tested against.

    The hot loop of the exact planner, so it works on squared distances with few
    temporaries, and the disks run along the first axis: numpy's inner loops then run
    along the segments, which are many, not along a segment's few disks.
    """
    if np.ndim(cx) == 1:
        cx, cy, reach2 = cx[:, None], cy[:, None], reach2[:, None]
    dx = qx - px
    dy = qy - py
    wx = cx - px
    wy = cy - py
    # A segment of length zero is its start point (t = 0).
    t = clipped((wx * dx + wy * dy) / np.maximum(dx * dx + dy * dy, 1e-300), 0.0, 1.0)
    wx -= t * dx
    wy -= t * dy
    return (wx * wx + wy * wy < reach2).any(axis=0)


def segment_entry(p, q, centers, radii) -> np.ndarray:
    """Fraction along p-q at which the segment first enters each disk (inf if never)."""
    p = np.asarray(p, dtype=float)
    d = np.asarray(q, dtype=float) - p
    w = np.asarray(centers, dtype=float) - p
    a = float(d @ d)
    if a == 0.0:
        return np.full(len(radii), np.inf)
    b = w @ d
    # a (r² - h²) with h the centre's distance from the line, from the cross product: the
    # textbook b² - a c cancels catastrophically for a small disk on a long line.
    cross = w[..., 0] * d[1] - w[..., 1] * d[0]
    disc = a * np.asarray(radii) ** 2 - cross * cross
    root = np.sqrt(np.maximum(disc, 0.0))
    t_in = (b - root) / a
    t_out = (b + root) / a
    hit = (disc > 0) & (t_out > 0) & (t_in < 1)
    return np.where(hit, np.maximum(t_in, 0.0), np.inf)


def arc_min_distances(center, radius, start_angle, sweep, centers) -> np.ndarray:
    """Smallest distance [m] from each of `centers` to the arc (exact, not sampled).

    The distance from a point to the circle's points grows with the angular distance from
    the point's own direction, so the nearest arc point is either that direction (when the
    arc covers it) or one of the two ends.
    """
    center = np.asarray(center, dtype=float)
    rel = np.asarray(centers, dtype=float) - center
    dist = np.hypot(rel[:, 0], rel[:, 1])
    phi = np.arctan2(rel[:, 1], rel[:, 0])
    lo = start_angle if sweep >= 0 else start_angle + sweep
    covered = (phi - lo) % TAU <= abs(sweep)
    ends = np.array([start_angle, start_angle + sweep])
    end_points = center + radius * np.stack([np.cos(ends), np.sin(ends)], axis=-1)
    to_ends = np.hypot(
        *(np.asarray(centers)[:, None, :] - end_points[None, :, :]).transpose(2, 0, 1)
    )
    return np.where(covered, np.abs(dist - radius), to_ends.min(axis=1))


def covered_arcs(center, radius, centers, radii, tol: float | np.ndarray = CONTACT_TOL):
    """The arc of each circle (`center`, `radius`) inside the matching disk; broadcasts.

    Returns
    -------
    mid, half_width : ndarray
        The arc ``[mid - half_width, mid + half_width]`` [rad]; a half width of pi means
        the whole circle is covered, and -1 that none of it is.
    """
    rel = np.asarray(centers, dtype=float) - np.asarray(center, dtype=float)
    radius = np.asarray(radius, dtype=float)
    d = np.hypot(rel[..., 0], rel[..., 1])
    reach = np.asarray(radii, dtype=float) + tol
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = (d * d + radius * radius - reach * reach) / (2.0 * d * radius)
    kappa = np.where(d > 0, kappa, np.where(reach > radius, -2.0, 2.0))
    half = np.where(kappa < 1.0, np.arccos(np.clip(kappa, -1.0, 1.0)), -1.0)
    half = np.where(kappa <= -1.0, math.pi, half)
    return np.arctan2(rel[..., 1], rel[..., 0]), half


def walk_reaches(angle: float, side: int, mid, half, inner_half) -> np.ndarray:
    """How far [rad] one can travel along a circle from `angle` on `side` (+1 counter-
    clockwise) before each blocked interval ``mid ± half`` stops the walk.

    ``mid ± inner_half`` is the part of each interval that lies inside its blocker by more
    than the tolerance (negative: none). A walk that starts in an interval's tolerance band
    on its far side is leaving it, and that interval does not stop it; one that starts
    anywhere else in the interval is stopped at once (0). An interval ahead stops it at its
    near edge.
    """
    past_edge = (side * (angle - (mid - side * half))) % TAU
    inside = past_edge <= 2.0 * half
    leaving = inside & (past_edge > half + np.maximum(inner_half, 0.0))
    return np.where(leaving, np.inf, np.where(inside, 0.0, TAU - past_edge))


def free_sweep(angle: float, side: int, mid, half, inner_half=None) -> float:
    """How far [rad] one can travel along the circle from `angle` on `side` before a blocked
    interval stops the walk (2*pi if none does); see `walk_reaches`."""
    if len(mid) == 0:
        return TAU
    inner_half = half if inner_half is None else inner_half
    return float(min(walk_reaches(angle, side, mid, half, inner_half).min(), TAU))
