"""The bounds of the drive model, each worked out again here from the equations of
`sim.core.drive`'s docstring on robots of round figures, or found by a bisection of its own."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.core.drive import JOIN_DEVIATION, WHEEL_SPEED_HEADROOM, DriveModel, largest_feasible
from sim.core.robot import GRAVITY, GROUND_FRICTION, ROBOT_MODELS, load_robot_geometry

G = GRAVITY

#: A two-wheeled robot on a caster 0.1 m behind the axle, its centre of mass 0.02 m behind.
TWO = DriveModel(
    wheel_radius=0.1, half_track=0.2, mass=10.0, yaw_inertia=0.5, wheel_inertia=0.01,
    rim_speed=2.0, torque_limit=3.0, stall_torque=4.0, no_load_speed=25.0, friction=0.8,
    com_height=0.15, com_offset=-0.02, front_support=math.nan, rear_support=-0.1,
    headroom=0.9,
)  # fmt: skip
#: A skid-steer robot, 0.3 m between its axles, on no supports.
SKID = dataclasses.replace(
    TWO, com_offset=0.0, rear_support=math.nan, skid_factor=1.5, wheelbase=0.3,
    scrub_torque=0.4, scrub_share=0.3,
)  # fmt: skip


#: A robot that tips before it slides: its inner wheel's load reaches 0 within the grip.
TALL = dataclasses.replace(TWO, com_height=0.3)


def _share(model, a=0.0):
    """s(a) by the lever rule, from the docstring."""
    x = model.com_offset - a * model.com_height / (G * model.headroom)
    if abs(x) <= model.wheelbase / 2:
        return 1.0
    support = model.rear_support if x < 0 else model.front_support
    if math.isnan(support):
        return 0.0
    return float(np.clip(1 - x / support, 0, 1))


def _line(model, omega):
    return min(
        model.torque_limit, max(0.0, model.stall_torque * (1 - abs(omega) / model.no_load_speed))
    )


def _budgets(model, v, kappa, a=0.0):
    """B_j = μ N_j sqrt(1 - (a_y / (μ g s))²), less the scrub's share on a turn."""
    s = _share(model, a)
    mu = model.friction
    ay = v * v * kappa
    if mu * G * s <= 0 or abs(ay) >= mu * G * s:
        return 0.0, 0.0
    keep = math.sqrt(1 - (ay / (mu * G * s)) ** 2) * (1 - (model.scrub_share if kappa else 0))
    out = []
    for sigma in (-1, 1):
        n = model.mass * G * s / 2 + sigma * model.mass * ay * model.com_height / (
            2 * model.half_track
        )
        out.append(mu * max(0.0, n) * keep)
    return tuple(out)


def _largest(feasible, high, steps=80):
    """The largest value in [0, high] where `feasible` holds, by bisection (0 if none)."""
    if feasible(high):
        return high
    if not feasible(0.0):
        return 0.0
    low = 0.0
    for _ in range(steps):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if feasible(middle) else (low, middle)
    return low


def _wheel_torques_fit(model, v, kappa, a):
    """Whether each wheel's torque a c_j, plus the scrub its side pushes (outer) or holds
    back (inner), lies within its motor's limits at its speed."""
    r, b, chi = model.wheel_radius, model.half_track, model.skid_factor
    scrub = model.scrub_torque if kappa else 0.0
    for sigma in (-1, 1):
        u = v * (1 + sigma * chi * b * kappa)
        c = (
            r * (model.mass + sigma * model.yaw_inertia * kappa / b) / 2
            + model.wheel_inertia * (1 + sigma * chi * b * kappa) / r
        )
        outer = sigma * (1 if kappa > 0 else -1)
        torque = a * c + outer * scrub  # in the wheel's forward sense
        along = torque if u >= 0 else -torque  # in its direction of turning
        if along > _line(model, u / r) + 1e-12 or along < -model.torque_limit - 1e-12:
            return False
    return True


def test_the_line_torque_is_the_torque_speed_line_within_the_limit():
    assert TWO.line_torque(0.0) == 3.0  # stall 4 N m, held to 3
    assert TWO.line_torque(6.25) == pytest.approx(3.0)  # the line crosses 3 N m here
    assert TWO.line_torque(12.5) == pytest.approx(2.0)
    assert TWO.line_torque(-12.5) == pytest.approx(2.0)
    assert TWO.line_torque(25.0) == 0.0 and TWO.line_torque(30.0) == 0.0


@pytest.mark.parametrize("a", [0.0, 0.5, 1.0, -0.5, -1.0, -1.2, -2.0, 3.0, 8.0])
def test_the_load_share_follows_the_lever_rule(a):
    assert TWO.load_share(a) == pytest.approx(_share(TWO, a), abs=1e-12)
    assert SKID.load_share(a) == pytest.approx(_share(SKID, a), abs=1e-12)


def test_the_load_share_at_its_edges():
    assert TWO.load_share() == pytest.approx(0.8)
    # The weight's line on the axle (a = -0.02 g h / z): all of it on the wheels.
    on_axle = -0.02 * G * 0.9 / 0.15
    assert TWO.load_share(on_axle + 1e-6) == pytest.approx(1.0)
    assert TWO.load_share(on_axle - 1e-6) == 0.0  # ahead of the axle, no support: tips
    # Back past the caster: nothing on the wheels.
    behind = (-0.02 + 0.1) * G * 0.9 / 0.15
    assert TWO.load_share(behind + 1e-6) == 0.0
    assert TWO.load_share(behind - 1e-3) == pytest.approx(1e-3 * 0.15 / (G * 0.9) / 0.1)
    # A skid-steer robot keeps it all within half its wheelbase either way.
    edge = 0.15 * G * 0.9 / 0.15
    assert SKID.load_share(edge - 1e-9) == SKID.load_share(-edge + 1e-9) == 1.0
    assert SKID.load_share(edge + 1e-6) == SKID.load_share(-edge - 1e-6) == 0.0
    front = dataclasses.replace(TWO, com_offset=0.02, front_support=0.1, rear_support=math.nan)
    assert front.load_share() == pytest.approx(0.8)
    assert front.load_share(1.0) == pytest.approx(1 - (0.02 - 0.15 / (G * 0.9)) / 0.1)


def test_grip_tip_and_the_lateral_acceleration():
    assert TWO.grip == pytest.approx(0.8 * G * 0.8)
    assert TWO.tip == pytest.approx(0.9 * G * 0.8 * 0.2 / 0.15)
    assert TWO.lateral_acceleration == pytest.approx(min(0.8 * G * 0.8, 0.9 * G * 0.8 * 0.2 / 0.15))
    assert not TWO.tips_first
    tall = dataclasses.replace(TWO, com_height=0.25)  # tip 0.9 g 0.8 0.8 < grip 0.8 g 0.8
    assert tall.tips_first and tall.lateral_acceleration == pytest.approx(tall.tip)
    assert tall.tip == pytest.approx(0.9 * G * tall.load_share() * 0.2 / 0.25)
    flat = dataclasses.replace(TWO, com_height=0.0)
    assert flat.tip == math.inf and flat.lateral_acceleration == flat.grip


def test_the_turn_half_track_and_the_yaw_lever():
    assert TWO.turn_half_track == 0.2 and SKID.turn_half_track == pytest.approx(0.3)
    assert TWO.yaw_lever == pytest.approx(0.1 * 0.5 / 0.4 + 0.01 * 0.2 / 0.1)
    assert SKID.yaw_lever == pytest.approx(0.1 * 0.5 / 0.4 + 0.01 * 0.3 / 0.1)


def test_the_rim_and_lateral_limits():
    kappa = np.array([0.0, 1.0, -1.0, 4.0])
    np.testing.assert_allclose(TWO.rim_limit(kappa), 2.0 / (1 + 0.2 * np.abs(kappa)))
    np.testing.assert_allclose(SKID.rim_limit(kappa), 2.0 / (1 + 0.3 * np.abs(kappa)))
    lateral = TWO.lateral_limit(kappa)
    assert lateral[0] == math.inf
    np.testing.assert_allclose(lateral[1:], np.sqrt(TWO.lateral_acceleration / np.abs(kappa[1:])))


@settings(max_examples=60, deadline=None)
@given(
    v=st.floats(0.0, 2.0), kappa=st.floats(-5.0, 5.0), a=st.floats(-1.0, 1.0),
    skid=st.booleans(),
)  # fmt: skip
def test_the_traction_budgets_are_the_friction_circles_left(v, kappa, a, skid):
    model = SKID if skid else TWO
    got = model.traction_budgets(v, kappa, a)
    want = _budgets(model, v, kappa, a)
    assert got == pytest.approx(want, rel=1e-9, abs=1e-12)
    # Mirrored (the other turn), the two wheels swap.
    assert model.traction_budgets(v, -kappa, a) == pytest.approx(got[::-1], rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("share", [0.5, 0.8, 0.83, 0.84, 0.9, 0.99])
def test_the_inner_wheel_of_a_tall_robot_has_no_budget_once_unloaded(share):
    # Lateral acceleration a share of the grip: the inner wheel unloads at b / (z mu) = 0.833.
    grip = TALL.friction * G * TALL.load_share()
    kappa = share * grip  # at 1 m/s
    inner, outer = TALL.traction_budgets(1.0, kappa)
    assert (inner, outer) == pytest.approx(_budgets(TALL, 1.0, kappa), rel=1e-9, abs=1e-12)
    tipping = share > 0.2 / (0.3 * 0.8)  # a_y > g s b / z, as a share of mu g s
    assert (inner == 0.0) == tipping
    assert TALL.traction_budgets(1.0, -kappa) == pytest.approx((outer, inner), rel=1e-9)


def test_the_traction_budgets_at_the_edge_of_the_grip():
    grip = TWO.friction * G * TWO.load_share()
    v = 1.0
    kappa = grip / v**2
    assert TWO.traction_budgets(v, kappa * (1 - 1e-9)) != (0.0, 0.0)
    assert TWO.traction_budgets(v, kappa) == (0.0, 0.0)
    tipped = TWO.traction_budgets(0.5, 0.0, -2.0)  # braking hard enough to tip: no load
    assert tipped == (0.0, 0.0)
    # On a line, each wheel's budget is μ m g s / 2, the scrub's share spent only turning.
    line = SKID.traction_budgets(1.0, 0.0)
    assert line == pytest.approx((0.8 * 10 * G / 2,) * 2)
    assert SKID.traction_budgets(0.0, 1e-9) == pytest.approx((0.8 * 10 * G / 2 * 0.7,) * 2)


@settings(max_examples=60, deadline=None)
@given(
    v=st.floats(0.0, 2.5), kappa=st.floats(-6.0, 6.0), braking=st.booleans(),
    skid=st.booleans(),
)  # fmt: skip
def test_the_torque_acceleration_is_the_largest_the_motors_give(v, kappa, braking, skid):
    model = SKID if skid else TWO
    sign = -1.0 if braking else 1.0
    got = model.torque_acceleration(v, kappa, braking=braking)
    want = _largest(lambda a: _wheel_torques_fit(model, v, kappa, sign * a), 1e3)
    assert got == pytest.approx(want, rel=1e-7, abs=1e-9)
    # The mirrored turn needs the same.
    mirrored = model.torque_acceleration(v, -kappa, braking=braking)
    assert mirrored == pytest.approx(got, rel=1e-9, abs=1e-12)


def test_the_torque_acceleration_at_rest_on_a_line():
    c = 0.1 * 10 / 2 + 0.01 / 0.1  # per wheel: r m / 2 + J / r
    assert TWO.torque_acceleration(0.0, 0.0) == pytest.approx(3.0 / c)
    assert TWO.torque_acceleration(0.0, 0.0, braking=True) == pytest.approx(3.0 / c)
    # At 2 m/s the wheels spin at 20 rad/s, where the line gives 4 (1 - 20 / 25) = 0.8 N m.
    assert TWO.torque_acceleration(2.0, 0.0) == pytest.approx(0.8 / c)
    assert TWO.torque_acceleration(2.0, 0.0, braking=True) == pytest.approx(3.0 / c)
    # The inner wheel runs backwards past a curvature of 1 / b: its motor brakes, pushing.
    assert TWO.torque_acceleration(1.0, 8.0) == pytest.approx(
        _largest(lambda a: _wheel_torques_fit(TWO, 1.0, 8.0, a), 1e3), rel=1e-7
    )


def test_a_scrub_beyond_the_motors_leaves_no_acceleration():
    # The outer side's line at 0.4 N m of scrub: 4 (1 - w / 25) = 0.4 at w = 22.5 rad/s.
    rim = 22.5 * 0.1
    kappa = 1.0
    v = rim / (1 + 0.3 * kappa)
    assert SKID.torque_acceleration(v * (1 - 1e-6), kappa) > 0
    assert SKID.torque_acceleration(v * (1 + 1e-6), kappa) == 0.0
    held = dataclasses.replace(SKID, scrub_torque=3.0 + 1e-9)
    assert held.torque_acceleration(0.0, 1.0) == 0.0
    assert dataclasses.replace(SKID, scrub_torque=3.0).torque_acceleration(0.0, 1.0) >= 0.0


def test_the_scrub_rim_speed_and_limit():
    assert TWO.scrub_rim_speed == math.inf
    assert SKID.scrub_rim_speed == pytest.approx(0.1 * 25 * (1 - 0.4 / 4.0))
    assert dataclasses.replace(SKID, scrub_torque=3.0).scrub_rim_speed == 0.0
    below = dataclasses.replace(SKID, scrub_torque=3.0 - 1e-9).scrub_rim_speed
    assert below == pytest.approx(0.1 * 25 * (1 - 3.0 / 4.0))
    kappa = np.array([0.0, 2.0, -2.0])
    limit = SKID.scrub_limit(kappa)
    assert limit[0] == math.inf
    np.testing.assert_allclose(limit[1:], SKID.scrub_rim_speed / (1 + 0.3 * 2.0))
    assert (TWO.scrub_limit(kappa) == math.inf).all()


@pytest.mark.parametrize(("v", "kappa"), [(0.0, 0.0), (1.0, 0.0), (0.5, 2.0), (1.0, -1.5)])
@pytest.mark.parametrize("skid", [False, True])
def test_the_traction_acceleration_is_the_largest_the_grip_holds(v, kappa, skid):
    model = SKID if skid else TWO
    forces = [abs(0.5 * (model.mass + s * model.yaw_inertia * kappa / model.half_track))
              for s in (-1, 1)]  # fmt: skip
    for braking in (False, True):
        sign = -1.0 if braking else 1.0

        def grips(a, sign=sign):
            budgets = _budgets(model, v, kappa, sign * a)
            return all(a * f <= b for f, b in zip(forces, budgets, strict=True))

        want = _largest(grips, model.friction * G)
        got = model.traction_acceleration(v, kappa, braking=braking)
        assert got == pytest.approx(want, rel=1e-8, abs=1e-8)
        assert model.traction_acceleration(v, kappa, braking=braking, cap=want * 0.99) == math.inf
        capped = model.traction_acceleration(v, kappa, braking=braking, cap=want * 1.01)
        assert capped == pytest.approx(want, rel=1e-8, abs=1e-8)


def test_the_traction_acceleration_on_a_line_solves_the_lever_rule():
    # On a line a <= μ g s(a), with s(a) = 1 - (x_c - a z / (g h)) / x_k: a = μ g (1 - x_c /
    # x_k) / (1 - μ z / (h x_k)), for a caster behind the axle.
    mu, z, h, xc, xk = 0.8, 0.15, 0.9, -0.02, -0.1
    closed = mu * G * (1 - xc / xk) / (1 - mu * z / (h * xk))
    assert TWO.traction_acceleration(0.5, 0.0) == pytest.approx(closed, rel=1e-8)


def test_the_join_ramp_is_the_clothoid_of_the_deviation_budget():
    assert DriveModel.join_ramp(0.0, 2.0) == pytest.approx(math.sqrt(24 * JOIN_DEVIATION / 2.0))
    assert DriveModel.join_ramp(1.0, -1.0, 0.01) == pytest.approx(math.sqrt(24 * 0.01 / 2.0))
    assert DriveModel.join_ramp(1.5, 1.5) == 0.0


@pytest.mark.parametrize(
    ("before", "after"), [(0.0, 2.5), (2.5, 0.0), (2.5, -2.5), (-1.0, 3.0), (0.0, -0.5)]
)
@pytest.mark.parametrize("skid", [False, True])
def test_the_join_limit_is_the_speed_the_yaw_at_the_step_allows(before, after, skid):
    model = SKID if skid else TWO
    ramp = math.sqrt(24 * JOIN_DEVIATION / abs(after - before))
    r, chi_b = model.wheel_radius, model.turn_half_track
    up = 1.0 if after > before else -1.0
    fastest = max(abs(1 + up * chi_b * before), abs(1 + up * chi_b * after)) / r
    lever = r * model.yaw_inertia / (2 * model.half_track) + model.wheel_inertia * chi_b / r

    def feasible(v):
        yaw = abs(after - before) / ramp * v * v
        torque = min(_line(model, v * fastest), model.torque_limit) - model.scrub_torque
        grip = min(_budgets(model, v, max(abs(before), abs(after))))
        return yaw * lever <= torque and yaw * model.yaw_inertia / (2 * model.half_track) <= grip

    want = _largest(feasible, model.rim_speed)
    assert model.join_limit(before, after) == pytest.approx(want, rel=1e-9)
    assert model.join_limit(before, after, ramp) == pytest.approx(want, rel=1e-9)
    assert model.join_limit(before, after, 4 * ramp) >= want


def test_the_join_limit_without_a_step_or_a_ramp():
    assert TWO.join_limit(1.0, 1.0) == math.inf
    assert TWO.join_limit(0.0, 1.0, 0.0) == 0.0
    # A long ramp turns within every limit: the rims' speed.
    assert TWO.join_limit(0.0, 1e-6) == 2.0


def test_the_yaw_acceleration_in_place_and_on_the_move():
    lever = 0.1 * 0.5 / 0.4 + 0.01 * 0.2 / 0.1
    assert TWO.yaw_acceleration() == pytest.approx(3.0 / lever)
    assert TWO.yaw_acceleration(2.0) == pytest.approx(4 * (1 - 20 / 25) / lever)
    assert TWO.yaw_acceleration(3.0) == 0.0
    skid_lever = 0.1 * 0.5 / 0.4 + 0.01 * 0.3 / 0.1
    assert SKID.yaw_acceleration() == pytest.approx((3.0 - 0.4) / skid_lever)
    assert SKID.yaw_acceleration(1.0) == pytest.approx((4 * (1 - 10 / 25) - 0.4) / skid_lever)
    assert SKID.yaw_acceleration(2.4) == 0.0  # the line's 0.16 N m does not even scrub


@pytest.mark.parametrize("name", sorted(ROBOT_MODELS))
def test_the_model_takes_its_figures_from_the_geometry_with_the_headroom(name):
    geometry = load_robot_geometry(ROBOT_MODELS[name])
    for h in (WHEEL_SPEED_HEADROOM, 1.0, 0.5):
        model = DriveModel.of(geometry, h) if h != WHEEL_SPEED_HEADROOM else DriveModel.of(geometry)
        assert model.headroom == h
        assert model.rim_speed == pytest.approx(
            h * geometry.max_wheel_speed * geometry.wheel_radius
        )
        # A skid-steer robot's side drives its two wheels.
        wheels = geometry.wheels_per_side
        assert model.torque_limit == pytest.approx(h * wheels * geometry.motor_force)
        assert model.stall_torque == pytest.approx(h * wheels * geometry.stall_torque)
        assert model.friction == pytest.approx(h * GROUND_FRICTION)
        assert model.half_track == geometry.track_width / 2
        assert model.no_load_speed == geometry.no_load_speed
        assert model.wheel_inertia == wheels * geometry.wheel_inertia
        assert (model.com_height, model.com_offset) == (geometry.com_height, geometry.com_offset)
        front = [x for x in geometry.supports if x > 0]
        rear = [x for x in geometry.supports if x < 0]
        assert (
            model.front_support == pytest.approx(sum(front) / len(front))
            if front
            else (math.isnan(model.front_support))
        )
        assert (
            model.rear_support == pytest.approx(sum(rear) / len(rear))
            if rear
            else (math.isnan(model.rear_support))
        )
        assert (model.skid_factor, model.wheelbase) == (geometry.skid_factor, geometry.wheelbase)
        assert (model.skid_factor == 1.0) == (model.scrub_torque == 0.0) == (wheels == 1)


def test_a_support_on_the_axle_is_neither_ahead_nor_behind():
    geometry = dataclasses.replace(load_robot_geometry(), supports=(0.0, 0.1, -0.2, -0.4))
    model = DriveModel.of(geometry)
    assert model.front_support == pytest.approx(0.1)
    assert model.rear_support == pytest.approx(-0.3)


def test_a_skid_steer_geometry_gives_its_scrub():
    from sim.core.robot import LinkFriction

    jackal = load_robot_geometry(ROBOT_MODELS["jackal"])
    grip = tuple(LinkFriction(link, 0.5, 0.0, 0.0) for link in jackal.wheel_links)
    geometry = dataclasses.replace(
        jackal, wheelbase=0.3, left_wheel_joints=("a", "b"), right_wheel_joints=("c", "d"),
        friction=grip,
    )  # fmt: skip
    model = DriveModel.of(geometry)
    ratio = 0.3 / 0.37559
    share = ratio / math.sqrt(1 + ratio**2)
    assert model.scrub_share == pytest.approx(share)
    weight = geometry.mass * G * geometry.drive_load_share
    mu = GROUND_FRICTION * 0.5
    assert model.friction == pytest.approx(0.9 * mu)
    assert model.scrub_torque == pytest.approx(share * geometry.wheel_radius * mu * weight / 2)
    assert model.skid_factor == pytest.approx(1 + ratio**2)
    assert model.torque_limit == pytest.approx(0.9 * 2 * geometry.motor_force)
    assert model.stall_torque == pytest.approx(0.9 * 2 * geometry.stall_torque)
    assert model.wheel_inertia == pytest.approx(2 * geometry.wheel_inertia)


@pytest.mark.parametrize("headroom", [0.0, -0.5, 1.0 + 1e-9, 2.0])
def test_a_headroom_outside_zero_to_one_is_refused(headroom):
    with pytest.raises(ValueError, match=r"headroom: must be in \(0, 1\]"):
        DriveModel.of(load_robot_geometry(), headroom)


def test_the_largest_feasible_value_is_where_it_first_fails():
    def below(limit):
        return lambda value: value <= limit

    assert largest_feasible(below(0.3), 1.0) == pytest.approx(0.3, abs=2**-30)
    assert largest_feasible(below(2.0), 1.0) == 1.0
    assert largest_feasible(below(-1.0), 1.0) == 0.0
    # Failing between 0.3 and 0.7 and holding again beyond: one cell takes the top, which
    # holds; ten cells find the first failure.
    gap = lambda value: value <= 0.3 or value >= 0.7  # noqa: E731
    assert largest_feasible(gap, 1.0) == 1.0
    assert largest_feasible(gap, 1.0, cells=10) == pytest.approx(0.3, abs=1e-8)
    assert largest_feasible(below(0.35), 1.0, cells=10) == pytest.approx(0.35, abs=1e-8)
