"""The speed profile within the robot's own limits: the motors' torque-speed lines, traction,
lateral acceleration, the yaw acceleration at a curvature step, and the rims; without physics.

Each expected bound is worked out here from the URDF's figures, not taken from
`sim.core.drive`."""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from planner import Arc, Line, Trajectory
from planner.dda import dda
from sim.core.controller import (
    WHEEL_SPEED_HEADROOM,
    CurvatureStep,
    PathProgress,
    Reference,
    reference_for,
    speed_profile,
)
from sim.core.drive import JOIN_DEVIATION, DriveModel
from sim.core.robot import GRAVITY, ROBOT_MODELS, load_robot_geometry
from tests import ROOT

# The two-wheel model of the Jackal, whose closed forms these tests take; the bundled
# skid-steer one's are in test_skid_steer.py.
JACKAL_URDF = ROOT / "benchmarks" / "jackal_2wd.urdf"
JACKAL = load_robot_geometry(JACKAL_URDF)
H = WHEEL_SPEED_HEADROOM


def _line_torque(geometry, wheel_speed: float) -> float:
    """The motor's torque-speed line [N m] at `wheel_speed` [rad/s], within the headroom."""
    line = geometry.stall_torque * (1.0 - abs(wheel_speed) / geometry.no_load_speed)
    return H * min(geometry.motor_force, max(0.0, line))


def _accelerations(profile, path) -> np.ndarray:
    """The constant acceleration [m/s²] over each increment: Δ(v²) / (2 Δs)."""
    return np.diff(profile.speed**2) / (2.0 * path.step_lengths)


def _variant(tmp_path, source, name: str, replace: dict[str, str]):
    text = source.read_text()
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return load_robot_geometry(path)


def test_speeding_up_follows_the_torque_speed_line(tmp_path):
    # A Jackal whose motors give 3 N m at stall: on a line each wheel needs
    # τ = a (r m / 2 + J / r), and the line gives less the faster the wheels turn.
    weak = _variant(tmp_path, JACKAL_URDF, "weak", {'stall_torque="20.0"': 'stall_torque="3.0"'})
    line = Trajectory([Line((0, 0), (12, 0))])
    path = dda(line)
    profile = speed_profile(line, path, weak, speed=2.0, accel=5.0)
    a = _accelerations(profile, path)
    per_accel = weak.wheel_radius * weak.mass / 2 + weak.wheel_inertia / weak.wheel_radius

    def allowed(speeds):  # [m/s] at the wheels' rims
        return np.array([_line_torque(weak, v / weak.wheel_radius) for v in speeds]) / per_accel

    rising = a > 0
    end = profile.speed[1:]
    assert (a[rising] <= allowed(end[rising]) * (1 + 1e-9)).all()
    # It is the fastest the motors allow, within one increment: no slower than what they
    # give at the speed the asked 5 m/s² would have reached.
    binding = rising & (end < profile.speed.max() - 1e-9)
    asked = np.sqrt(profile.speed[:-1] ** 2 + 2 * 5.0 * path.step_lengths)
    assert (a[binding] >= allowed(asked[binding]) * (1 - 1e-9)).all()
    assert allowed(end[binding])[-1] < 0.5 * allowed(end[binding])[0]  # the line falls
    (cut,) = [c for c in profile.cuts if c.limit == "torque"]
    assert cut.allowed == pytest.approx(a[binding].min(), rel=1e-6)
    assert not cut.braking and cut.requested == 5.0
    # A robot with the full line, asked for 1 m/s², never meets it.
    strong = speed_profile(line, path, JACKAL, speed=2.0, accel=1.0)
    assert np.abs(_accelerations(strong, path)).max() == pytest.approx(1.0)
    assert [c.limit for c in strong.cuts] == []


def test_traction_holds_the_acceleration_to_the_grip_on_the_loaded_wheels(tmp_path):
    # The diffbot on tyres of friction 0.1 rests 70 % on its wheels, 30 % on its caster
    # 75 mm behind; speeding up moves load back onto the caster.
    slippery = _variant(
        tmp_path,
        ROBOT_MODELS["diffbot"],
        "slippery",
        {'<lateral_friction value="1.0"/>': '<lateral_friction value="0.1"/>'},
    )
    line = Trajectory([Line((0, 0), (2, 0))])
    path = dda(line)
    profile = speed_profile(line, path, slippery, speed=0.8, accel=5.0)
    a = _accelerations(profile, path)
    caster = slippery.supports[0]
    mass, z, mu = slippery.mass, slippery.com_height, H * 0.1

    def grip(accel: float) -> float:
        # Both wheels' friction, on the load the lever rule leaves them at that acceleration.
        share = 1.0 - (slippery.com_offset - accel * z / (GRAVITY * H)) / caster
        return mu * GRAVITY * mass * min(1.0, share)

    for accel in a[a > 0][:-1]:
        assert mass * accel <= grip(accel) * (1 + 1e-6)
    for accel in -a[a < 0][1:]:
        assert mass * accel <= grip(-accel) * (1 + 1e-6)
    speeding = a[a > 0][2]
    assert mass * speeding == pytest.approx(grip(speeding), rel=1e-6)
    assert mass * speeding < mu * GRAVITY * mass * slippery.drive_load_share  # load moved
    assert {c.limit for c in profile.cuts} == {"traction"}


def test_an_arc_is_driven_within_the_lateral_acceleration_the_grip_holds(tmp_path):
    slippery = _variant(
        tmp_path,
        JACKAL_URDF,
        "slippery",
        {'<lateral_friction value="1.0"/>': '<lateral_friction value="0.1"/>'},
    )
    arc = Trajectory([Arc((0.0, 2.0), 2.0, -math.pi / 2, math.pi)])
    path = dda(arc)
    profile = speed_profile(arc, path, slippery, speed=2.0, accel=1.0)
    lateral = profile.speed**2 / 2.0
    # Up to the limit, to within the 1e-6 at which the profile counts it reached (the load
    # moving onto the rear sphere as it speeds up leaves it ever less grip to get there).
    assert lateral.max() == pytest.approx(H * 0.1 * GRAVITY, rel=1e-6)
    (cut,) = [c for c in profile.cuts if c.limit == "lateral"]
    assert cut.allowed == pytest.approx(math.sqrt(H * 0.1 * GRAVITY * 2.0), rel=1e-9)
    # The rims would allow more: 2 m/s over (1 + b / R).
    assert cut.allowed < H * slippery.max_wheel_rim_speed / (1 + 0.5 * slippery.track_width / 2)


def test_a_curvature_step_is_slowed_to_what_the_motors_can_turn():
    # A line into a right arc of 0.4 m: the Jackal's curvature turns over the ramp
    # ℓ = sqrt(24 e / Δκ), its yaw acceleration v² Δκ / ℓ, each wheel's torque that times
    # r I / (2 b) + J b / r, within the torque-speed line of the outer wheel.
    radius = 0.4
    first = Line((0.0, 0.0), (3.0, 0.0))
    arc = Arc((3.0, -radius), radius, math.pi / 2, -math.pi / 2)
    trajectory = Trajectory([first, arc, Line(arc.end, (arc.end[0], arc.end[1] - 3.0))])
    path = dda(trajectory)
    profile = speed_profile(trajectory, path, JACKAL, speed=2.0, accel=1.0)
    step = 1.0 / radius
    ramp = math.sqrt(24 * JOIN_DEVIATION / step)
    first_join, _ = profile.joins
    assert first_join.step == pytest.approx(-step) and first_join.ramp == pytest.approx(ramp)
    r, b = JACKAL.wheel_radius, JACKAL.track_width / 2
    lever = r * JACKAL.yaw_inertia / (2 * b) + JACKAL.wheel_inertia * b / r
    near = np.abs(path.arc_length - first_join.arc_length) <= ramp / 2
    for v in profile.speed[near]:
        outer = v * (1 + b * step) / r  # the left wheel, outer on the arc
        assert v * v * step / ramp * lever <= _line_torque(JACKAL, outer) * (1 + 1e-6)
    v_join = profile.speed[near].max()
    outer = v_join * (1 + b * step) / r
    assert v_join * v_join * step / ramp * lever == pytest.approx(
        _line_torque(JACKAL, outer), rel=1e-6
    )
    # Slower there than the rims alone would have it.
    assert v_join < H * JACKAL.max_wheel_rim_speed / (1 + b * step) - 0.05
    assert "yaw" in {c.limit for c in profile.cuts}


def test_the_rims_hold_the_arcs_to_their_limit():
    radius = 0.5
    arc = Trajectory([Arc((0.0, radius), radius, -math.pi / 2, 1.5 * math.pi)])
    path = dda(arc)
    profile = speed_profile(arc, path, JACKAL, speed=2.0, accel=1.0)
    b = JACKAL.track_width / 2
    outer = profile.speed * (1 + b / radius)
    assert outer.max() == pytest.approx(H * JACKAL.max_wheel_rim_speed, rel=1e-9)
    (cut,) = [c for c in profile.cuts if c.limit == "rim"]
    assert cut.allowed == pytest.approx(H * JACKAL.max_wheel_rim_speed / (1 + b / radius))
    assert cut.length > 0.9 * (arc.length - 2 * 2.0**2 / 2)


def test_the_reference_heading_turns_its_curvature_linearly_over_each_ramp():
    radius = 0.5
    first = Line((0.0, 0.0), (1.0, 0.0))
    arc = Arc((1.0, radius), radius, -math.pi / 2, math.pi / 2)
    trajectory = Trajectory([first, arc, Line(arc.end, (arc.end[0], arc.end[1] + 1.0))])
    reference = reference_for(trajectory, JACKAL, 1.0, 1.0, 0.005)
    join = reference.profile.joins[0]
    assert join.step == pytest.approx(1 / radius)
    times = [reference.time_at(s) for s in np.linspace(0.05, 2.5, 4000)]
    samples = [reference.sample(t) for t in times]
    s = np.array([sample.arc_length for sample in samples])
    heading = np.array([sample.heading for sample in samples])
    curvature = np.diff(heading) / np.diff(s)
    middle = 0.5 * (s[1:] + s[:-1])
    u = middle - join.arc_length
    # Off the step's own increment, where the DDA's first arc increment turns a whole
    # increment's worth ahead (eq. (9)): the reference keeps that, the ramp turns the rest.
    inside = (np.abs(u) < join.ramp / 2 - 0.01) & (np.abs(u) > 0.005)
    ramp = (u[inside] + join.ramp / 2) / join.ramp / radius
    np.testing.assert_allclose(curvature[inside], ramp, atol=0.05 / radius)
    step = np.abs(u) <= 0.005
    extra = np.sum(
        (curvature[step] - (u[step] + join.ramp / 2) / join.ramp / radius) * np.diff(s)[step]
    )
    first = reference.path.increments[reference.path.segment_index == 1][0]
    assert extra == pytest.approx(np.hypot(*first) / 2 / radius, rel=0.1)
    # Away from the ramps, the DDA arc's own heading: 1 / R on the arc, 0 on the lines.
    on_arc = (u > join.ramp / 2 + 0.01) & (middle < join.arc_length + arc.length - 0.1)
    np.testing.assert_allclose(curvature[on_arc], 1 / radius, atol=0.05 / radius)
    assert np.abs(curvature[middle < join.arc_length - join.ramp / 2 - 0.01]).max() < 1e-9
    # Where the ramps end, the heading is the DDA's again, without a jump.
    assert np.abs(np.diff(heading)).max() < 1.5 * np.diff(s).max() / radius


def test_a_ramp_does_not_reach_past_the_ends_of_the_path():
    # A 1 cm line into an arc of 5 cm: the ramp would reach back past the start.
    trajectory = Trajectory([Line((0, 0), (0.01, 0)), Arc((0.01, 0.05), 0.05, -math.pi / 2, 1.0)])
    path = dda(trajectory)
    profile = speed_profile(trajectory, path, JACKAL, speed=2.0, accel=1.0)
    (join,) = profile.joins
    assert join.arc_length - join.ramp / 2 >= -1e-12
    reference = Reference(path, profile)
    assert reference.sample(0.0).heading == 0.0


def test_a_ramp_adds_nothing_outside_it_and_is_continuous():
    bend = CurvatureStep(arc_length=2.0, step=-3.0, ramp=0.2, width=0.0025)
    assert bend.heading_offset(1.9) == 0.0 and bend.heading_offset(2.1) == 0.0
    offsets = [bend.heading_offset(s) for s in np.linspace(1.85, 2.15, 3001)]
    assert np.abs(np.diff(offsets)).max() < 1e-3
    assert min(offsets) < 0 and max(offsets) <= 0.0  # a right turn starts early
    # Deepest at the step: ℓ / 8 of the ramp's turning, less w / 4 of the DDA's.
    assert min(offsets) == pytest.approx(-3.0 * (0.2 / 8 - 0.0025 / 4), rel=1e-6)
    assert CurvatureStep(2.0, 1.0, ramp=0.004, width=0.0025).heading_offset(2.0) == 0.0


def test_time_at_inverts_the_reference_in_time():
    reference = reference_for(Trajectory([Line((0, 0), (3, 0))]), JACKAL, 1.5, 1.0, 0.005, 1.0)
    for s in np.linspace(0.001, 2.999, 37):
        assert reference.sample(reference.time_at(s)).arc_length == pytest.approx(s, abs=1e-9)
    turn = reference.profile.turn
    assert reference.time_at(0.0) == pytest.approx(turn.duration)  # it rests there till then
    assert reference.time_at(3.0) == math.inf


def test_progress_follows_a_hairpin_without_jumping_across_it():
    # Out along y = 0 and back along y = 0.1, joined at x = 1. A point 6 cm above the way
    # out is nearer the way back, yet, moving on a little at a time, stays on its own leg.
    out = [[x, 0.0] for x in np.linspace(0, 1, 201)]
    back = [[x, 0.1] for x in np.linspace(1, 0, 201)]
    points = np.array(out + back)
    arc = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    progress = PathProgress(points, arc)
    way_out = np.linspace(0, 0.9, 91)
    assert [progress.locate(x, 0.06) for x in way_out] == pytest.approx(way_out, abs=1e-9)
    # Round the bend, and back 2 cm below the way back.
    for y in np.linspace(0.06, 0.11, 6):
        progress.locate(1.02, y)
    way_back = np.linspace(0.95, 0.0, 96)
    seen = [progress.locate(x, 0.08) for x in way_back]
    assert seen == pytest.approx(1.1 + (1.0 - way_back), abs=1e-9)


def test_the_model_reads_its_figures_from_the_geometry():
    model = DriveModel.of(JACKAL)
    assert model.rim_speed == pytest.approx(H * JACKAL.max_wheel_rim_speed)
    assert model.half_track == JACKAL.track_width / 2
    assert model.front_support == pytest.approx(0.131) and model.rear_support == -0.131
    assert model.load_share() == 1.0
    # A Jackal speeding up at 1 m/s² leans onto its rear sphere.
    lean = 1.0 * JACKAL.com_height / (GRAVITY * H)
    assert model.load_share(1.0) == pytest.approx(1 - lean / 0.131)
    assert model.load_share(-1.0) == pytest.approx(1 - lean / 0.131)
    with pytest.raises(ValueError, match="headroom"):
        DriveModel.of(JACKAL, headroom=0.0)
    assert dataclasses.is_dataclass(model) and not hasattr(model, "__dict__")


def test_supports_on_one_side_only_let_the_robot_tip_the_other_way(tmp_path):
    # The diffbot has only a caster behind its axle: braking harder than g x_c / z (its
    # centre of mass 22 mm behind the axle) would pitch it onto its nose.
    geometry = load_robot_geometry()
    model = DriveModel.of(geometry)
    tipping = GRAVITY * H * -geometry.com_offset / geometry.com_height
    assert model.load_share(-0.99 * tipping) > 0.99
    assert model.load_share(-1.01 * tipping) == 0.0
    line = Trajectory([Line((0, 0), (1, 0))])
    braking = speed_profile(line, dda(line), geometry, 0.8, 20.0)
    assert -_accelerations(braking, dda(line)).min() <= tipping * (1 + 1e-6)


@pytest.mark.parametrize("model", sorted(ROBOT_MODELS))
def test_every_bundled_robot_names_its_limits_for_the_schema(model):
    root = ET.parse(ROBOT_MODELS[model]).getroot()
    assert root.tag == "robot"
    drive = DriveModel.of(load_robot_geometry(ROBOT_MODELS[model]))
    assert drive.yaw_lever > 0 and drive.lateral_acceleration > 0
    assert drive.yaw_acceleration() > drive.yaw_acceleration(0.9 * drive.rim_speed)


def _regulated_scenario(regulate: float):
    from sim.core.scenario import parse_scenario

    data = {
        "name": "regulated",
        "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": 2.0, "model": "jackal",
                  "regulate": regulate},
        "goal": {"position": [6.0, 0.0], "tolerance": 0.05},
        "planner": {"clearance": 0.05},
        "obstacles": [{"center": [3.0, 0.9], "radius": 0.3}],
        "sim": {"max_time": 30.0},
    }  # fmt: skip
    return parse_scenario(data, "regulated.toml")


def test_regulation_slows_the_robot_in_proportion_to_its_clearance():
    from sim.core.limits import REGULATE_MIN_SPEED, regulated_speeds, scenario_reference

    scenario = _regulated_scenario(0.6)
    line = Trajectory([Line((0, 0), (6, 0))])
    points = dda(line).points
    speeds = regulated_speeds(scenario, JACKAL, points)
    # The footprint's clearance, worked out here: to the cylinder's surface, less its reach.
    clearance = np.hypot(points[:, 0] - 3.0, points[:, 1] - 0.9) - 0.3 - JACKAL.footprint_radius
    expected = np.maximum(2.0 * np.clip(clearance / 0.6, 0, 1), REGULATE_MIN_SPEED)
    np.testing.assert_allclose(speeds, expected, rtol=1e-12)
    assert speeds.min() < 0.5 * 2.0 and speeds.max() == 2.0
    reference = scenario_reference(scenario, line, JACKAL)
    assert (reference.profile.speed <= speeds + 1e-12).all()
    assert "regulate" in {cut.limit for cut in reference.profile.cuts}
    # Off by default: the profile of the same scenario without it knows no such limit.
    plain = scenario_reference(_regulated_scenario(0.0), line, JACKAL)
    assert plain.duration < reference.duration
    assert "regulate" not in {cut.limit for cut in plain.profile.cuts}
    assert regulated_speeds(_regulated_scenario(0.0), JACKAL, points).tolist() == [2.0] * len(
        points
    )


def test_a_regulated_run_passes_the_obstacle_slowly_and_does_not_warn_of_it():
    from sim.core.runner import run

    slow = run(_regulated_scenario(0.6))
    fast = run(_regulated_scenario(0.0))
    assert slow.status == fast.status == "arrived"
    assert slow.arrival_time > fast.arrival_time + 0.3
    assert slow.arrival_time <= 1.03 * slow.ideal_time
    assert not any(warning.startswith("regulate") for warning in slow.warnings)


def test_progress_walks_on_past_a_repeated_point():
    # Two pieces of a path meet at (1, 0), each ending or starting there: a zero-length
    # increment the walk must step over, forward and back.
    points = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 0.5], [1.0, 1.0]])
    arc = np.array([0.0, 0.5, 1.0, 1.0, 1.5, 2.0])
    progress = PathProgress(points, arc)
    assert progress.locate(0.9, 0.0) == pytest.approx(0.9)
    assert progress.locate(1.0, 0.3) == pytest.approx(1.3)
    assert progress.locate(1.0, 0.8) == pytest.approx(1.8)
    assert progress.locate(0.7, 0.0) == pytest.approx(0.7)  # and back again
