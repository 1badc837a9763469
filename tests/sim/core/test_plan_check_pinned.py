"""The check a plan passes before it is driven: its corners, the margins it keeps and the
refusals it gives, at the edges of the inflation and the goal tolerance."""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace

import pytest

from planner import Line, Trajectory
from planner.registry import Corners
from sim.core.plan_check import CORNER_DRIVING, CornerDriving, checked_corners, declared_corners
from sim.core.scenario import parse_scenario
from sim.errors import PlanRefusedError


def _scenario(obstacles=(), tolerance=0.05, clearance=0.05):
    data = {
        "name": "checked",
        "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": 0.5, "model": "jackal"},
        "goal": {"position": [6.0, 0.0], "tolerance": tolerance},
        "planner": {"clearance": clearance},
        "obstacles": [{"center": [x, y], "radius": r} for x, y, r in obstacles],
        "sim": {"max_time": 30.0},
    }
    return parse_scenario(data, "checked.toml")


def _plan(*points, method="exact", **options):
    lines = [Line(a, b) for a, b in itertools.pairwise(points)]
    return SimpleNamespace(method=method, trajectory=Trajectory(lines), options=options)


STRAIGHT = ((0.0, 0.0), (6.0, 0.0))
CORNER = ((0.0, 0.0), (3.0, 0.0), (3.0, 2.0), (6.0, 0.0))


def test_the_corner_driving_values_are_the_three_ways():
    assert CORNER_DRIVING == ("none", "stop-and-turn", "filleted")


def test_a_method_declares_its_corners_and_an_unknown_one_none():
    assert declared_corners("exact") is Corners.NONE
    assert declared_corners("shortest-distance") == "none"
    assert declared_corners("ompl:RRTstar") is Corners.STOP_AND_TURN
    assert declared_corners("by hand") is Corners.NONE


def test_a_g1_plan_is_driven_as_it_is_or_as_filleted():
    scenario = _scenario()
    assert checked_corners(scenario, _plan(*STRAIGHT)) is CornerDriving.NONE
    assert checked_corners(scenario, _plan(*STRAIGHT, fillet=False)) is CornerDriving.NONE
    assert checked_corners(scenario, _plan(*STRAIGHT, fillet=True)) is CornerDriving.FILLETED


def test_corners_are_driven_stop_and_turn_when_declared_or_unchecked():
    scenario = _scenario()
    rrt = _plan(*CORNER, method="ompl:RRTstar")
    assert checked_corners(scenario, rrt) is CornerDriving.STOP_AND_TURN
    assert checked_corners(scenario, _plan(*CORNER), "stop-and-turn") is CornerDriving.STOP_AND_TURN
    unchecked = checked_corners(scenario, _plan(*CORNER), check=False)
    assert unchecked is CornerDriving.STOP_AND_TURN


def test_an_undeclared_corner_is_refused_with_its_angle_and_the_hint():
    scenario = _scenario()
    turn = math.pi / 2  # the first corner; the second turns by pi - atan2(2, 3)
    with pytest.raises(PlanRefusedError) as refused:
        checked_corners(scenario, _plan(*CORNER))
    assert str(refused.value) == (
        f"checked.toml: plan of method 'exact' refused: corner of {turn:.3g} rad between "
        "segments 0 and 1 (and 1 more) (declare corners='stop-and-turn' to drive it as stop, "
        "turn in place, go)"
    )
    with pytest.raises(PlanRefusedError) as refused:
        checked_corners(scenario, _plan(*CORNER, method="ompl:RRTstar"), "none")
    assert "corner of 1.57 rad" in str(refused.value)


def test_an_unknown_corner_mode_is_refused():
    with pytest.raises(PlanRefusedError) as refused:
        checked_corners(_scenario(), _plan(*STRAIGHT), "zigzag")
    assert str(refused.value) == "corners: must be one of none, stop-and-turn, got 'zigzag'"


@pytest.mark.parametrize(("miss", "refused"), [(0.05 - 1e-6, False), (0.05 + 1e-6, True)])
def test_the_goal_tolerance_is_the_scenario_s(miss, refused):
    plan = _plan((0.0, 0.0), (6.0 - miss, 0.0))
    if not refused:
        assert checked_corners(_scenario(), plan) is CornerDriving.NONE
        return
    with pytest.raises(PlanRefusedError) as error:
        checked_corners(_scenario(), plan)
    # One problem, not a corner: no count of more and no hint.
    assert str(error.value) == (
        f"checked.toml: plan of method 'exact' refused: ends {miss:.3g} m from the goal, "
        "beyond the tolerance 0.05 m"
    )


@pytest.mark.parametrize(("margin", "refused"), [(1e-4, False), (-1e-4, True)])
def test_the_obstacles_are_inflated_by_the_footprint_and_the_clearance(margin, refused):
    footprint = _scenario().robot.footprint_radius
    inflated = 0.25 + footprint + 0.125
    obstacles = ((3.0, inflated + margin, 0.25),)
    scenario = _scenario(obstacles, clearance=0.125)
    # The same scenario mirrored across the path gives the same verdict.
    mirrored = _scenario(((3.0, -inflated - margin, 0.25),), clearance=0.125)
    for case in (scenario, mirrored):
        if not refused:
            assert checked_corners(case, _plan(*STRAIGHT)) is CornerDriving.NONE
            continue
        with pytest.raises(PlanRefusedError, match=r"enters obstacles\[0\] by 0\.0001 m$"):
            checked_corners(case, _plan(*STRAIGHT))
        # Unchecked, the same plan is driven.
        assert checked_corners(case, _plan(*STRAIGHT), check=False) is CornerDriving.NONE


def test_the_hint_follows_the_first_problem_only():
    scenario = _scenario()
    # A corner, then beyond the goal: the first problem is the miss, no hint.
    with pytest.raises(PlanRefusedError) as refused:
        checked_corners(scenario, _plan((0.0, 0.0), (3.0, 0.0), (3.0, 2.0)))
    assert str(refused.value).endswith(" (and 1 more)")
    assert str(refused.value).startswith(
        "checked.toml: plan of method 'exact' refused: ends 3.61 m from the goal"
    )
    # A corner, then a gap: the first problem is the corner, hinted at.
    lines = [Line((0.0, 0.0), (3.0, 0.0)), Line((3.0, 0.0), (3.0, 1.0)),
             Line((3.0, 1.5), (6.0, 0.0))]  # fmt: skip
    plan = SimpleNamespace(method="exact", trajectory=Trajectory(lines), options={})
    with pytest.raises(PlanRefusedError) as refused:
        checked_corners(scenario, plan)
    message = str(refused.value)
    assert "refused: corner of 1.57 rad between segments 0 and 1 (and 2 more) (declare" in message


def test_the_scenario_plan_and_corners_may_be_named_and_check_must_be():
    scenario = _scenario()
    named = checked_corners(scenario=scenario, plan=_plan(*CORNER), corners="stop-and-turn")
    assert named is CornerDriving.STOP_AND_TURN
    with pytest.raises(TypeError):
        checked_corners(scenario, _plan(*CORNER), None, False)
