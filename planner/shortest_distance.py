"""The `shortest-distance` method: the paper's modification of the tangent graph (§IV.B).

The robot keeps to the line toward the goal and changes direction only near the obstacle
that blocks it: a turning arc of radius `turn_radius`, tangent to the line and to the
obstacle's inflated circle, the walk around the obstacle, and the tangent that leaves it
toward the goal. The approach runs along a line already known to be free up to the obstacle,
so only the leaving lines branch, and the tree is smaller than the tangent graph's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner._boundary import sweep_between
from planner._branching import Fate, Origin, TreeBuilder, Verdict, grow_tree, tangent_branch
from planner.budget import Budget, checked_budget_options
from planner.checks import positive_float
from planner.obstacles import ObstacleField
from planner.problem import Problem, SearchTree
from planner.trajectory import Arc, Line, Trajectory

__all__ = ["Options", "solve"]

#: Turning arcs tighter than this (in the unit frame: 1e-4 m in a 20 m world) are treated
#: as impossible rather than as corners.
MIN_TURN_RADIUS = 1e-5


@dataclass(frozen=True, slots=True)
class Options:
    """Parameters of `shortest-distance`.

    Attributes
    ----------
    turn_radius : float
        Radius [m] of the arc that turns off the line onto an obstacle; tighter where the
        obstacle is too close for it.
    max_nodes : int
        Size bound of the tree of paths; branches beyond it are dropped.
    time_limit : float or None
        Bound [s] on the planning time; the best path found by then is returned.
    """

    turn_radius: float = 0.3
    max_nodes: int = 20_000
    time_limit: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "turn_radius", positive_float(self.turn_radius, "turn_radius"))
        checked_budget_options(self)


def turn_onto(field, line_start, goal, obstacle: int, side: int, turn_radius: float):
    """Approach line and turning arc from the line `line_start` -> `goal` onto `obstacle`.

    Returns ``(approach, turn)`` or None when no turn of positive radius fits. Travelling on
    `side` around the obstacle (+1 counter-clockwise) means turning the other way first.
    In plain floats: it runs once for each turn the tree tries.
    """
    px, py = float(line_start[0]), float(line_start[1])
    dx, dy = float(goal[0]) - px, float(goal[1]) - py
    length = float(np.hypot(dx, dy))
    ux, uy = dx / length, dy / length  # along the line; its left normal is (-uy, ux)
    ox, oy = (float(v) for v in field.center(obstacle))
    # numpy's dot products, as BLAS rounds them, keep the turns those of the array version.
    rel = np.array([ox - px, oy - py])
    cx, cy = float(rel @ np.array([ux, uy])), float(rel @ np.array([-uy, ux]))
    radius = field.radius(obstacle)
    denominator = 2.0 * (radius - side * cy)
    if denominator <= 0:
        return None
    rho = min(turn_radius, (cx * cx + cy * cy - radius * radius) / denominator)
    if rho < MIN_TURN_RADIUS:
        return None
    offset = -side * rho
    reach = (radius + rho) ** 2 - (offset - cy) ** 2
    if reach < 0:
        return None  # the obstacle lies too far off the line for a turn to touch it
    along = cx - math.sqrt(reach)
    if along < -1e-12:
        return None
    along = max(along, 0.0)
    sx, sy = px + along * ux, py + along * uy
    tx, ty = sx + offset * -uy, sy + offset * ux
    if abs(math.dist((tx, ty), (ox, oy)) - (radius + rho)) > 1e-9:
        return None
    kx = ox + radius * (tx - ox) / (radius + rho)
    ky = oy + radius * (ty - oy) / (radius + rho)
    start_angle = math.atan2(sy - ty, sx - tx)
    end_angle = math.atan2(ky - ty, kx - tx)
    sweep = sweep_between(start_angle, end_angle, -side)
    turn = Arc((tx, ty), rho, start_angle, -side * sweep)
    return Line((px, py), (sx, sy)), turn


@dataclass(frozen=True, slots=True)
class Turn:
    """The way off a line onto an obstacle: the `approach` along the line, the turning
    arc `turn`, where it arrives on the obstacle (`arrival` [rad]) and the branch's `fate`."""

    approach: Line
    turn: Arc
    arrival: float
    fate: Fate


class TurnOff:
    """The `avoid` step of `shortest-distance`, with the turns off each line toward the
    goal, found once: every origin on one circle and side leaves by the same line."""

    __slots__ = ("_turns", "turn_radius")

    def __init__(self, turn_radius: float) -> None:
        self.turn_radius = turn_radius
        self._turns: dict[tuple, Turn | None] = {}

    def __call__(
        self, builder: TreeBuilder, origin: Origin, prefix, line_start, obstacle: int, side: int
    ) -> bool:
        # Where no turn off the line fits (a wall bends back toward the robot), the paper's
        # underlying tangent path is kept unmodified for that branch.
        return self._branch(
            builder, origin, prefix, line_start, obstacle, side, 0, set()
        ) or tangent_branch(builder, origin, obstacle, side)

    def _turn(self, builder: TreeBuilder, line_start, obstacle: int, side: int) -> Turn | None:
        field = builder.field
        pieces = turn_onto(field, line_start, builder.goal, obstacle, side, self.turn_radius)
        if pieces is None:
            return None
        approach, turn = pieces
        if not field.segment_clear(approach.start, approach.end):
            return None
        if not field.arc_clear(turn):
            if not len(field.disks.near(turn.center, turn.radius)):
                return None  # it only leaves the bounds: no obstacle to aim at instead
            blocker = field.arc_blocker(turn, touching=obstacle)
            return Turn(approach, turn, math.nan, Fate(Verdict.SPLITS, blocker))
        arrival = builder.table.angle_of(obstacle, turn.end)
        if builder.table.point_blocked(obstacle, arrival):
            return None
        return Turn(approach, turn, arrival, builder.landing(obstacle, side, arrival))

    def _branch(
        self, builder: TreeBuilder, origin: Origin, prefix, line_start, obstacle: int,
        side: int, depth: int, tried: set,
    ) -> bool:  # fmt: skip
        """Branch off the line by a turn onto `obstacle` on `side`; True if a branch was
        added.

        A turn that clips another obstacle, or lands in the notch between two overlapping
        obstacles, is aimed at that obstacle instead.
        """
        if (obstacle, side) in tried or depth > builder.depth_limit:
            return False
        tried.add((obstacle, side))
        asked = (origin.node_id, obstacle, side)
        if asked not in self._turns:
            self._turns[asked] = self._turn(builder, line_start, obstacle, side)
        turn = self._turns[asked]
        if turn is None:
            return False

        def land() -> bool:
            key = ("turn", origin.node_id, obstacle, side)
            segments = [*prefix, turn.approach, turn.turn]
            return builder.add_edge(origin, key, segments, state=(obstacle, side, turn.arrival))

        def aim(other: int, other_side: int) -> bool:
            return self._branch(
                builder, origin, prefix, line_start, other, other_side, depth + 1, tried
            )

        return turn.fate.follow(side, aim, land)


def solve(problem: Problem, options: Options) -> tuple[Trajectory | None, SearchTree]:
    """Shortest path in the shortest-distance tree of paths; None when no branch arrives."""
    budget = Budget.of(options)
    field = ObstacleField(problem, budget)
    return grow_tree(field, TurnOff(options.turn_radius / field.frame.scale), budget)
