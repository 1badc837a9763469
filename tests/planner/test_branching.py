"""Cases of the paper methods' tree of paths that random worlds once found."""

import pytest

from planner import Disk, PlanStatus, Problem, check_trajectory, plan


@pytest.mark.parametrize("method", ["tangent-graph", "shortest-distance"])
def test_a_turn_that_only_leaves_the_bounds_is_no_way_and_no_error(method):
    # The turn off the line onto the disk leaves the bounds and enters no disk: there was no
    # obstacle to aim at instead, and shortest-distance raised.
    problem = Problem(
        (0.0, -1.0),
        (-2.0, -1.125),
        (Disk((-1.25, -1.75), 0.75),),
        inflation=0.15625,
        bounds=(-3.0, -1.5, 3.0, 1.5),
    )
    result = plan(problem, method)
    assert result.status is PlanStatus.FOUND
    assert check_trajectory(problem, result.trajectory, 1e-6) == []
