"""The run's tracking numbers worked out again on traces made by hand: max_lag and
max_overspeed from a reference and positions, wheel_slip from the hubs' arcs on a circle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.core.observers import Trace
from sim.core.robot import ROBOT_MODELS, load_robot_geometry
from sim.core.runner import _wheel_slip, tracking_lag

DT = 0.01


def _line(heading: float, speeds: list[float], lead: list[float], side: float = 0.0):
    """Positions along `heading` moving speeds[i] * DT a step, and references lead[i] ahead
    of them (and `side` to their left), with the arc length the reference advanced."""
    u = np.array([math.cos(heading), math.sin(heading)])
    n = np.array([-u[1], u[0]])
    along = np.concatenate([[0.0], np.cumsum(np.asarray(speeds) * DT)])
    positions = 1.5 + along[:, None] * u  # start away from the origin
    ahead = along[: len(lead)] + np.asarray(lead)
    refs = np.column_stack([
        positions[: len(lead), 0] + np.asarray(lead) * u[0] + side * n[0],
        positions[: len(lead), 1] + np.asarray(lead) * u[1] + side * n[1],
        np.full(len(lead), heading),
        ahead,
    ])  # fmt: skip
    return refs, positions


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, 2.0, -2.7])
def test_a_robot_held_behind_its_reference_lags_by_the_gap_and_never_outruns_it(heading):
    speeds = [1.0] * 20
    lead = [0.05] * 20
    lag, overspeed = tracking_lag(*_line(heading, speeds, lead), DT)
    assert lag == pytest.approx(0.05, abs=1e-12)
    # The last step's advance cannot be measured: it is not counted as the robot outrunning
    # a reference that stood still.
    assert overspeed == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, -2.7])
def test_the_largest_gap_and_the_largest_outrunning_are_found_wherever_they_are(heading):
    speeds = [1.0] * 5 + [1.3, 1.25] + [1.0] * 5
    # The reference keeps 1 m/s: where the robot runs faster, the gap shrinks.
    gaps = 0.10 - np.concatenate([[0.0], np.cumsum((np.asarray(speeds) - 1.0) * DT)])[:12]
    lag, overspeed = tracking_lag(*_line(heading, speeds, list(gaps)), DT)
    assert lag == pytest.approx(0.10, abs=1e-12)
    assert overspeed == pytest.approx(0.30, abs=1e-9)


def test_a_reference_beside_the_robot_is_no_lag_and_one_behind_is_a_negative_one():
    refs, positions = _line(0.3, [1.0] * 10, [0.0] * 10, side=0.2)
    assert tracking_lag(refs, positions, DT)[0] == pytest.approx(0.0, abs=1e-12)
    refs, positions = _line(0.3, [1.0] * 10, [-0.04] * 10)
    assert tracking_lag(refs, positions, DT)[0] == pytest.approx(-0.04, abs=1e-12)


def test_no_reference_is_no_lag():
    assert tracking_lag(np.zeros((0, 4)), np.zeros((5, 2)), DT) == (0.0, 0.0)


def _circle(radius: float, turn: float, steps: int, slips: tuple[float, float], turning: float):
    """A robot driven round a circle about the origin, `turning` +1 (left) or -1 (right), its
    wheels rolling (1 + slip) times their hubs' chord lengths."""
    geometry = load_robot_geometry(ROBOT_MODELS["diffbot"])
    phase = np.linspace(0.0, turn, steps + 1) * turning
    poses = np.column_stack([
        radius * np.cos(phase), radius * np.sin(phase), phase + turning * math.pi / 2
    ])  # fmt: skip
    half = geometry.track_width / 2
    step = abs(phase[1] - phase[0])
    angles = []
    # The left hub is nearer the centre on a left turn, farther on a right one.
    for column, hub_radius in enumerate((radius - turning * half, radius + turning * half)):
        chord = 2 * hub_radius * math.sin(step / 2)
        rolled = (1 + slips[column]) * chord / geometry.wheel_radius
        angles.append(np.arange(steps + 1) * rolled * (1 if column else -1))
    trace = Trace(poses=poses, wheel_angles=np.column_stack(angles), references=np.zeros((0, 4)))
    return trace, geometry


@pytest.mark.parametrize("turning", [1.0, -1.0])
@pytest.mark.parametrize("slips", [(0.03, -0.05), (-0.08, 0.01), (0.0, 0.0)])
def test_wheel_slip_is_the_worst_wheel_s_rolled_distance_against_its_hub_s(turning, slips):
    trace, geometry = _circle(0.8, 2.5, 400, slips, turning)
    assert _wheel_slip(trace, geometry) == pytest.approx(max(map(abs, slips)), abs=1e-9)
