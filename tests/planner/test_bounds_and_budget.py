"""Field bounds (every method keeps its path inside the walls), the hard budget on every
method (time_limit, max_nodes, and the plan's `cut`), and `check_trajectory` on analytic
cases."""

import gc
import math
import time

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planner import (
    METHODS,
    Arc,
    Disk,
    InvalidProblemError,
    Line,
    PlannerError,
    Problem,
    Trajectory,
    check_trajectory,
    plan,
)
from planner.budget import Budget, TimeLimitReached
from planner.obstacles import ObstacleField

disk = st.builds(Disk, st.tuples(st.floats(-4.0, 4.0), st.floats(-2.0, 2.0)), st.floats(0.1, 0.8))


@st.composite
def bounded_problems(draw):
    """Disks in a field whose walls may cut through some of them."""
    disks = tuple(draw(st.lists(disk, max_size=8)))
    inflation = draw(st.floats(0.0, 0.2))
    half_width, half_height = draw(st.floats(2.5, 5.0)), draw(st.floats(1.0, 2.5))
    bounds = (-half_width, -half_height, half_width, half_height)
    inner = st.tuples(
        st.floats(-half_width + inflation, half_width - inflation),
        st.floats(-half_height + inflation, half_height - inflation),
    )
    start, goal = draw(inner), draw(inner)
    assume(math.dist(start, goal) > 1e-3)
    try:
        return Problem(start, goal, disks, inflation, bounds=bounds)
    except InvalidProblemError:
        assume(False)


def leaves_bounds(problem, trajectory) -> list[str]:
    return [p for p in check_trajectory(problem, trajectory, 1e-6) if "field bounds" in p]


@settings(max_examples=40, deadline=None)
@given(problem=bounded_problems())
def test_every_method_keeps_inside_the_bounds_and_exact_is_shortest(problem):
    exact = plan(problem, "exact")
    for method in METHODS:
        result = plan(problem, method)
        if not result.found:
            continue
        assert exact.found, f"{method} found a path where exact found none"
        assert check_trajectory(problem, result.trajectory, 1e-6) == []
        assert exact.length <= result.length + 1e-9


def corridor(obstacles) -> Problem:
    """A 10 x 2.6 m corridor with the robot's centre kept 0.2 m off its walls."""
    return Problem((0.5, 1.3), (9.5, 1.3), obstacles, 0.2, bounds=(0.0, 0.0, 10.0, 2.6))


@pytest.mark.parametrize("method", METHODS)
def test_a_corridor_with_obstacles_is_planned_inside_it(method):
    problem = corridor(
        (Disk((3.0, 1.5), 0.6), Disk((5.5, 0.4), 0.5), Disk((7.5, 2.3), 0.6), Disk((5.5, 2.6), 0.4))
    )
    result = plan(problem, method)
    assert result.found
    assert leaves_bounds(problem, result.trajectory) == []
    assert check_trajectory(problem, result.trajectory, 1e-6) == []
    assert plan(problem, "exact").length <= result.length + 1e-9
    # Without the walls the way round the first obstacle is free on both sides; with them
    # the path is never shorter.
    unbounded = Problem(problem.start, problem.goal, problem.obstacles, problem.inflation)
    assert plan(unbounded, "exact").length <= result.length + 1e-9


@pytest.mark.parametrize("method", METHODS)
def test_a_disk_crossing_a_wall_seals_the_gap_to_it(method):
    # The disk across the corridor's lower wall and the one near its upper wall leave only
    # a gap above; with the walls away the short way would be below.
    obstacles = (Disk((5.0, -0.3), 1.2), Disk((5.0, 2.6), 0.5))
    sealed = corridor(obstacles)
    result = plan(sealed, method)
    assert result.found and leaves_bounds(sealed, result.trajectory) == []
    below = [s for s in result.trajectory.sample(0.05)[:, 1] if s < 0.2 - 1e-6]
    assert below == []
    blocked = corridor((Disk((5.0, -0.3), 1.2), Disk((5.0, 2.6), 1.4)))
    assert not plan(blocked, method).found


@pytest.mark.parametrize(
    ("kwargs", "field", "message"),
    [
        ({"bounds": (0, 0, 1, 1), "inflation": 0.5}, "bounds", "leave no room"),
        ({"bounds": (0, 0, math.nan, 1)}, "bounds", "must be finite"),
        ({"bounds": (0, 0, 1)}, "bounds", "expected"),
        ({"bounds": (0.0, -1.0, 10.0, 1.0), "start": (-0.5, 0.0)}, "start", "beyond the field"),
        (
            {"bounds": (-1.0, -1.0, 10.0, 1.0), "goal": (5.0, 0.95), "inflation": 0.1},
            "goal",
            "0.05 m beyond the field bounds",
        ),
    ],
)
def test_bad_bounds_and_endpoints_outside_them_are_refused_naming_the_field(kwargs, field, message):
    arguments = {"start": (0.5, 0.0), "goal": (5.0, 0.0), "obstacles": (), **kwargs}
    with pytest.raises(InvalidProblemError, match=message) as caught:
        Problem(**arguments)
    assert caught.value.field == field


def tangle(outer: float = 6.0) -> Problem:
    """Rings of touching disks out to `outer` m around the goal, with one gap each: a deep
    search."""
    disks = []
    for k, ring_radius in enumerate(np.arange(1.0, outer, 0.5)):
        count = int(2 * math.pi * ring_radius / 0.3)
        for i in range(count):
            angle = 2 * math.pi * i / count + k
            if i != 0:
                disks.append(
                    Disk((ring_radius * math.cos(angle), ring_radius * math.sin(angle)), 0.1)
                )
    return Problem((outer + 1.0, 0.0), (0.0, 0.0), tuple(disks), 0.05)


@pytest.mark.parametrize("method", METHODS)
def test_max_nodes_bounds_every_tree_and_the_plan_says_so(method):
    result = plan(tangle(), method, max_nodes=5)
    assert result.tree.nodes <= 5
    assert result.cut == "max_nodes 5 reached"
    document = result.to_json()
    assert document["cut"] == "max_nodes 5 reached" and "truncated" in document["tree"]


@pytest.mark.parametrize("method", METHODS)
def test_a_search_that_completes_is_not_cut(method):
    result = plan(Problem((0, 0), (4, 0), (Disk((2, 0), 0.5),), 0.1), method)
    assert result.found and result.cut is None and result.to_json()["cut"] is None


@pytest.mark.parametrize("method", METHODS)
def test_a_time_limit_is_a_hard_bound(method):
    limit = 0.05
    # More rings until the full search takes several times the limit on this machine, or
    # the test proves nothing (tangent-graph takes seconds on the first).
    for outer in (6.0, 9.0, 12.0, 15.0):
        world = tangle(outer)
        full = plan(world, method)
        if full.plan_time > 5 * limit:
            break
    full_time, full_length = full.plan_time, full.length
    # The full tree of tangent-graph holds millions of paths: collect it now, or the
    # collector's pause falls inside the timed plan, which cannot help that.
    del full
    gc.collect()
    result = plan(world, method, time_limit=limit)
    assert full_time > 2 * limit
    assert result.cut == f"time_limit {limit:g} s reached"
    assert result.plan_time <= 1.1 * limit
    if result.found:
        assert result.length >= full_length - 1e-9


def scattered(count: int) -> Problem:
    """`count` disks at random in a square, two thirds of them overlapping another once
    inflated: a field that takes long to build."""
    rng = np.random.default_rng(7)
    side = 0.5 * math.sqrt(count)
    disks = tuple(Disk((x, y), 0.1) for x, y in rng.uniform(0.0, side, (count, 2)).tolist())
    return Problem((-1.0, side / 2), (side + 1.0, side / 2), disks, 0.05)


@pytest.mark.parametrize("method", METHODS)
def test_a_time_limit_bounds_the_building_of_the_field_too(method):
    limit = 0.1
    # More disks until building the field alone takes longer than the limit; a plan
    # without the limit takes longer still, as it builds the field and then searches.
    for count in (10_000, 14_000, 20_000, 28_000, 40_000, 56_000, 80_000):
        world = scattered(count)
        started = time.perf_counter()
        ObstacleField(world)
        built = time.perf_counter() - started
        if built > limit:
            break
    gc.collect()
    result = plan(world, method, time_limit=limit)
    assert built > limit
    assert result.cut == f"time_limit {limit:g} s reached" and not result.found
    assert result.plan_time <= 1.1 * limit


@pytest.mark.parametrize("method", METHODS)
def test_a_limit_spent_before_the_search_begins_is_a_cut_plan_without_a_path(method):
    # The limit runs out before the first check, while the field is being built.
    result = plan(Problem((0, 0), (4, 0), (Disk((2, 0), 0.5),), 0.1), method, time_limit=1e-9)
    assert result.cut == "time_limit 1e-09 s reached" and not result.found
    assert result.tree.nodes == 1 and result.to_json()["cut"] == result.cut


def test_a_field_built_on_a_spent_budget_raises_the_cut():
    world = Problem((0, 0), (4, 0), (Disk((2, 0), 0.5), Disk((2.9, 0), 0.5)), 0.1)
    with pytest.raises(TimeLimitReached, match=r"^time_limit 1e-09 s reached$"):
        ObstacleField(world, Budget(1e-9, 10))


@pytest.mark.parametrize("value", [0, -1.0, math.nan, "1"])
def test_a_bad_time_limit_is_refused(value):
    with pytest.raises(PlannerError, match=r"^time_limit: (must|expected)"):
        plan(Problem((0, 0), (1, 0)), "exact", time_limit=value)


# ---- check_trajectory -------------------------------------------------------------------


def test_a_clean_path_has_no_problems():
    problem = Problem((-2, 0), (2, 0), (Disk((0, 0), 0.9),), 0.1)
    result = plan(problem, "exact")
    assert check_trajectory(problem, result.trajectory, 1e-9) == []


def test_each_kind_of_problem_is_reported_with_its_size():
    problem = Problem((0, 0), (4, 0), (Disk((2, 0), 0.5),), 0.1, bounds=(-1, -1, 5, 1))
    # Starts 0.1 m off, runs to 0.1 m from the disk's centre (0.5 m into its inflated
    # radius 0.6), turns up and leaves the bounds shrunk by 0.1 m by 0.2 m, ends 0.5 m
    # short of the goal.
    path = Trajectory(
        [Line((0, 0.1), (2, 0.1)), Line((2, 0.1), (2, 1.1)), Line((2, 1.1), (3.5, 0.0))]
    )
    turn = math.pi / 2 + math.atan2(1.1, 1.5)
    expected = [
        "starts at [0, 0.1], 0.1 m from the start [0, 0]",
        "ends 0.5 m from the goal, beyond the tolerance 0.05 m",
        "segment 0 (line) enters obstacles[0] by 0.5 m",
        "segment 1 (line) enters obstacles[0] by 0.5 m",
        "segment 1 (line) leaves the field bounds by 0.2 m",
        "segment 2 (line) leaves the field bounds by 0.2 m",
        f"corner of {math.pi / 2:.3g} rad between segments 0 and 1",
        f"corner of {turn:.3g} rad between segments 1 and 2",
    ]
    assert check_trajectory(problem, path, 0.05) == expected
    assert check_trajectory(problem, path, 0.6) == expected[:1] + expected[2:]


def test_corners_may_be_allowed_but_gaps_never():
    problem = Problem((0, 0), (2, 2))
    cornered = Trajectory([Line((0, 0), (2, 0)), Line((2, 0), (2, 2))])
    assert check_trajectory(problem, cornered, 1e-6) == [
        f"corner of {math.pi / 2:.3g} rad between segments 0 and 1"
    ]
    assert check_trajectory(problem, cornered, 1e-6, allow_corners=True) == []
    gapped = Trajectory([Line((0, 0), (2, 0)), Line((2, 0.01), (2, 2))])
    assert check_trajectory(problem, gapped, 1e-6, allow_corners=True) == [
        "gap of 0.01 m between segments 0 and 1"
    ]


def test_an_arc_is_checked_exactly_not_by_samples():
    # A half circle of radius 1 around (1, 0) from the start to the goal; a disk of
    # inflated radius 0.5 at (1, 1.4) is entered by exactly 0.1 m at the arc's top.
    problem = Problem((0, 0), (2, 0), (Disk((1, 1.4), 0.4),), 0.1, bounds=(-1, -1, 3, 1.05))
    arc = Trajectory([Arc((1, 0), 1.0, math.pi, -math.pi)])
    found = check_trajectory(problem, arc, 1e-6)
    assert found == [
        "segment 0 (arc) enters obstacles[0] by 0.1 m",
        "segment 0 (arc) leaves the field bounds by 0.05 m",
    ]
