"""The `tangent-graph` method: the paper's tangent visibility graph (§III, §IV.A).

Where the line toward the goal is blocked, it is replaced by the two tangents to the first
obstacle hit; a blocked tangent branches again; every branch walks the obstacle boundary
until a tangent leaves it toward the goal. Dijkstra picks the shortest branch.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner._branching import Origin, TreeBuilder, grow_tree, tangent_branch
from planner._checks import count_at_least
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
    """

    max_nodes: int = 20_000

    def __post_init__(self) -> None:
        count_at_least(self.max_nodes, 2, "max_nodes")


def _avoid(
    builder: TreeBuilder, origin: Origin, prefix, line_start, obstacle: int, side: int
) -> bool:
    return tangent_branch(builder, origin, obstacle, side)


def solve(problem: Problem, options: Options) -> tuple[Trajectory | None, SearchTree]:
    """Shortest path in the paper's tangent visibility tree; None when no branch arrives."""
    return grow_tree(problem, _avoid, options.max_nodes)
