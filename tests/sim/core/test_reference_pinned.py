"""The reference's inverse in time, and where the controller steers, worked out again: the
last time at or before an arc length found by bisecting the reference's own samples, on a
path driven through and on one that stops and turns at its corner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import Line, Trajectory
from sim.core.controller import TrackingController, reference_for
from sim.core.robot import ROBOT_MODELS, load_robot_geometry

DIFFBOT = load_robot_geometry(ROBOT_MODELS["diffbot"])
CORNER = Trajectory([Line((0.0, 0.0), (1.0, 0.0)), Line((1.0, 0.0), (1.0, 0.8))])


def _last_time_within(reference, arc_length: float) -> float:
    """The last time at which the reference has gone no further than `arc_length`, by
    bisection on its samples (their arc length never decreases)."""
    low, high = 0.0, reference.duration
    if reference.sample(high).arc_length <= arc_length:
        return math.inf
    for _ in range(80):
        middle = 0.5 * (low + high)
        if reference.sample(middle).arc_length <= arc_length:
            low = middle
        else:
            high = middle
    return low


@pytest.mark.parametrize("stop_and_turn", [False, True])
def test_time_at_is_the_last_time_the_samples_stay_within_the_arc_length(stop_and_turn):
    reference = reference_for(CORNER, DIFFBOT, 0.6, 1.0, 0.005, 0.0, stop_and_turn=stop_and_turn)
    total = reference.sample(reference.duration).arc_length
    for s in [0.0, 0.0004, 0.003, 0.25, 0.5, 0.9979, 1.0, 1.0021, 1.3, 1.79]:
        assert s < total
        assert reference.time_at(s) == pytest.approx(_last_time_within(reference, s), abs=1e-6)
    assert reference.time_at(total) == math.inf


def test_at_a_stop_and_turn_corner_the_reference_rests_through_the_turn():
    through = reference_for(CORNER, DIFFBOT, 0.6, 1.0, 0.005, 0.0)
    stopping = reference_for(CORNER, DIFFBOT, 0.6, 1.0, 0.005, 0.0, stop_and_turn=True)
    corner = stopping.sample(stopping.duration).arc_length - 0.8
    # Just past the corner the stopping reference comes after its quarter turn in place.
    after = stopping.time_at(corner + 1e-4)
    assert after > stopping.time_at(corner - 1e-4) + 0.1
    assert after > through.time_at(corner + 1e-4)


def test_the_target_between_commands_is_the_reference_held_back_by_its_wait():
    reference = reference_for(Trajectory([Line((0.0, 0.0), (2.0, 0.0))]), DIFFBOT, 0.6, 1.0,
                              0.005, 0.0)  # fmt: skip
    period = 1 / 240
    controller = TrackingController(reference, DIFFBOT, period)
    # The robot stays at the start: the reference runs only its lookahead ahead, then waits.
    for k in range(600):
        controller.wheel_speeds(k * period, 0.0, 0.0, 0.0)
    t = 599 * period
    waited = controller.delay
    assert waited > 1.0
    later = t + 0.3  # no command at this time: the target is the reference, held back
    expected = reference.sample(later - waited)
    got = controller.target(later)
    assert (got.x, got.y, got.arc_length) == pytest.approx(
        (expected.x, expected.y, expected.arc_length), abs=1e-12)  # fmt: skip
    assert got.arc_length < reference.sample(later).arc_length - 0.1
    np.testing.assert_allclose(controller.target(t).arc_length,
                               reference.sample(t - waited).arc_length, atol=1e-12)  # fmt: skip


def test_a_path_of_one_increment_rests_then_arrives_and_time_at_says_when():
    reference = reference_for(Trajectory([Line((0.0, 0.0), (0.003, 0.0))]), DIFFBOT, 0.6, 1.0,
                              0.005, 0.0)  # fmt: skip
    assert len(reference.path.points) == 2  # one DDA increment, both its ends at rest
    for s in (0.001, 0.0029):
        assert reference.time_at(s) == pytest.approx(_last_time_within(reference, s), abs=1e-6)
    assert reference.time_at(0.001) > 0.5 * reference.duration


def test_progress_needs_an_arc_length_for_every_point():
    from sim.core.controller import PathProgress

    points = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]
    for arc in ([0.0, 1.0], [0.0, 1.0, 2.0, 3.0]):
        with pytest.raises(ValueError, match="need as many arc lengths as points"):
            PathProgress(points, arc)
    assert PathProgress(points, [0.0, 1.0, 2.0]).locate(1.5, 0.2) == pytest.approx(1.5)


@pytest.mark.parametrize(
    ("model", "speed", "capped"),
    [("jackal", 2.0, True), ("jackal", 0.9, True), ("diffbot", 0.3, False)],
)
def test_the_lateral_gain_is_capped_by_the_yaw_acceleration_the_motors_give(model, speed, capped):
    from sim.core.controller import Gains
    from sim.core.drive import DriveModel

    geometry = load_robot_geometry(ROBOT_MODELS[model])
    reference = reference_for(Trajectory([Line((0.0, 0.0), (30.0, 0.0))]), geometry, speed,
                              1.0, 0.005, 0.0)  # fmt: skip
    period = 0.02
    controller = TrackingController(reference, geometry, period)
    t = 0.5 * reference.duration  # cruising on the line
    now, later = reference.sample(t), reference.sample(t + period)
    offset = 0.001  # the robot 1 mm to the right of the reference, on its heading
    left, right = controller.wheel_speeds(t, now.x, now.y - offset, now.heading)
    drive = DriveModel.of(geometry)
    yaw_rate = (right - left) * geometry.wheel_radius / (2 * drive.turn_half_track)
    v_ref = (later.arc_length - now.arc_length) / period
    gains = Gains()
    # Docstring of Gains: the loop's natural frequency v sqrt(k_lateral) at most
    # sqrt(α / heading_span), α the yaw acceleration at the reference's speed.
    k_lateral = min(gains.lateral, drive.yaw_acceleration(v_ref) / (gains.heading_span * v_ref**2))
    assert yaw_rate == pytest.approx(v_ref * k_lateral * offset, rel=1e-9)
    assert (k_lateral < gains.lateral) == capped
