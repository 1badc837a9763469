"""The warnings of the limits that cut a scenario's request, and the regulated speeds, pinned
by sentences and clearances worked out here."""

from __future__ import annotations

import dataclasses
import itertools
import math
from types import SimpleNamespace

import numpy as np
import pytest

from planner import Line, Trajectory
from sim.core.controller import LimitCut, Reference, StopAndTurnReference, reference_for
from sim.core.drive import DriveModel
from sim.core.limits import (
    REGULATE_MIN_SPEED,
    CrossTrack,
    drive_warnings,
    limit_warning,
    planned_reference,
    planned_warnings,
    regulated_speeds,
    scenario_reference,
)
from sim.core.robot import ROBOT_MODELS, load_robot_geometry
from sim.core.scenario import parse_scenario

JACKAL = load_robot_geometry(ROBOT_MODELS["jackal"])
TIPS_FIRST = DriveModel.of(JACKAL).tips_first


def _speed_sentence(limit, cause, cut, line=""):
    return (
        f"{limit}: {cause} holds the robot to {cut.allowed:.3g} m/s{line}, "
        f"{cut.requested - cut.allowed:.2g} m/s below robot.speed {cut.requested:g} m/s, "
        f"at s = {cut.arc_length:.2f} m ({cut.position[0]:.2f}, {cut.position[1]:.2f}); "
        f"it sets the speed over {cut.length:.2f} m of the path"
    )


def test_a_speed_limit_names_itself_and_the_speed_it_allows():
    cut = LimitCut("yaw", 1.5, (0.25, -3.125), 0.875, 1.25, 0.375)
    cause = "the yaw acceleration the motors and the grip give at a curvature step"
    assert limit_warning(cut) == _speed_sentence("yaw", cause, cut)
    assert limit_warning(cut=cut) == limit_warning(cut)
    assert "0.875 m/s, 0.38 m/s below robot.speed 1.25 m/s" in limit_warning(cut)
    assert "at s = 1.50 m (0.25, -3.12)" in limit_warning(cut)


@pytest.mark.parametrize(
    ("cruise", "shown"),
    [
        (None, False),
        (2.5, False),
        (2.0 + 1e-12, False),
        (2.0, False),
        (2.0 - 1e-12, True),
        (1.75, True),
    ],
)
def test_the_cruise_speed_on_a_line_is_named_only_below_the_request(cruise, shown):
    cut = LimitCut("rim", 3.2, (1.0, 2.5), 1.36, 2.0, 0.4)
    text = limit_warning(cut, cruise_speed=cruise)
    line = f" (on a line, {cruise:.3g} m/s)" if shown else ""
    assert text == _speed_sentence("rim", "the wheels' top speed", cut, line)


def test_the_lateral_limit_is_the_tipping_one_when_the_robot_tips_first():
    cut = LimitCut("lateral", 0.5, (0.0, 0.0), 0.75, 1.0, 0.25)
    grip = "the lateral acceleration the driven wheels' grip holds"
    tip = "the lateral acceleration that keeps the inner wheel on the ground"
    assert limit_warning(cut) == _speed_sentence("lateral", grip, cut)
    assert limit_warning(cut, tips_first=True) == _speed_sentence("lateral", tip, cut)
    rim = LimitCut("rim", 0.5, (0.0, 0.0), 0.75, 1.0, 0.25)
    assert limit_warning(rim, tips_first=True) == limit_warning(rim)
    # A limit named at run time is the limit it names.
    named = LimitCut("".join(["lat", "eral"]), 0.5, (0.0, 0.0), 0.75, 1.0, 0.25)
    assert limit_warning(named, tips_first=True) == _speed_sentence("lateral", tip, cut)


@pytest.mark.parametrize(("limit", "braking"), [("torque", False), ("traction", True)])
def test_an_acceleration_limit_names_the_acceleration_and_which_way(limit, braking):
    cut = LimitCut(limit, 2.0, (1.0, -1.0), 0.625, 1.5, 0.125, braking)
    cause = {"torque": "the motors' torque-speed lines", "traction": "the driven wheels' grip"}
    doing = "braking" if braking else "speeding up"
    expected = (
        f"{limit}: {cause[limit]} give at most 0.625 m/s² {doing}, 0.88 m/s² below "
        "robot.accel 1.5 m/s², at s = 2.00 m (1.00, -1.00); they set the speed over 0.12 m "
        "of the path"
    )
    assert limit_warning(cut, cruise_speed=0.5) == expected


class _Profile(SimpleNamespace):
    pass


def _reference(cuts, cruise=2.0, duration=1.0):
    return SimpleNamespace(
        profile=_Profile(cuts=tuple(cuts), cruise_speed=cruise), duration=duration
    )


SCENARIO = SimpleNamespace(planner=SimpleNamespace(clearance=0.05))


def test_the_worst_cut_of_each_limit_is_named_with_the_length_of_them_all():
    cuts = [
        LimitCut("rim", 1.0, (1.0, 0.0), 1.5, 2.0, 0.25),
        LimitCut("rim", 2.0, (2.0, 0.0), 1.25, 2.0, 0.5),
        LimitCut("rim", 3.0, (3.0, 0.0), 1.375, 2.0, 0.125),
        LimitCut("rim", 4.0, (4.0, 0.0), 1.25, 2.0, 0.0625),  # as low: the first stays
        LimitCut("regulate", 5.0, (5.0, 0.0), 0.25, 2.0, 1.0),
    ]
    (warning,) = drive_warnings(SCENARIO, JACKAL, _reference(cuts, cruise=1.5), 10.0)
    worst = LimitCut("rim", 2.0, (2.0, 0.0), 1.25, 2.0, 0.9375)
    line = " (on a line, 1.5 m/s)"
    assert warning == _speed_sentence("rim", "the wheels' top speed", worst, line)


def test_the_first_cut_of_a_limit_keeps_its_length_when_a_worse_one_follows():
    cuts = [
        LimitCut("yaw", 1.0, (1.0, 0.0), 1.5, 2.0, 0.25),
        LimitCut("yaw", 2.0, (2.0, 0.0), 1.75, 2.0, 0.5),
    ]
    (warning,) = drive_warnings(SCENARIO, JACKAL, _reference(cuts), 10.0)
    assert warning.endswith("at s = 1.00 m (1.00, 0.00); it sets the speed over 0.75 m of the path")


def test_a_skid_steer_robot_s_drift_is_named_with_what_it_is():
    cut = LimitCut("drift", 2.5, (1.0, 3.0), 0.73, 2.0, 0.3)
    (warning,) = drive_warnings(SCENARIO, JACKAL, _reference([cut]), 10.0)
    cause = (
        "the drift of a skid-steer body out of its turn, which its heading must lead the path by,"
    )
    assert warning == _speed_sentence("drift", cause, cut)


def test_a_cut_of_no_limit_of_the_robot_is_passed_over_wherever_it_comes():
    regulate = LimitCut("regulate", 0.5, (0.5, 0.0), 0.25, 2.0, 1.0)
    rim = LimitCut("rim", 1.0, (1.0, 0.0), 1.5, 2.0, 0.25)
    for cuts in ([regulate, rim], [rim, regulate], [regulate, regulate, rim]):
        (warning,) = drive_warnings(SCENARIO, JACKAL, _reference(cuts), 10.0)
        assert warning == _speed_sentence("rim", "the wheels' top speed", rim)


def test_the_warnings_come_in_the_order_of_the_limits_not_of_the_path():
    order = ("rim", "scrub", "lateral", "yaw", "drift", "torque", "traction")
    cuts = [LimitCut(name, 1.0, (0.0, 0.0), 0.5, 1.0, 0.25) for name in reversed(order)]
    warnings = drive_warnings(SCENARIO, JACKAL, _reference(cuts), 10.0)
    assert [w.split(":")[0] for w in warnings] == list(order)
    lateral = [w for w in warnings if w.startswith("lateral")]
    tip = "keeps the inner wheel on the ground" in lateral[0]
    assert tip == TIPS_FIRST


@pytest.mark.parametrize(("duration", "warned"), [(10.0, False), (10.0 + 1e-9, True), (12.5, True)])
def test_an_ideal_time_beyond_max_time_is_warned_of(duration, warned):
    warnings = drive_warnings(SCENARIO, JACKAL, _reference([], duration=duration), 10.0)
    expected = (
        f"the ideal time {duration:.3f} s is beyond sim.max_time 10 s; the run times out "
        "before the reference reaches the goal"
    )
    assert warnings == ((expected,) if warned else ())


@pytest.mark.parametrize(
    ("error", "warned"),
    [(0.0, False), (0.05 - 1e-12, False), (0.05, False), (0.05 + 1e-12, True), (0.0725, True),
     (1.2006, True)],
)  # fmt: skip
def test_a_cross_track_error_beyond_the_clearance_is_warned_of(error, warned):
    track = CrossTrack(error, 3.14159, (1.005, -2.0))
    warnings = drive_warnings(SCENARIO, JACKAL, _reference([]), 10.0, cross_track=track)
    expected = (
        f"cross-track: the robot left its path by {round(1000 * error)} mm at t = 3.14 s "
        "(1.00, -2.00), beyond planner.clearance 50 mm: it came closer to the obstacles than "
        "planned"
    )
    assert warnings == ((expected,) if warned else ())
    assert drive_warnings(SCENARIO, JACKAL, _reference([]), 10.0) == ()
    with pytest.raises(dataclasses.FrozenInstanceError):
        track.error = 0.0
    with pytest.raises(TypeError):
        drive_warnings(SCENARIO, JACKAL, _reference([]), 10.0, track)


def _corners(n: int, side: float = 1.0) -> Trajectory:
    """A staircase of `n` right-angle corners, each line `side` [m]."""
    points = [(0.0, 0.0)]
    for k in range(n + 1):
        x, y = points[-1]
        points.append((x + side, y) if k % 2 == 0 else (x, y + side))
    return Trajectory([Line(a, b) for a, b in itertools.pairwise(points)])


@pytest.mark.parametrize(("corners", "word"), [(1, "1 corner"), (2, "2 corners")])
def test_a_stop_and_turn_path_counts_its_corners_and_sums_its_pieces_cuts(corners, word):
    reference = reference_for(_corners(corners, 6.0), JACKAL, 5.0, 2.0, 0.01, stop_and_turn=True)
    assert isinstance(reference, StopAndTurnReference)
    assert len(reference.pieces) == corners + 1
    warnings = drive_warnings(SCENARIO, JACKAL, reference, 1e6)
    assert warnings[-1] == f"the path has {word}: the robot stops and turns in place at each"
    rims = [c for piece in reference.pieces for c in piece.profile.cuts if c.limit == "rim"]
    assert len(rims) == corners + 1
    total = sum(c.length for c in rims)
    (rim,) = [w for w in warnings if w.startswith("rim:")]
    assert rim.endswith(f"it sets the speed over {total:.2f} m of the path")
    assert total > 1.5 * max(c.length for c in rims)


def _scenario(
    regulate=0.0, speed=2.0, obstacles=((3.0, 0.9, 0.3),), bounds=None, max_time=30.0, **robot
):
    data = {
        "name": "regulated",
        "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": speed, "accel": 1.0,
                  "model": "jackal", "regulate": regulate, **robot},
        "goal": {"position": [6.0, 0.0], "tolerance": 0.05},
        "planner": {"clearance": 0.05, "resolution": 0.01},
        "obstacles": [{"center": [x, y], "radius": r} for x, y, r in obstacles],
        "sim": {"max_time": max_time},
    }  # fmt: skip
    if bounds is not None:
        data["field"] = {"bounds": list(bounds)}
    return parse_scenario(data, "regulated.toml")


def _clearance(points, obstacles, bounds):
    """The footprint's clearance to the nearest cylinder or wall, worked out by hand."""
    nearest = np.full(len(points), np.inf)
    for x, y, r in obstacles:
        nearest = np.minimum(nearest, np.hypot(points[:, 0] - x, points[:, 1] - y) - r)
    if bounds is not None:
        xmin, ymin, xmax, ymax = bounds
        walls = np.minimum.reduce(
            [points[:, 0] - xmin, xmax - points[:, 0], points[:, 1] - ymin, ymax - points[:, 1]]
        )
        nearest = np.minimum(nearest, walls)
    return nearest - JACKAL.footprint_radius


def test_regulated_speeds_scale_with_the_clearance_to_cylinders_and_walls():
    obstacles = ((3.0, 0.9, 0.3),)
    bounds = (-1.0, -1.5, 7.0, 1.5)
    scenario = _scenario(0.6, obstacles=obstacles, bounds=bounds)
    grid = np.meshgrid(np.linspace(-0.9, 6.9, 40), np.linspace(-1.4, 1.4, 15))
    points = np.column_stack([grid[0].ravel(), grid[1].ravel()])
    expected = np.maximum(
        2.0 * np.clip(_clearance(points, obstacles, bounds) / 0.6, 0.0, 1.0), REGULATE_MIN_SPEED
    )
    np.testing.assert_allclose(regulated_speeds(scenario, JACKAL, points), expected, rtol=1e-12)
    assert (expected == REGULATE_MIN_SPEED).any() and (expected == 2.0).any()
    assert ((expected > REGULATE_MIN_SPEED) & (expected < 2.0)).any()
    # Mirrored across the x axis: the same speeds at the mirrored points.
    mirrored = _scenario(0.6, obstacles=((3.0, -0.9, 0.3),), bounds=bounds)
    flipped = points * (1.0, -1.0)
    np.testing.assert_allclose(
        regulated_speeds(mirrored, JACKAL, flipped), expected, rtol=1e-12, atol=1e-15
    )


def test_regulated_speeds_at_the_edge_of_the_regulated_clearance():
    scenario = _scenario(0.5, obstacles=((3.0, 3.0, 0.5),))
    reach = 0.5 + JACKAL.footprint_radius
    # A clearance of just below, at and just beyond 0.5 m; and half of it.
    points = np.array([[reach + 0.5 - 1e-6, 0.0], [0.0, reach + 0.5], [reach + 0.5 + 1e-6, 0.0],
                       [0.0, -(reach + 0.25)]]) + 3.0  # fmt: skip
    speeds = regulated_speeds(scenario, JACKAL, points)
    np.testing.assert_allclose(speeds, [2.0 * (1 - 2e-6), 2.0, 2.0, 1.0], rtol=1e-9)
    assert speeds[0] < 2.0
    # One point given flat is one point.
    assert regulated_speeds(scenario, JACKAL, [3.0, 3.0 + reach + 0.25]).tolist() == pytest.approx(
        [1.0]
    )


def test_a_cruise_slower_than_the_regulated_floor_is_the_floor():
    scenario = _scenario(0.5, speed=0.125, obstacles=((3.0, 3.0, 0.5),))
    points = np.array([[3.5 + JACKAL.footprint_radius, 3.0], [3.0, 0.0]])
    assert regulated_speeds(scenario, JACKAL, points).tolist() == [0.125, 0.125]
    scenario = _scenario(0.5, speed=0.375, obstacles=((3.0, 3.0, 0.5),))
    assert regulated_speeds(scenario, JACKAL, points).tolist() == [REGULATE_MIN_SPEED, 0.375]


def test_without_regulation_the_cruise_speed_holds_even_inside_the_footprint():
    scenario = _scenario(0.0, obstacles=((3.0, 3.0, 0.5),))
    points = np.array([[3.5, 3.0], [3.6, 3.0], [3.0, 0.0]])
    assert regulated_speeds(scenario, JACKAL, points).tolist() == [2.0, 2.0, 2.0]


def test_the_scenario_reference_drives_the_scenario_s_speed_accel_and_heading():
    scenario = _scenario(0.0, speed=0.5, obstacles=(), heading=math.pi / 2)
    line = Trajectory([Line((0.0, 0.0), (3.0, 0.0))])
    reference = scenario_reference(scenario, line, JACKAL)
    assert isinstance(reference, Reference)
    # Turn a quarter in place first, then the trapezoid of 3 m at 0.5 m/s and 1 m/s².
    assert reference.profile.turn is not None
    straight = 3.0 / 0.5 + 0.5 / 1.0
    assert reference.duration - reference.profile.turn.duration == pytest.approx(straight, 1e-3)
    assert reference.path.step_lengths.max() <= 0.01 + 1e-12
    assert "regulate" not in {c.limit for c in reference.profile.cuts}
    regulated = scenario_reference(_scenario(0.6, speed=0.5, heading=0.0), line, JACKAL)
    assert "regulate" in {c.limit for c in regulated.profile.cuts}
    split = scenario_reference(scenario, _corners(1), JACKAL, stop_and_turn=True)
    assert isinstance(split, StopAndTurnReference)
    # Corners are driven through unless asked for, and only by name.
    assert isinstance(scenario_reference(scenario, _corners(1), JACKAL), Reference)
    with pytest.raises(TypeError):
        scenario_reference(scenario, _corners(1), JACKAL, True)


def test_the_planned_reference_stops_and_turns_only_at_corners_by_default():
    scenario = _scenario(0.0, speed=0.5, obstacles=())
    none = SimpleNamespace(trajectory=None)
    assert planned_reference(scenario, none) is None
    assert planned_warnings(scenario, none) == ()
    corner = SimpleNamespace(trajectory=_corners(1))
    geometry, reference = planned_reference(scenario, corner)
    assert geometry == scenario.robot.geometry
    assert isinstance(reference, StopAndTurnReference)
    assert isinstance(planned_reference(scenario, corner, False)[1], Reference)
    line = SimpleNamespace(trajectory=Trajectory([Line((0.0, 0.0), (6.0, 0.0))]))
    assert isinstance(planned_reference(scenario, line)[1], Reference)
    assert isinstance(planned_reference(scenario, line, True)[1], Reference)
    assert planned_warnings(scenario, corner) == (
        "the path has 1 corner: the robot stops and turns in place at each",
    )
    # The 6 m line at 0.5 m/s takes 12.5 s: beyond a max_time of 12 s, not of 13 s.
    for max_time, warned in ((12.0, True), (13.0, False)):
        warnings = planned_warnings(_scenario(0.0, 0.5, (), max_time=max_time), line)
        assert len(warnings) == warned
