"""OMPL's planners as ``ompl:NAME`` methods: clear paths no shorter than `exact`'s, seeds,
no path, the validity checker against brute force, and the message without OMPL."""

from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import planner
from planner import Disk, Problem, check_trajectory
from planner.geometry import segment_distances
from planner.ompl_methods import DiskChecker, bounds_of

needs_ompl = pytest.mark.skipif(
    importlib.util.find_spec("ompl") is None,
    reason="the ompl package is not installed: pip install '.[ompl]'",
)

OMPL_METHODS = [m for m in planner.methods() if m.startswith("ompl:")]

#: A corridor of three disks, one in the way.
PROBLEM = Problem(
    (0.0, 0.0),
    (5.0, 0.5),
    (Disk((1.5, 0.0), 0.5), Disk((3.0, 1.2), 0.6), Disk((3.4, -0.6), 0.4)),
    inflation=0.15,
)


def test_all_five_planners_are_registered():
    assert OMPL_METHODS == [
        "ompl:RRTstar", "ompl:InformedRRTstar", "ompl:BITstar", "ompl:PRMstar", "ompl:RRTConnect"
    ]  # fmt: skip
    for method in OMPL_METHODS:
        assert planner.method_options(method) == {
            "time_limit": 1.0, "seed": 1, "simplify": False, "fillet": False
        }  # fmt: skip


@needs_ompl
@pytest.mark.parametrize("method", OMPL_METHODS)
def test_each_planner_finds_a_clear_path_no_shorter_than_exact(method):
    best = planner.plan(PROBLEM, "exact").length
    result = planner.plan(PROBLEM, method, time_limit=0.1, seed=3)
    assert result.found, method
    assert check_trajectory(PROBLEM, result.trajectory, 1e-9, allow_corners=True) == []
    assert result.length >= best - 1e-9
    assert result.options == {"time_limit": 0.1, "seed": 3, "simplify": False, "fillet": False}
    rounded = planner.plan(PROBLEM, method, time_limit=0.1, seed=3, fillet=True)
    assert rounded.trajectory.is_g1()
    assert check_trajectory(PROBLEM, rounded.trajectory, 1e-9) == []


@needs_ompl
def test_one_seed_gives_one_path_and_another_seed_another():
    first = planner.plan(PROBLEM, "ompl:RRTConnect", seed=5)
    again = planner.plan(PROBLEM, "ompl:RRTConnect", seed=5)
    other = planner.plan(PROBLEM, "ompl:RRTConnect", seed=6)
    assert first.trajectory == again.trajectory
    assert first.trajectory != other.trajectory


@needs_ompl
def test_a_walled_in_goal_is_no_path():
    ring = tuple(
        Disk((3.0 + 0.8 * math.cos(a), 0.8 * math.sin(a)), 0.25)
        for a in np.linspace(0, 2 * math.pi, 16, endpoint=False)
    )
    walled = Problem((0.0, 0.0), (3.0, 0.0), ring, inflation=0.05)
    result = planner.plan(walled, "ompl:RRTConnect", time_limit=0.05)
    assert result.status is planner.PlanStatus.NO_PATH


def test_without_ompl_the_error_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "ompl", None)  # an import of ompl now fails
    with pytest.raises(planner.PluginError, match=r"pip install 'diffbot-testbed\[ompl\]'"):
        planner.plan(PROBLEM, "ompl:BITstar", time_limit=0.01)


def test_the_sampled_square_holds_the_start_goal_and_disks():
    xmin, ymin, xmax, ymax = bounds_of(PROBLEM)
    for disk in PROBLEM.inflated_obstacles:
        assert xmin < disk.center[0] - disk.radius and disk.center[0] + disk.radius < xmax
        assert ymin < disk.center[1] - disk.radius and disk.center[1] + disk.radius < ymax
    assert xmin < 0.0 and xmax > 5.0


coordinate = st.floats(-3, 3)
points = st.tuples(coordinate, coordinate)


@settings(max_examples=80, deadline=None)
@given(
    disks=st.lists(st.builds(Disk, points, st.floats(0.01, 1.0)), min_size=1, max_size=30),
    p=points,
    q=points,
)
def test_the_indexed_checker_agrees_with_measuring_every_disk(disks, p, q):
    checker = DiskChecker(disks)
    centers = np.array([d.center for d in disks])
    radii = np.array([d.radius for d in disks])
    distances = segment_distances(p, q, centers)
    if np.all(np.abs(distances - radii) > 1e-6):  # not within round-off of touching
        assert checker.motion_is_free(p, q) == bool((distances >= radii).all())
    to_p = np.hypot(*(centers - p).T)
    if np.all(np.abs(to_p - radii) > 1e-6):
        assert checker.point_is_free(*p) == bool((to_p >= radii).all())
