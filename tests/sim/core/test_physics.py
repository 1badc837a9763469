"""What the physics decides: arrival from the robot's settled state, every touch a contact,
motors on their torque-speed lines, wheel slip, and the bundled robots on real worlds."""

from __future__ import annotations

import dataclasses
import itertools
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import networkx as nx
import pytest

from planner import Arc, Line, Plan, PlanStatus, SearchTree, Trajectory
from sim.core.drive import LIMIT_NAMES
from sim.core.robot import DEFAULT_URDF, ROBOT_MODELS, load_robot_geometry
from sim.core.runner import RunStatus, run
from sim.core.scenario import load_scenario, parse_scenario
from tests import PAPER, ROOT, StepLog

HERE = Path(__file__).parent
FOOTPRINT = load_robot_geometry().footprint_radius


def _scenario(obstacles=(), *, goal=(2.0, 0.0), timestep=1 / 240, urdf=None, **robot):
    data = {
        "name": "physics",
        "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": 0.8, "accel": 1.0, **robot},
        "goal": {"position": list(goal), "tolerance": 0.05},
        "planner": {"method": "exact", "clearance": 0.0},
        "obstacles": [{"center": list(c), "radius": r} for c, r in obstacles],
        "sim": {"timestep": timestep, "max_time": 20.0},
    }
    if urdf is not None:
        data["robot"]["urdf"] = str(urdf)
    return parse_scenario(data, "physics.toml")


def _line(scenario, end=None) -> Plan:
    """The straight line from start to `end` (default the goal), driven whatever is in the way."""
    problem = scenario.problem(0.0)
    trajectory = Trajectory([Line(scenario.robot.start, end or scenario.goal.position)])
    return Plan("line", PlanStatus.FOUND, problem, trajectory, SearchTree(nx.DiGraph(), 1), 0.0)


def _variant(tmp_path, name: str, *, torque: float | None = None, mass_scale: float = 1.0):
    """The bundled diffbot with both motors' stall torque and torque limit set to `torque`
    [N m], and every mass and inertia times `mass_scale`."""
    tree = ET.parse(DEFAULT_URDF)
    for joint in tree.getroot().iter("joint"):
        if torque is not None and joint.find("motor") is not None:
            joint.find("limit").set("effort", repr(torque))
            joint.find("motor").set("stall_torque", repr(torque))
    for inertial in tree.getroot().iter("inertial"):
        mass = inertial.find("mass")
        mass.set("value", repr(float(mass.get("value")) * mass_scale))
        inertia = inertial.find("inertia")
        for key, value in inertia.attrib.items():
            inertia.set(key, repr(float(value) * mass_scale))
    path = tmp_path / f"{name}.urdf"
    tree.write(path)
    return path


def _arrival(scenario) -> float:
    result = run(scenario, plan=_line(scenario))
    assert result.status == "arrived", result.to_json()
    return result.arrival_time


# At 3 m/s² the diffbot's 0.97 kg needs 0.048 N m per wheel to brake on time.
STRONG_DEMAND = {"accel": 3.0}


def test_a_weaker_motor_arrives_later(tmp_path):
    times = [
        _arrival(_scenario(urdf=_variant(tmp_path, f"t{torque}", torque=torque), **STRONG_DEMAND))
        for torque in (0.5, 0.04, 0.03, 0.025)
    ]
    assert times == sorted(times) and len(set(times)) == len(times), times


def test_a_heavier_robot_arrives_later(tmp_path):
    times = [
        _arrival(
            _scenario(urdf=_variant(tmp_path, f"m{k}", torque=0.1, mass_scale=k), **STRONG_DEMAND)
        )
        for k in (1.0, 2.0, 3.0)
    ]
    assert times == sorted(times) and len(set(times)) == len(times), times


def test_a_dragging_caster_costs_time(tmp_path):
    # 0.1 N m motors: the caster's drag at friction 1.0 (about 2.9 N) is more than their
    # torque-speed line gives at cruise.
    rolling = _variant(tmp_path, "rolling", torque=0.1)
    text = rolling.read_text()
    caster = '<lateral_friction value="0.01"'
    assert text.count(caster) == 1
    dragging = tmp_path / "dragging.urdf"
    dragging.write_text(text.replace(caster, '<lateral_friction value="1.0"'))
    assert _arrival(_scenario(urdf=dragging)) > _arrival(_scenario(urdf=rolling)) + 0.1


def test_a_robot_still_moving_inside_the_tolerance_has_not_arrived(tmp_path):
    scenario = _scenario(urdf=_variant(tmp_path, "weak", torque=0.03))
    log = StepLog()
    result = run(scenario, plan=_line(scenario), observers=[log])
    seen = [
        (o.time, math.dist(o.state.position, (2.0, 0.0)), o.state.speed, o.state.yaw_rate)
        for o, _ in log.steps
    ]
    assert result.status == "arrived"
    first_inside = next(row for row in seen if row[1] <= 0.05)
    # It enters the tolerance still driving, and is reported arrived only once settled.
    assert first_inside[2] > 0.05
    assert result.arrival_time > first_inside[0] + 0.1
    for t, distance, speed, yaw_rate in seen:
        if t >= result.arrival_time:
            assert distance <= 0.05 and speed <= 0.01 and abs(yaw_rate) <= 0.05


def test_an_early_robot_arrives_before_the_ideal_time():
    # A tolerance of 0.3 m: the robot is inside it, braking, well before the reference stops,
    # and a loose settle speed lets it count as settled there.
    data = _scenario().goal
    scenario = _scenario()
    scenario = dataclasses.replace(
        scenario, goal=dataclasses.replace(data, tolerance=0.3, settle_speed=0.5)
    )
    result = run(scenario, plan=_line(scenario))
    assert result.status == "arrived"
    assert result.arrival_time < result.ideal_time - 0.2


@pytest.mark.parametrize("timestep", [1 / 240, 1 / 60])
def test_a_graze_half_a_millimetre_deep_is_a_contact(timestep):
    radius = 0.05
    # A pole whose surface reaches 0.5 mm into the footprint's path.
    pole = ((1.0, FOOTPRINT + radius - 0.0005), radius)
    scenario = _scenario([pole], timestep=timestep)
    result = run(scenario, plan=_line(scenario), check=False)  # the check would refuse it
    assert result.status == "collided"
    assert [contact.obstacle for contact in result.contacts] == [0]
    contact = result.contacts[0]
    assert math.dist(contact.point[:2], pole[0]) == pytest.approx(radius, abs=2e-3)
    assert 0.8 < contact.point[0] < 1.2


def test_a_pole_half_a_millimetre_off_the_path_is_a_contact():
    radius = 0.05
    pole = ((1.0, FOOTPRINT + radius + 0.0005), radius)
    scenario = _scenario([pole])
    result = run(scenario, plan=_line(scenario))
    assert result.status == "collided" and len(result.contacts) == 1
    assert result.contacts[0].peak_penetration == 0.0 and result.min_clearance > 0


def test_one_graze_is_one_episode():
    radius = 0.05
    pole = ((1.0, FOOTPRINT + radius), radius)  # clearance exactly 0
    scenario = _scenario([pole])
    result = run(scenario, plan=_line(scenario), stop_on_contact=False)
    assert result.status == "collided"
    assert len(result.contacts) == 1
    episode = result.contacts[0]
    assert episode.obstacle == 0 and episode.impulse >= 0 and episode.peak_penetration >= 0


def test_two_poles_touched_apart_are_two_episodes():
    radius = 0.05
    offset = FOOTPRINT + radius - 0.0005
    poles = [((0.7, offset), radius), ((1.4, offset), radius)]
    scenario = _scenario(poles)
    result = run(scenario, plan=_line(scenario), stop_on_contact=False, check=False)
    assert [contact.obstacle for contact in result.contacts] == [0, 1]
    assert result.contacts[1].time - result.contacts[0].time == pytest.approx(0.7 / 0.8, rel=0.1)


def test_wheel_slip_on_a_straight_line_is_below_half_a_percent():
    scenario = _scenario(goal=(3.0, 0.0))
    result = run(scenario, plan=_line(scenario))
    assert result.status == "arrived"
    assert 0 <= result.wheel_slip < 0.005
    assert result.max_lag < 0.01 and result.max_overspeed < 0.05


@pytest.mark.parametrize("model", ["turtlebot3_burger", "jackal"])
@pytest.mark.parametrize("path", sorted(PAPER.glob("*.toml")), ids=lambda path: path.stem)
def test_every_bundled_robot_drives_every_paper_scenario_clean(path, model):
    scenario = load_scenario(path)
    robot = dataclasses.replace(scenario.robot, model=model, urdf=ROBOT_MODELS[model])
    result = run(dataclasses.replace(scenario, robot=robot))
    assert result.status == "arrived", result.to_json()
    assert result.contacts == () and result.min_clearance > 0
    assert result.cruise_speed <= scenario.robot.speed


def test_the_jackal_drives_a_barn_world_at_two_metres_per_second():
    scenario = load_scenario(HERE / "barn_world_0.toml")
    assert scenario.robot.model == "jackal" and scenario.robot.speed == 2.0
    assert len(scenario.obstacles) > 200
    result = run(scenario)
    assert result.status == RunStatus.ARRIVED, result.to_json()
    assert result.contacts == () and result.min_clearance > 0
    assert result.cruise_speed == 2.0
    # It drives as fast as its profile says it can, on its path.
    assert result.arrival_time <= 1.03 * result.ideal_time
    assert result.max_cross_track_error < scenario.planner.clearance
    # Slower than 2 m/s only where a named limit of the robot holds it back.
    limits = {warning.split(":")[0] for warning in result.warnings}
    assert limits and limits <= set(LIMIT_NAMES)


def _s_curve(radius: float, straight: float = 2.0) -> Trajectory:
    """A line, a left and a right quarter circle of `radius` [m], and a line: G1, with
    curvature steps of 1 / radius, 2 / radius and 1 / radius."""
    first = Line((0.0, 0.0), (straight, 0.0))
    left = Arc((straight, radius), radius, -math.pi / 2, math.pi / 2)
    right = Arc((straight + 2 * radius, radius), radius, math.pi, -math.pi / 2)
    end = right.end
    return Trajectory([first, left, right, Line(end, (end[0] + straight, end[1]))])


@pytest.mark.parametrize("urdf", ["jackal_2wd.urdf", None], ids=["two-wheel", "four-wheel"])
def test_the_jackal_drives_an_s_curve_at_its_top_speed_on_its_path(urdf):
    # The bundled Jackal skid-steers on four wheels, on the rims and the heading of its
    # steady turn; the two-wheel one is its model at mid-wheelbase.
    trajectory = _s_curve(0.5)
    assert trajectory.is_g1()
    robot = {"start": [0.0, 0.0], "heading": 0.0, "speed": 2.0, "model": "jackal"}
    if urdf is not None:
        robot["urdf"] = str(ROOT / "benchmarks" / urdf)
    data = {
        "name": "s-curve",
        "robot": robot,
        "goal": {"position": list(trajectory.end), "tolerance": 0.05},
        "sim": {"max_time": 30.0},
    }
    scenario = parse_scenario(data, "s-curve.toml")
    result = run(scenario, plan=trajectory)
    assert result.status == "arrived", result.to_json()
    # The cross-track error, from the robot's own poses against the planned arcs: within
    # the 30 mm asked for, and within the planner's clearance, which warns beyond it.
    assert result.max_cross_track_error < 0.03
    assert not any(warning.startswith("cross-track") for warning in result.warnings)
    assert result.arrival_time <= 1.03 * result.ideal_time
    assert result.driven_length == pytest.approx(trajectory.length, rel=0.01)


def test_corners_are_driven_stop_turn_go_on_time():
    # Three sides of a square, driven as stop, turn in place, go at each corner.
    corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    trajectory = Trajectory([Line(a, b) for a, b in itertools.pairwise(corners)])
    scenario = _scenario(goal=corners[-1])
    result = run(scenario, plan=trajectory, corners="stop-and-turn")
    assert result.status == "arrived", result.to_json()
    assert result.corners == "stop-and-turn"
    assert abs(result.arrival_time - result.ideal_time) <= 0.03 * result.ideal_time
    assert result.max_cross_track_error < 0.005
    assert result.driven_length == pytest.approx(3.0, rel=0.01)
