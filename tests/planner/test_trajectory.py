"""Trajectory values: lengths, poses, G1 check, JSON round trip and the DDA."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import Arc, InvalidTrajectoryError, Line, Trajectory
from planner.dda import DEFAULT_RESOLUTION, dda, dda_arc, dda_line

QUARTER = Trajectory([Line((0, 0), (1, 0)), Arc((1, 1), 1.0, -math.pi / 2, math.pi / 2)])


def test_length_and_poses_of_a_line_then_a_quarter_turn():
    assert QUARTER.length == pytest.approx(1 + math.pi / 2)
    assert QUARTER.pose_at(0.5) == pytest.approx((0.5, 0.0, 0.0))
    assert QUARTER.pose_at(QUARTER.length) == pytest.approx((2.0, 1.0, math.pi / 2))
    assert QUARTER.curvatures([0.5, 1.5]).tolist() == [0.0, 1.0]


def test_g1_check_catches_a_corner_and_a_gap():
    assert QUARTER.is_g1()
    assert not Trajectory([Line((0, 0), (1, 0)), Line((1, 0), (1, 1))]).is_g1()
    assert not Trajectory([Line((0, 0), (1, 0)), Line((1.1, 0), (2, 0))]).is_g1()


def test_json_round_trip_is_exact():
    text = json.dumps(QUARTER.to_json())
    assert Trajectory.from_json(json.loads(text)) == QUARTER


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"type": "spline"}, "segment.type: must be 'line' or 'arc'"),
        (
            {"type": "arc", "center": [0, 0], "radius": -1, "start_angle": 0, "sweep": 1},
            "radius: must be > 0",
        ),
        ({"type": "line", "start": [0, "x"], "end": [1, 1]}, "start: expected a number, got 'x'"),
        ({"type": "line", "start": [0, math.nan], "end": [1, 1]}, "start: must be finite"),
        ({"type": "arc", "center": [0, 0], "radius": 1}, "arc is missing 'start_angle'"),
    ],
)
def test_bad_segments_are_refused_naming_the_field(data, message):
    with pytest.raises(InvalidTrajectoryError, match=message.replace("(", r"\(")):
        Trajectory.from_json([data])


def test_sample_includes_both_ends_at_the_requested_spacing():
    poses = QUARTER.sample(0.01)
    assert poses[0] == pytest.approx([0, 0, 0])
    assert poses[-1] == pytest.approx([2, 1, math.pi / 2])
    steps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    assert steps.max() <= 0.01 + 1e-12


def test_dda_line_follows_the_papers_increments():
    points = dda_line(Line((0, 0), (0.05, -0.02)), resolution=0.01)
    assert len(points) == 6  # steps = max(|dx|, |dy|) / resolution = 5
    assert np.diff(points, axis=0) == pytest.approx(np.tile([0.01, -0.004], (5, 1)))


@settings(deadline=None)  # a 30 m arc at 5 mm is 6000 steps of a Python loop
@given(st.floats(0.01, 5.0), st.floats(-2 * math.pi, 2 * math.pi).filter(lambda s: abs(s) > 0.01))
def test_dda_arc_steps_are_one_resolution_long_and_stay_within_half_a_step(radius, sweep):
    resolution = 0.005
    arc = Arc((0.3, -0.2), radius, 0.4, sweep)
    points = dda_arc(arc, resolution)
    # The fewest steps of at most one resolution along the arc's length r·|sweep|: the
    # count comes from the length, never from the angle or from the output itself.
    length = radius * abs(sweep)
    steps = len(points) - 1
    assert (steps - 1) * resolution < length <= steps * resolution + 1e-9
    dtheta = abs(sweep) / steps
    # Eqs. (8)-(9) conserve x² + y² - dθ·x·y about the centre: an ellipse whose radius
    # stays within r·(sqrt((1 + dθ/2) / (1 - dθ/2)) - 1) of the circle's, about step/2.
    bound = radius * (math.sqrt((1 + dtheta / 2) / (1 - dtheta / 2)) - 1)
    radial_error = np.abs(np.hypot(*(points - (0.3, -0.2)).T) - radius)
    assert radial_error.max() <= bound + 1e-12
    assert bound <= 0.5 * resolution * (1 + dtheta)  # "half a step", for dθ = resolution/r
    # Each step turns by dθ on that ellipse, so it is r·dθ long to within the same relative
    # error; the last one, snapped to the true end, may be up to half a step longer.
    step_lengths = np.hypot(*np.diff(points, axis=0).T)
    relative = bound / radius + dtheta
    assert step_lengths[:-1] == pytest.approx(radius * dtheta, rel=relative)
    assert step_lengths[-1] <= 1.5 * radius * dtheta * (1 + relative)
    assert points[-1] == pytest.approx(arc.end, abs=1e-12)
    assert points[0] == pytest.approx(arc.start, abs=1e-12)


@pytest.mark.parametrize(
    ("segment", "steps"),
    [
        # Lengths that are exact multiples of the 0.125 m step in binary: no extra step.
        (Line((0, 0), (0.5, 0)), 4),
        (Line((0, 0), (-0.375, 0.5)), 4),  # the larger of |dx|, |dy| sets the count (eq. 3)
        (Arc((0, 0), 0.5, 0.0, 1.0), 4),
        (Arc((0, 0), 0.5, 0.0, -1.0), 4),
        # A segment shorter than a step, or of no length, still has one step.
        (Arc((0, 0), 1.0, 0.3, 1e-4), 1),
        (Arc((0, 0), 1.0, 0.3, 0.0), 1),
        (Line((0.2, 0.1), (0.2, 0.1)), 1),
    ],
)
def test_dda_step_counts_on_exact_multiples_and_degenerate_segments(segment, steps):
    points = dda_line(segment, 0.125) if isinstance(segment, Line) else dda_arc(segment, 0.125)
    assert len(points) == steps + 1
    assert points[0] == pytest.approx(segment.start, abs=1e-15)
    assert points[-1] == pytest.approx(segment.end, abs=1e-15)


@pytest.mark.parametrize("resolution", [0.0, -0.005, math.nan, math.inf])
@pytest.mark.parametrize("discretise", [dda_line, dda_arc, dda])
def test_dda_refuses_a_resolution_that_is_not_a_positive_number(discretise, resolution):
    segment = {dda_line: QUARTER.segments[0], dda_arc: QUARTER.segments[1], dda: QUARTER}
    with pytest.raises(InvalidTrajectoryError, match="resolution") as caught:
        discretise(segment[discretise], resolution)
    assert caught.value.field == "resolution"


def test_dda_path_counts_steps_per_segment_with_their_lengths_and_headings():
    path = dda(QUARTER, resolution=0.005)
    # 1 m of line in 5 mm steps, then ceil((π/2) / 0.005) = 315 steps of the unit arc.
    assert np.bincount(path.segment_index).tolist() == [200, 315]
    line, arc = path.segment_index == 0, path.segment_index == 1
    assert path.step_lengths[line] == pytest.approx(np.full(200, 0.005), abs=1e-15)
    assert path.headings[line] == pytest.approx(np.zeros(200), abs=1e-15)
    # Along the arc the heading turns by dθ = (π/2) / 315 a step; the points lie on an
    # ellipse whose axes differ by about dθ (see dda_arc), so a turn varies by up to dθ/2.
    dtheta = math.pi / 2 / 315
    turns = np.diff(path.headings[arc])
    assert turns[:-1] == pytest.approx(np.full(313, dtheta), rel=dtheta / 2 + 1e-6)
    assert path.arc_length == pytest.approx(np.concatenate([[0], np.cumsum(path.step_lengths)]))
    assert path.arc_length[200] == pytest.approx(1.0, abs=1e-12)


def test_the_default_resolution_is_the_documented_5_mm():
    assert DEFAULT_RESOLUTION == 0.005
    assert len(dda_line(Line((0, 0), (1, 0)))) == 201  # 1 m in 200 steps of 5 mm
    assert len(dda(QUARTER).points) == 1 + 200 + 315  # and ceil((π/2) / 0.005) on the arc


def test_a_dda_path_is_a_value_with_slots():
    path = dda(QUARTER)
    assert not hasattr(path, "__dict__")  # frozen, and no per-instance dictionary
    with pytest.raises(AttributeError):
        path.points = path.points


def test_dda_of_a_trajectory_is_continuous_and_keeps_the_length():
    path = dda(QUARTER, resolution=0.005)
    assert path.points[0] == pytest.approx([0, 0])
    assert path.points[-1] == pytest.approx([2, 1])
    assert path.arc_length[-1] == pytest.approx(QUARTER.length, rel=1e-3)
    assert set(path.segment_index.tolist()) == {0, 1}
