"""Whole runs: the paper's scenarios with every method, collisions, timeouts, no path,
determinism, and the run's JSON."""

from __future__ import annotations

import dataclasses
import functools
import json
import math
from pathlib import Path

import networkx as nx
import pytest

import planner
from planner import Arc, Line, Plan, PlanStatus, SearchTree, Trajectory
from sim.core.controller import WHEEL_SPEED_HEADROOM
from sim.core.metrics import TIMING_KEYS
from sim.core.robot import load_robot_geometry
from sim.core.runner import (
    CONTACT_CLEAR_HOLD,
    STATUSES,
    Contact,
    ContactEpisodes,
    GoalSettle,
    RunResult,
    RunStatus,
    run,
)
from sim.core.scenario import load_scenario, parse_scenario
from sim.core.world import CONTACT_DISTANCE, ObstacleContact
from sim.versions import versions
from tests import PAPER, StepLog

SCENARIOS = sorted(PAPER.glob("*.toml"))

#: What every paper scenario achieves with every method, with a little room. The diffbot's
#: motors are strong for its 1 m/s², so it settles within a few steps of the reference's end
#: (measured: at most 0.005 s early, never late), stays within 4 mm of the path (measured
#: 3.6 mm at most, at shortest-distance's curvature jumps) and drives within 0.1 % of the
#: planned length.
ARRIVAL_TOLERANCE = 0.02  # [s], either side of the ideal time
MAX_CROSS_TRACK = 0.004  # [m]
LENGTH_TOLERANCE = 0.001  # relative

RESULT_KEYS = {
    "scenario", "method", "status", "arrival_time", "ideal_time", "planned_length",
    "driven_length", "contacts", "min_clearance", "max_cross_track_error",
    "rms_cross_track_error", "steps", "wall_time", "realtime_factor", "plan_time_s",
    "max_lag", "max_overspeed", "wheel_slip", "cruise_speed", "warnings", "nav_metric",
    "corners", "plan_checked", "versions", "clock_start", "robot", "speed", "navigator",
    "overrides", "metric_version", "max_lag_time", "cycle_time_mean", "cycle_time_p99",
    "cycle_time_max", "near_obstacle_share", "near_obstacle_distance", "speed_smoothness",
    "replans", "map_error", "navigator_options",
}  # fmt: skip


@functools.cache
def _result(path: Path, method: str) -> RunResult:
    return run(load_scenario(path), method)


def test_the_paper_scenarios_are_there():
    names = {path.stem for path in SCENARIOS}
    assert {"tree_of_paths", "shortest_path"} <= names
    assert len([n for n in names if n.startswith("compare")]) >= 3


@pytest.mark.parametrize("method", planner.METHODS)
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda path: path.stem)
def test_paper_scenarios_arrive_on_time_on_the_path(path, method):
    result = _result(path, method)
    assert result.status == "arrived", result.to_json()
    assert result.contacts == ()
    assert abs(result.arrival_time - result.ideal_time) <= ARRIVAL_TOLERANCE
    assert result.max_cross_track_error <= MAX_CROSS_TRACK
    assert result.rms_cross_track_error <= result.max_cross_track_error
    assert result.min_clearance > 0
    assert result.driven_length == pytest.approx(result.planned_length, rel=LENGTH_TOLERANCE)
    assert result.wheel_slip < 0.01 and result.max_lag < 0.01 and result.max_lag_time < 0.01
    assert result.cruise_speed == 0.8
    # The one limit the diffbot meets at 0.8 m/s and 1 m/s²: its outer rim on the arcs
    # tighter than the radius where 0.8 (1 + b / R) m/s reaches the rims' 90 %.
    geometry = load_robot_geometry()
    half = 0.5 * geometry.track_width
    tightest = half / (WHEEL_SPEED_HEADROOM * geometry.max_wheel_rim_speed / 0.8 - 1.0)
    plan = load_scenario(path).plan(method)
    arcs = [s.radius for s in plan.trajectory.segments if isinstance(s, planner.Arc)]
    expected = ["rim"] if min(arcs, default=math.inf) < tightest else []
    assert [warning.split(":")[0] for warning in result.warnings] == expected
    assert result.method == method


def test_the_tangent_graph_arrives_no_later_than_shortest_distance():
    # The paper's Fig. 8: the tangent graph's path is shorter and arrives earlier.
    for path in (p for p in SCENARIOS if p.stem.startswith("compare")):
        tangent = _result(path, "tangent-graph")
        detour = _result(path, "shortest-distance")
        assert tangent.planned_length <= detour.planned_length + 1e-9, path.stem
        assert tangent.ideal_time <= detour.ideal_time + 1e-9, path.stem


def _scenario(obstacles, *, start=(0.0, 0.0), goal=(3.0, 0.0), heading=0.0, **sim):
    data = {
        "name": "test",
        "robot": {"start": list(start), "heading": heading, "speed": 0.8, "accel": 1.0},
        "goal": {"position": list(goal), "tolerance": 0.05},
        "planner": {"method": "exact", "clearance": 0.03},
        "obstacles": [{"center": list(c), "radius": r} for c, r in obstacles],
        "sim": {"timestep": 1 / 240, "max_time": 30.0, **sim},
    }
    return parse_scenario(data, "test.toml")


def _forced(scenario, trajectory: Trajectory) -> Plan:
    problem = scenario.problem(scenario.robot_radius())
    return Plan("forced", PlanStatus.FOUND, problem, trajectory, SearchTree(nx.DiGraph(), 1), 0.0)


def test_a_path_through_a_cylinder_collides_and_names_it():
    obstacles = [((1.0, 1.5), 0.3), ((1.5, 0.0), 0.3), ((2.5, -1.5), 0.3)]
    scenario = _scenario(obstacles)
    plan = _forced(scenario, Trajectory([Line((0.0, 0.0), (3.0, 0.0))]))
    result = run(scenario, plan=plan, check=False)
    assert not result.plan_checked
    assert result.status == "collided"
    assert [contact.obstacle for contact in result.contacts] == [1]
    contact = result.contacts[0]
    # The footprint meets the cylinder's surface 0.1 m before its axis' 1.2 m.
    assert math.dist(contact.point[:2], (1.5, 0.0)) == pytest.approx(0.3, abs=5e-3)
    assert result.arrival_time is None
    # Seen as it comes within CONTACT_DISTANCE, before Bullet pushes back.
    assert result.min_clearance <= CONTACT_DISTANCE
    assert result.method == "forced"
    document = result.to_json()
    assert document["contacts"] == [
        {"time": contact.time, "obstacle": 1, "point": list(contact.point),
         "peak_penetration": contact.peak_penetration, "impulse": contact.impulse}
    ]  # fmt: skip
    assert document["status"] == "collided" and result.status is RunStatus.COLLIDED


def test_driving_on_after_a_contact_records_each_touching_episode():
    scenario = _scenario([((1.0, 0.39), 0.3), ((2.0, -1.0), 0.3)], max_time=4.0)
    plan = _forced(scenario, Trajectory([Line((0.0, 0.0), (3.0, 0.0))]))
    stopped = run(scenario, plan=plan, check=False)
    driven_on = run(scenario, plan=plan, stop_on_contact=False, check=False)
    assert stopped.status == driven_on.status == "collided"
    assert len(stopped.contacts) == 1
    first = driven_on.contacts[0]
    seen = stopped.contacts[0]
    assert (first.time, first.obstacle, first.point) == (seen.time, seen.obstacle, seen.point)
    assert driven_on.steps > stopped.steps
    # The robot rubs along the first cylinder once: one episode, however many steps.
    assert [contact.obstacle for contact in driven_on.contacts] == [0]
    assert first.impulse > 0 and first.peak_penetration > 0


def test_too_short_a_max_time_times_out_and_says_why():
    scenario = _scenario([((1.5, 0.05), 0.3)])
    result = run(scenario, max_time=1.0)
    assert result.status == "timeout"
    assert result.steps == 240
    assert result.arrival_time is None
    assert result.ideal_time > 1.0
    assert result.contacts == ()
    assert any("beyond sim.max_time" in warning for warning in result.warnings)


def test_limits_that_cut_the_request_are_warnings():
    scenario = _scenario([], goal=(1.0, 0.0))
    robot = dataclasses.replace(scenario.robot, speed=5.0, accel=20.0)
    result = run(dataclasses.replace(scenario, robot=robot))
    rim = WHEEL_SPEED_HEADROOM * load_robot_geometry().max_wheel_rim_speed
    assert result.cruise_speed == pytest.approx(rim)
    # The wheels' top speed and their grip, each named, with where and by how much.
    rim_warning, grip_warning = result.warnings
    assert rim_warning.startswith(f"rim: the wheels' top speed holds the robot to {rim:.3g} m/s")
    assert f"{5.0 - rim:.2g} m/s below robot.speed 5 m/s, at s = " in rim_warning
    assert grip_warning.startswith("traction: the driven wheels' grip give at most ")
    assert "below robot.accel 20 m/s², at s = 0.01 m (0.01, 0.00)" in grip_warning
    assert result.to_json()["warnings"] == list(result.warnings)
    # Within those limits the robot keeps to its profile: on time, its wheels rolling.
    assert result.status == "arrived"
    assert result.arrival_time == pytest.approx(result.ideal_time, rel=0.01)
    assert result.wheel_slip < 0.01 and result.max_lag_time < 0.01


def test_contact_episodes_end_after_the_robot_has_been_clear_for_the_hold():
    touch = (ObstacleContact(0, (1.0, 0.0, 0.1), -0.002, 4.0),)
    dt = 1 / 240
    episodes = ContactEpisodes(dt)
    hold_steps = math.ceil(CONTACT_CLEAR_HOLD / dt)
    # Touching, a gap shorter than the hold, touching again: one episode.
    pattern = [touch] * 3 + [()] * (hold_steps - 2) + [touch] * 2
    # Clear for longer than the hold, then touching once more: a second one.
    pattern += [()] * (hold_steps + 5) + [touch]
    starts = [episodes.observe(k * dt, seen) for k, seen in enumerate(pattern)]
    assert sum(starts) == 2
    first, second = episodes.episodes()
    assert first.time == 0.0 and second.time == pytest.approx((len(pattern) - 1) * dt)
    assert first.impulse == pytest.approx(5 * 4.0 * dt)
    assert first.peak_penetration == pytest.approx(0.002)


def test_settling_needs_the_whole_hold_inside_the_tolerance_and_still():
    settle = GoalSettle((1.0, 0.0), 0.05, speed=0.01, yaw_rate=0.05, hold=0.1)
    assert settle.update(0.0, 1.0, 0.0, 0.02, 0.0) is None  # too fast
    assert settle.update(0.05, 1.0, 0.0, 0.0, 0.0) is None
    assert settle.update(0.10, 1.0, 0.0, 0.0, 0.1) is None  # turning: the hold restarts
    assert settle.update(0.15, 1.06, 0.0, 0.0, 0.0) is None  # outside
    assert [settle.update(t, 1.0, 0.04, 0.0, 0.0) for t in (0.2, 0.25, 0.3)] == [None, None, 0.2]


def test_a_walled_in_goal_has_no_path():
    ring = [
        ((3.0 + 0.8 * math.cos(a), 0.8 * math.sin(a)), 0.2)
        for a in (2 * math.pi * k / 16 for k in range(16))
    ]
    result = run(_scenario(ring))
    assert result.status == "no_path"
    assert result.steps == 0
    assert result.arrival_time is None and result.ideal_time is None
    assert json.loads(json.dumps(result.to_json(), allow_nan=False))["status"] == "no_path"


def test_a_given_plan_without_a_path_is_no_path():
    scenario = _scenario([])
    problem = scenario.problem(scenario.robot_radius())
    plan = Plan("none", PlanStatus.NO_PATH, problem, None, SearchTree(nx.DiGraph(), 0), 0.0)
    assert run(scenario, plan=plan).status == "no_path"


def test_two_runs_are_identical_but_for_the_wall_clock():
    path = PAPER / "shortest_path.toml"
    first = _result(path, "shortest-distance").to_json()
    second = run(load_scenario(path), "shortest-distance").to_json()
    for document in (first, second):
        for key in TIMING_KEYS:
            del document[key]
    assert first == second


def test_the_observer_sees_every_control_step():
    log = StepLog()
    result = run(_scenario([((1.5, 0.3), 0.2)], goal=(1.0, 0.0)), observers=[log])
    assert result.status == "arrived"
    assert log.finished is result
    assert len(log.steps) == result.steps
    assert log.world_steps == list(range(result.steps))
    times = [observation.time for observation, _ in log.steps]
    assert times[0] == 0.0 and times[-1] == pytest.approx((result.steps - 1) / 240)
    assert log.steps[-1][1].reference.x == pytest.approx(1.0)


def test_the_json_holds_every_result_field():
    result = _result(SCENARIOS[0], "exact")
    document = result.to_json()
    assert set(document) == RESULT_KEYS
    assert document["status"] in STATUSES
    assert document["plan_time_s"] > 0
    assert document["versions"] == versions()
    scenario = load_scenario(SCENARIOS[0])
    assert (document["robot"], document["speed"]) == (scenario.robot.model, scenario.robot.speed)
    assert document["navigator"] == "oracle:exact" and document["overrides"] == {}
    assert document["clock_start"] is None and document["metric_version"] is None
    assert json.loads(json.dumps(document, allow_nan=False)) == document


def test_no_obstacles_gives_no_clearance():
    result = run(_scenario([], goal=(1.0, 0.0)))
    assert result.status == "arrived"
    assert result.min_clearance is None
    assert result.max_cross_track_error < 1e-3


def test_a_start_facing_away_turns_in_place_first():
    result = run(_scenario([], goal=(1.0, 0.0), heading=math.pi * 0.75))
    assert result.status == "arrived"
    assert abs(result.arrival_time - result.ideal_time) <= ARRIVAL_TOLERANCE
    # Turning on the spot adds time, and no distance but the few millimetres the axle's
    # midpoint wanders while the wheels slip sideways.
    assert result.ideal_time > 1.0 / 0.8 + 0.8
    assert result.driven_length == pytest.approx(1.0, abs=0.02)
    assert result.max_cross_track_error < 0.01


def test_invalid_max_time_is_refused():
    with pytest.raises(ValueError, match="max_time"):
        run(_scenario([], goal=(1.0, 0.0)), max_time=-1.0)


def test_a_contact_is_a_value_whose_forces_default_to_a_graze():
    contact = Contact(1.5, -2, (0.0, 1.0, 0.1))
    assert (contact.peak_penetration, contact.impulse) == (0.0, 0.0)
    assert contact == Contact(1.5, -2, (0.0, 1.0, 0.1), 0.0, 0.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        contact.time = 2.0
    assert not hasattr(contact, "__dict__")
    assert contact.to_json() == {
        "time": 1.5, "obstacle": -2, "point": [0.0, 1.0, 0.1], "peak_penetration": 0.0,
        "impulse": 0.0,
    }  # fmt: skip


def test_a_clear_spell_of_the_hold_ends_an_episode_despite_round_off():
    touch = (ObstacleContact(0, (1.0, 0.0, 0.1), -0.001, 1.0),)
    # 0.3 - 0.2 is 0.09999999999999998 in floats: still the whole 0.1 s hold.
    ended = ContactEpisodes(0.01, clear_hold=0.1)
    assert [ended.observe(t, seen) for t, seen in [(0.2, touch), (0.3, ()), (0.31, touch)]] == [
        True, False, True,
    ]  # fmt: skip
    assert [c.time for c in ended.episodes()] == [0.2, 0.31]
    # One step short of the hold, touching again continues the episode.
    held = ContactEpisodes(0.01, clear_hold=0.1)
    assert [held.observe(t, seen) for t, seen in [(0.2, touch), (0.29, ()), (0.3, touch)]] == [
        True, False, False,
    ]  # fmt: skip
    assert [(c.time, c.impulse) for c in held.episodes()] == [(0.2, pytest.approx(0.02))]


def test_episodes_keep_their_first_point_deepest_overlap_and_summed_impulse_in_start_order():
    def seen(obstacle, distance, force):
        # Points ordered against the obstacles, so that only the index can break a tie.
        return ObstacleContact(obstacle, (-float(obstacle), distance, 0.1), distance, force)

    schedule = {
        0: [seen(3, -0.001, 2.0)],
        1: [seen(3, -0.004, 1.0), seen(1, 0.0005, 0.0)],
        2: [seen(1, -0.003, 3.0)],
        5: [seen(6, 0.0008, 0.5)],  # near, never overlapping: a graze
        10: [seen(3, -0.002, 4.0)],
        20: [seen(3, 0.0, 0.0), seen(5, -0.001, 1.0), seen(4, -0.002, 1.0)],
    }
    episodes = ContactEpisodes(0.01, clear_hold=0.1)
    started = [k for k in range(21) if episodes.observe(k * 0.01, tuple(schedule.get(k, ())))]
    assert started == [0, 1, 5, 20]
    # Obstacles 1 and 6 were clear for the hold by steps 12 and 15; 3, 4 and 5 are still in
    # touch. Ties in start time go by obstacle index.
    expected = [
        (3, 0.0, (-3.0, -0.001, 0.1), 0.004, (2.0 + 1.0 + 4.0) * 0.01),
        (1, 0.01, (-1.0, 0.0005, 0.1), 0.003, 3.0 * 0.01),
        (6, 0.05, (-6.0, 0.0008, 0.1), 0.0, 0.5 * 0.01),
        (4, 0.2, (-4.0, -0.002, 0.1), 0.002, 0.01),
        (5, 0.2, (-5.0, -0.001, 0.1), 0.001, 0.01),
    ]
    assert [
        (c.obstacle, c.time, c.point, c.peak_penetration, pytest.approx(c.impulse, rel=1e-12))
        for c in episodes.episodes()
    ] == expected


def test_the_goal_tolerance_and_the_settle_limits_include_their_bounds():
    settle = GoalSettle((1.0, 2.0), 0.5, speed=0.01, yaw_rate=0.05, hold=0.1)
    for x, y in [(1.5, 2.0), (0.5, 2.0), (1.0, 2.5), (1.0, 1.5)]:
        assert settle.inside(x, y)
    for x, y in [(math.nextafter(1.5, 2.0), 2.0), (1.0, math.nextafter(1.5, 1.0))]:
        assert not settle.inside(x, y)
    # At the speed and yaw rate limits, either way round, the robot counts as still.
    assert settle.update(0.0, 1.5, 2.0, 0.01, -0.05) is None
    assert settle.update(0.1, 1.0, 2.5, 0.01, 0.05) == 0.0
    assert settle.update(0.2, 1.0, 2.5, math.nextafter(0.01, 1.0), 0.0) is None
    assert settle.update(0.3, 1.0, 2.0, 0.0, math.nextafter(-0.05, -1.0)) is None
    assert settle.update(0.4, 1.0, 2.0, 0.0, 0.0) is None
    assert settle.update(0.5, 1.0, 2.0, 0.0, 0.0) == 0.4


def test_the_settle_limits_are_keyword_only_the_goal_and_tolerance_by_name_too():
    with pytest.raises(TypeError):
        GoalSettle((1.0, 2.0), 0.5, 0.01, 0.05, 0.1)
    settle = GoalSettle(goal=(1.0, 2.0), tolerance=0.5, speed=0.01, yaw_rate=0.05, hold=0.1)
    assert settle.inside(1.5, 2.0) and not settle.inside(1.0, 2.6)


def test_a_run_that_leaves_its_path_by_more_than_its_clearance_warns():
    # A line, a quarter circle of 0.3 m and a line, in an empty field: the diffbot keeps
    # within a few millimetres of them, more than half a millimetre of clearance.
    arc = Arc((1.0, 0.3), 0.3, -math.pi / 2, math.pi / 2)
    trajectory = Trajectory([Line((0.0, 0.0), (1.0, 0.0)), arc, Line(arc.end, (1.3, 1.3))])
    plain = _scenario([], goal=trajectory.end)
    tight = dataclasses.replace(plain, planner=dataclasses.replace(plain.planner, clearance=5e-4))
    result = run(tight, plan=trajectory)
    assert result.status == "arrived" and result.max_cross_track_error > 5e-4
    (warning,) = [w for w in result.warnings if w.startswith("cross-track")]
    assert f"left its path by {1000 * result.max_cross_track_error:.0f} mm at t = " in warning
    assert "beyond planner.clearance 0.5 mm" in warning
    # Within its 30 mm, the same run does not warn of it.
    assert result.max_cross_track_error < plain.planner.clearance
    assert not any(w.startswith("cross-track") for w in run(plain, plan=trajectory).warnings)
