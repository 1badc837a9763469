"""The `tangent-graph` method: the paper's tangent visibility graph (§III, §IV.A).

Where the line toward the goal is blocked, it is replaced by the two tangents to the first
obstacle hit; a blocked tangent branches again; every branch walks the obstacle boundary
until a tangent leaves it toward the goal. Dijkstra picks the shortest branch.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner._branching import Origin, TreeBuilder, grow_tree, tangent_branch
from planner.budget import Budget, checked_budget_options
from planner.obstacles import ObstacleField
from planner.problem import Problem, SearchTree
from planner.trajectory import Trajectory

__all__ = ["Options", "solve"]


@dataclass(frozen=True, slots=True)
class Options:
    """Parameters of `tangent-graph`.

    Attributes
    ----------
    max_nodes : int
        Size bound of the tree of paths; branches beyond it are dropped.
    time_limit : float or None
        Bound [s] on the planning time; the best path found by then is returned.
    """

    max_nodes: int = 20_000
    time_limit: float | None = None

    def __post_init__(self) -> None:
        checked_budget_options(self)


def _avoid(
    builder: TreeBuilder, origin: Origin, prefix, line_start, obstacle: int, side: int
) -> bool:
    return tangent_branch(builder, origin, obstacle, side)


def solve(problem: Problem, options: Options) -> tuple[Trajectory | None, SearchTree]:
    """Shortest path in the paper's tangent visibility tree; None when no branch arrives."""
    budget = Budget.of(options)
    return grow_tree(ObstacleField(problem, budget), _avoid, budget)
