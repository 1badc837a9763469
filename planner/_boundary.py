"""Each circle's centre and blocked arcs as plain floats, for queries on one point of one
circle.

`tangent-graph` and `shortest-distance` ask thousands of times where a walk along one circle
stops (`exact` asks once per node it expands), whether one point of it is blocked and at
what angle a point lies on it, each time for a circle of a few blocked arcs, where numpy's
cost per call is many times the arithmetic. `BoundaryTable` answers as
`ObstacleField.free_sweep`, `first_blocker_of_walk`, `point_blocked` and `angle_of` do, with
the same floating-point operations in the same order, so the answers are identical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from planner.geometry import TAU
from planner.obstacles import ObstacleField

__all__ = ["UNBLOCKED", "BlockedArc", "BoundaryTable", "Walk", "sweep_between"]


class BlockedArc(NamedTuple):
    """The arc ``mid ± half`` [rad] of a circle that `owner` blocks (-1: a wall); the part
    ``mid ± inner_half`` lies inside it by more than the tolerance. `ux`, `uy` are the
    mid direction and `cos_inner` the cosine of `inner_half` (2 when negative). `pinch`
    says that the owner is a disk that touches the circle: the arc is the tolerance band
    round their touching point."""

    mid: float
    half: float
    inner_half: float
    owner: int
    ux: float
    uy: float
    cos_inner: float
    pinch: bool

    def reach(self, angle: float, side: int) -> float:
        """How far [rad] a walk from `angle` on `side` gets before this arc stops it
        (`geometry.walk_reaches`)."""
        past_edge = (side * (angle - (self.mid - side * self.half))) % TAU
        if past_edge > 2.0 * self.half:
            return TAU - past_edge
        leaving = past_edge > self.half + max(self.inner_half, 0.0)
        return math.inf if leaving else 0.0


@dataclass(frozen=True, slots=True)
class Walk:
    """A walk along a circle: how far [rad] it gets (2 pi when nothing stops it) and, when
    something does, the neighbour it runs into (-1 for a wall)."""

    sweep: float
    blocker: int


#: The walk around a circle that nothing blocks.
UNBLOCKED = Walk(TAU, -1)


def sweep_between(from_angle: float, to_angle: float, side: int) -> float:
    """`ObstacleField.sweep_between` for one pair of angles."""
    sweep = (side * (to_angle - from_angle)) % TAU
    return 0.0 if sweep > TAU - 1e-9 else sweep


class BoundaryTable:
    """The centres and blocked arcs of the field's circles, read from the field once."""

    __slots__ = ("_arcs", "_columns", "_first", "_radii", "_tol", "_x", "_y")

    def __init__(self, field: ObstacleField) -> None:
        first, self._columns = field.blocked_arc_columns()
        self._first = first.tolist()
        # Flat lists: a list of pairs takes five times as long to make.
        self._x = field.disks.centers[:, 0].tolist()
        self._y = field.disks.centers[:, 1].tolist()
        self._radii = field.disks.radii.tolist()
        self._tol = field.tol
        self._arcs: dict[int, list[BlockedArc]] = {}

    def arcs(self, i: int) -> list[BlockedArc]:
        if i not in self._arcs:
            # Read a circle's arcs as plain numbers only when it is first asked for: a
            # search meets few of the circles of a large field. Named tuples: thousands
            # per plan, at a fraction of a frozen dataclass's cost.
            span = slice(self._first[i], self._first[i + 1])
            rows = zip(*(column[span].tolist() for column in self._columns), strict=True)
            self._arcs[i] = list(map(BlockedArc._make, rows))
        return self._arcs[i]

    def angle_of(self, i: int, point) -> float:
        """`ObstacleField.angle_of`: the angle [rad] of `point` seen from the centre of `i`."""
        x, y = self._x[i], self._y[i]
        return math.atan2(float(point[1]) - y, float(point[0]) - x)

    def walk(self, i: int, angle: float, side: int) -> Walk:
        """The walk along circle `i` from `angle` on `side`; its blocker is the first arc
        of least reach, as `numpy.argmin` picks it."""
        arcs = self.arcs(i)
        if not arcs:
            return UNBLOCKED
        best, blocker = arcs[0].reach(angle, side), arcs[0].owner
        for arc in arcs[1:]:
            reach = arc.reach(angle, side)
            if reach < best:
                best, blocker = reach, arc.owner
        return Walk(min(best, TAU), blocker)

    def point_blocked(self, i: int, angle: float) -> bool:
        """True where the point at `angle` on circle `i` lies in a neighbour (or beyond a
        wall) by more than the tolerance."""
        ux, uy = math.cos(angle), math.sin(angle)
        return any(ux * arc.ux + uy * arc.uy > arc.cos_inner for arc in self.arcs(i))

    def pinching(self, i: int, angle: float) -> int:
        """The disk that touches circle `i` where the point at `angle` lies, within the
        tolerance of their touching point; -1 if none does."""
        for arc in self.arcs(i):
            if arc.pinch and abs((angle - arc.mid + math.pi) % TAU - math.pi) <= arc.half:
                return arc.owner
        return -1

    def deepest_neighbour(self, i: int, point) -> int:
        """The disk that holds `point`, a point of circle `i`, most deeply (the first such
        on a tie), if one holds it by more than twice the tolerance; else -1.

        Any disk that holds a point of the circle that deeply overlaps the circle and does
        not lie inside it, so it blocks an arc of the circle: only those few are measured.
        """
        x, y = float(point[0]), float(point[1])
        deepest, depth = -1, -2 * self._tol
        for arc in self.arcs(i):
            if arc.owner >= 0:
                owner = arc.owner
                distance = math.hypot(x - self._x[owner], y - self._y[owner]) - self._radii[owner]
                if distance < depth or (distance == depth and owner < deepest):
                    deepest, depth = owner, distance
        return deepest
