"""DWA's costmap numbers: costmap_2d's inflation formula at its edges, the padded footprint,
its outline and inscribed radius, the grid's cells and costs, the planning graph, the
velocity samples and the wheel speeds, each against a closed form or a plain loop."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim.core.dwa import (
    DWA,
    INSCRIBED,
    LETHAL,
    DWANavigator,
    _Grid,
    _grid_graph,
    _inscribed,
    _outline,
    _padded,
    footprint_cost,
    inflation_cost,
)
from sim.core.scenario import parse_scenario


def _costmap_2d(distance: float, inscribed: float, scaling: float, radius: float) -> int:
    """costmap_2d's InflationLayer::computeCost, for one cell."""
    if distance <= 0:
        return 254
    if distance <= inscribed:
        return 253
    if distance > radius:
        return 0
    return math.floor(252 * math.exp(-scaling * (distance - inscribed)))


@pytest.mark.parametrize(("scaling", "radius", "inscribed"), [(10.0, 0.3, 0.265), (3.0, 0.8, 0.2)])
def test_inflation_is_costmap_2ds_cost_at_and_around_each_edge(scaling, radius, inscribed):
    config = dataclasses.replace(DWA, cost_scaling_factor=scaling, inflation_radius=radius)
    eps = 1e-9
    distance = [-0.1, 0.0, eps, inscribed - eps, inscribed, inscribed + 1e-6, 0.5 * (inscribed
                + radius), radius - eps, radius, radius + eps, radius + 1.0, math.inf]  # fmt: skip
    want = [_costmap_2d(d, inscribed, scaling, radius) for d in distance]
    got = inflation_cost(np.array(distance), inscribed, config)
    assert got.tolist() == want
    assert got.dtype == np.int64
    # Just beyond the inscribed radius the cost starts at 252 and falls at once below it.
    assert want[5] == 251 and want[8] > 0 and want[9] == 0


def test_a_footprint_is_padded_outwards_corner_by_corner():
    square = np.array([[-0.21, -0.165], [-0.21, 0.165], [0.21, 0.165], [0.21, -0.165]])
    np.testing.assert_allclose(
        _padded(square, 0.1), [[-0.31, -0.265], [-0.31, 0.265], [0.31, 0.265], [0.31, -0.265]]
    )
    # A corner on an axis moves along it only.
    np.testing.assert_allclose(_padded(np.array([[0.0, 0.5], [-0.2, 0.0]]), 0.1),
                               [[0.0, 0.6], [-0.3, 0.0]])  # fmt: skip


def test_the_outline_walks_each_edge_in_steps_no_longer_than_the_spacing():
    # A 1 x 0.5 rectangle and 0.3 spacing: 4 steps of 0.25 along the long edges, 2 along
    # the short ones.
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.5], [0.0, 0.5]])
    points = _outline(corners, 0.3)
    want = [(0.25 * k, 0.0) for k in range(4)] + [(1.0, 0.25 * k) for k in range(2)]
    want += [(1.0 - 0.25 * k, 0.5) for k in range(4)] + [(0.0, 0.5 - 0.25 * k) for k in range(2)]
    np.testing.assert_allclose(points, want, atol=1e-12)


def test_an_edge_a_whole_number_of_spacings_long_takes_that_many_steps_and_a_short_one_one():
    triangle = np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 0.01]])
    points = _outline(triangle, 0.25)
    # 0.5 / 0.25 = 2 steps; 0.01 < 0.25: one step; the hypotenuse, just over 0.5: 3 steps.
    assert len(points) == 2 + 1 + 3
    np.testing.assert_allclose(points[:3], [[0.0, 0.0], [0.25, 0.0], [0.5, 0.0]], atol=1e-12)
    np.testing.assert_allclose(points[3], [0.5, 0.01], atol=1e-12)


def test_the_inscribed_radius_is_the_distance_to_the_nearest_edge():
    rectangle = np.array([[-0.31, -0.265], [-0.31, 0.265], [0.31, 0.265], [0.31, -0.265]])
    assert _inscribed(rectangle) == pytest.approx(0.265)
    # Off-centre: the right edge at x = 0.1 is nearest.
    assert _inscribed(rectangle + np.array([0.21, 0.0])) == pytest.approx(0.1)
    # A triangle with the origin inside: its hypotenuse x + y = 1 lies 1 / sqrt 2 away.
    triangle = np.array([[-0.8, -0.8], [1.8, -0.8], [-0.8, 1.8]])
    assert _inscribed(triangle) == pytest.approx(1.0 / math.sqrt(2.0))
    # Where the perpendicular foot falls off an edge, its end is the nearest point.
    sliver = np.array([[1.0, 1.0], [3.0, 1.0], [3.0, 2.0]])
    assert _inscribed(sliver) == pytest.approx(math.sqrt(2.0))


def test_a_footprint_costs_its_worst_cell_or_minus_one_if_lethal_or_off_the_grid():
    costs = np.array([[0, 10, 20], [30, 253, 5]])
    cells = np.array(
        [
            [[0, 0], [0, 1], [1, 2]],  # 10
            [[1, 1], [0, 2], [0, 0]],  # 253
            [[1, 2], [1, 2], [1, 2]],  # 5
            [[2, 0], [0, 0], [0, 0]],  # a row past the last
            [[0, 3], [0, 0], [0, 0]],  # a column past the last
            [[-1, 0], [0, 0], [0, 0]],
            [[0, -1], [0, 0], [0, 0]],
        ]
    )
    assert footprint_cost(costs, cells).tolist() == [10, 253, 5, -1, -1, -1, -1]
    costs[0, 1] = LETHAL
    assert footprint_cost(costs, cells[:1]).tolist() == [-1]
    # costmap_2d's NO_INFORMATION (255), above lethal, is refused as lethal is.
    costs[0, 1] = 255
    assert footprint_cost(costs, cells[:1]).tolist() == [-1]


def test_the_grid_covers_its_box_in_whole_cells():
    grid = _Grid((-1.0, 2.0, 0.52, 2.9), 0.1)
    # 0.9 m of rows and 1.52 m of columns: 9 and 16 cells (the last partly outside).
    assert grid.shape == (9, 16)
    points = np.array([[-1.0, 2.0], [-0.95, 2.05], [0.52, 2.0], [0.55, 2.05], [-1.01, 2.5],
                       [0.0, 2.95], [0.0, 2.8999], [0.04, 2.31]])  # fmt: skip
    cells = grid.cell(points)
    assert cells.tolist() == [[0, 0], [0, 0], [0, 15], [0, 15], [-1, -1], [-1, -1], [8, 10],
                              [3, 10]]  # fmt: skip
    np.testing.assert_allclose(grid.centre(np.array([[0, 0], [3, 10]])), [[-0.95, 2.05],
                               [0.05, 2.35]])  # fmt: skip
    assert _Grid((0.0, 0.0, 0.0, 0.0), 0.1).shape == (1, 1)


def test_marking_counts_only_the_new_cells_on_the_grid():
    grid = _Grid((0.0, 0.0, 1.0, 1.0), 0.1)
    assert grid.mark(np.array([[0.05, 0.05], [0.06, 0.04], [0.95, 0.15], [2.0, 0.5]])) == 2
    assert grid.mark(np.array([[0.01, 0.01], [0.55, 0.55]])) == 1
    assert np.argwhere(grid.marks).tolist() == [[0, 0], [1, 9], [5, 5]]


def _brute_costs(marks: np.ndarray, resolution: float, inscribed: float, config) -> np.ndarray:
    """Each cell's cost from its distance to the nearest mark, by a loop over the marks."""
    marked = np.argwhere(marks)
    rows, columns = np.indices(marks.shape)
    distance = np.full(marks.shape, np.inf)
    for r, c in marked:
        distance = np.minimum(distance, resolution * np.hypot(rows - r, columns - c))
    return np.vectorize(
        lambda d: _costmap_2d(d, inscribed, config.cost_scaling_factor, config.inflation_radius)
    )(distance)


def test_window_costs_count_the_marks_just_outside_the_window():
    grid = _Grid((0.0, 0.0, 2.0, 1.5), 0.05)
    rng = np.random.default_rng(2)
    grid.mark(rng.uniform((0.0, 0.0), (2.0, 1.5), size=(12, 2)))
    inscribed = 0.12
    everything = _brute_costs(grid.marks, 0.05, inscribed, DWA)
    for rows, columns in [(slice(0, 30), slice(0, 40)), (slice(7, 19), slice(11, 33)),
                          (slice(20, 30), slice(0, 9)), (slice(3, 4), slice(35, 40))]:  # fmt: skip
        got = grid.costs((rows, columns), inscribed, DWA)
        np.testing.assert_array_equal(got, everything[rows, columns])
    empty = _Grid((0.0, 0.0, 1.0, 1.0), 0.05)
    assert (empty.costs((slice(2, 5), slice(0, 20)), inscribed, DWA) == 0).all()


def _brute_graph(free: np.ndarray, diagonal: bool, weights) -> np.ndarray:
    rows, columns = free.shape
    matrix = np.zeros((rows * columns,) * 2)
    moves = [(0, 1), (1, 0), (0, -1), (-1, 0)]
    if diagonal:
        moves += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    for r in range(rows):
        for c in range(columns):
            for dr, dc in moves:
                rr, cc = r + dr, c + dc
                if not (0 <= rr < rows and 0 <= cc < columns) or not (free[r, c] and free[rr, cc]):
                    continue
                mean = 1.0 if weights is None else 0.5 * (weights[r, c] + weights[rr, cc])
                matrix[r * columns + c, rr * columns + cc] = math.hypot(dr, dc) * mean
    return matrix


@pytest.mark.parametrize("diagonal", [False, True])
@pytest.mark.parametrize("weighted", [False, True])
def test_the_grid_graph_links_free_neighbours_by_step_length_and_mean_weight(diagonal, weighted):
    rng = np.random.default_rng(4)
    free = rng.random((5, 7)) > 0.25
    weights = rng.uniform(1.0, 5.0, size=(5, 7)) if weighted else None
    got = _grid_graph(free, diagonal, weights).toarray()
    np.testing.assert_allclose(got, _brute_graph(free, diagonal, weights), rtol=1e-12)


def _navigator(config=DWA, goal=(6.5, 0.0)):
    scenario = parse_scenario(
        {
            "name": "open",
            "robot": {"start": [0.5, 0.0], "heading": 0.0, "model": "jackal"},
            "goal": {"position": list(goal), "tolerance": 0.3},
            "sensor": {"lidar": {"noise": 0.0}},
        },
        "open.toml",
    )
    return DWANavigator(scenario, config), scenario.robot.geometry


def _trajectory_planner_samples(config, vx, vtheta, goal_distance):
    """TrajectoryPlanner's sample order, written out: for each forward speed, straight then
    every yaw rate but the highest; then the in-place rotations faster than one step."""
    period = 1.0 / config.controller_frequency
    top = max(min(config.max_vel_x, goal_distance / config.sim_time,
                  vx + config.acc_lim_x * period), config.min_vel_x)  # fmt: skip
    low = max(config.min_vel_x, vx - config.acc_lim_x * period)
    high_w = min(config.max_vel_theta, vtheta + config.acc_lim_theta * period)
    low_w = max(config.min_vel_theta, vtheta - config.acc_lim_theta * period)
    n, m = config.vx_samples, config.vtheta_samples
    speeds = [low + (top - low) * i / (n - 1) for i in range(n)]
    rates = [low_w + (high_w - low_w) * j / (m - 1) for j in range(m)]
    rows = []
    for v in speeds:
        rows.append((v, 0.0, 0.0))
        rows += [(v, w, 0.0) for w in rates[:-1]]
    step = (high_w - low_w) / (m - 1)
    for w in rates:
        if abs(w) > step + 1e-12:
            rows.append((0.0, math.copysign(max(abs(w), config.min_in_place_vel_theta), w), 1.0))
    return np.array(rows)


@pytest.mark.parametrize(
    ("vx", "vtheta", "goal_distance", "changes"),
    [
        (0.0, 0.0, 10.0, {}),
        (0.3, 0.4, 10.0, {"acc_lim_x": 1.0, "acc_lim_theta": 4.0}),
        (0.3, -1.5, 0.5, {"acc_lim_x": 1.0, "acc_lim_theta": 4.0}),
        (0.05, 0.0, 0.1, {"acc_lim_x": 0.5, "vx_samples": 3, "vtheta_samples": 5}),
        (0.45, 1.4, 10.0, {"acc_lim_x": 2.0, "min_in_place_vel_theta": 0.9}),
    ],
)
def test_the_samples_are_trajectory_planners_in_its_order(vx, vtheta, goal_distance, changes):
    config = dataclasses.replace(DWA, **changes)
    navigator, _ = _navigator(config)
    got = navigator._samples(vx, vtheta, goal_distance)
    want = _trajectory_planner_samples(config, vx, vtheta, goal_distance)
    assert got.shape == want.shape
    np.testing.assert_allclose(got, want, atol=1e-12)


def test_while_escaping_only_rotations_are_sampled():
    navigator, _ = _navigator()
    navigator._escape = (0.0, 0.0, 0.0)
    got = navigator._samples(0.0, 0.0, 10.0)
    assert len(got) > 0 and (got[:, 0] == 0).all() and (got[:, 2] == 1).all()
    assert (np.abs(got[:, 1]) >= DWA.min_in_place_vel_theta).all()


def test_wheel_speeds_are_the_unicycles_and_scaled_down_whole_past_the_limit():
    navigator, geometry = _navigator()
    # The skid-steer Jackal's rims turn it about the track (1 + (l / w)²) w, as
    # jackal_control's wheel_separation_multiplier of 1.5 has it.
    wheelbase, w = geometry.wheelbase, geometry.track_width
    r, half = geometry.wheel_radius, 0.5 * (1 + (wheelbase / w) ** 2) * w
    assert 2 * half / w == pytest.approx(1.5, abs=0.02)
    limit = geometry.max_wheel_speed
    command = navigator._wheels(0.4, 0.5)
    assert (command.left, command.right) == pytest.approx(((0.4 - 0.5 * half) / r,
                                                           (0.4 + 0.5 * half) / r))  # fmt: skip
    # Twice the top rim speed on one wheel: both halved.
    fast = navigator._wheels(0.0, 2.0 * limit * r / half)
    assert (fast.left, fast.right) == pytest.approx((-limit, limit))
    over = navigator._wheels(1.5 * limit * r, 0.0)
    assert (over.left, over.right) == pytest.approx((limit, limit))
    at = navigator._wheels(limit * r, 0.0)
    assert (at.left, at.right) == pytest.approx((limit, limit))


def test_costmap_constants_are_costmap_2ds():
    assert (LETHAL, INSCRIBED) == (254, 253)


def _window_cells(offset, origin, resolution, points):
    """Window rows and columns (k, 2) of world points (k, 2), and which lie in the window."""
    columns = np.floor((points[:, 0] - origin[0]) / resolution).astype(int) - offset[1]
    rows = np.floor((points[:, 1] - origin[1]) / resolution).astype(int) - offset[0]
    return rows, columns


def _trajectory_planner_choice(navigator, samples, pose, costs, offset, path_map, goal_map):
    """TrajectoryPlanner's choice, one rollout at a time: Euler steps at constant velocity,
    the padded outline's cells checked at each, cost from the last step's distances and the
    worst cell; the cheapest forward sample, then a rotation as cheap that looks nearer."""
    c = navigator.config
    grid = navigator._grid
    origin, res = grid.origin, grid.resolution
    outline = navigator._outline
    shape = costs.shape
    scored = []
    for v, w, rotation in samples:
        steps = max(round(max(abs(v) * c.sim_time / c.sim_granularity,
                              abs(w) / c.angular_sim_granularity)), 1)  # fmt: skip
        dt = c.sim_time / steps
        poses = []
        x, y, theta = pose
        for _ in range(steps):
            poses.append((x, y, theta))
            x, y = x + v * math.cos(theta) * dt, y + v * math.sin(theta) * dt
            theta += w * dt
        poses = np.array(poses)
        cos_t, sin_t = np.cos(poses[:, 2:]), np.sin(poses[:, 2:])
        px = poses[:, :1] + cos_t * outline[:, 0] - sin_t * outline[:, 1]
        py = poses[:, 1:2] + sin_t * outline[:, 0] + cos_t * outline[:, 1]
        rows, columns = _window_cells(
            offset, origin, res, np.column_stack([px.ravel(), py.ravel()])
        )
        inside = (rows >= 0) & (rows < shape[0]) & (columns >= 0) & (columns < shape[1])
        worst = LETHAL if not inside.all() else int(costs[rows, columns].max())
        rows, columns = _window_cells(offset, origin, res, poses[:, :2])
        centre_inside = (rows >= 0) & (rows < shape[0]) & (columns >= 0) & (columns < shape[1])
        valid = worst < LETHAL and bool(centre_inside.all())
        if valid:
            valid = bool(np.isfinite(path_map[rows, columns]).all()
                         and np.isfinite(goal_map[rows, columns]).all())  # fmt: skip
        total = math.inf
        if valid:
            end = (path_map[rows[-1], columns[-1]], goal_map[rows[-1], columns[-1]])
            total = c.pdist_scale * end[0] + c.gdist_scale * end[1] + c.occdist_scale * res * worst
        scored.append((v, w, rotation, valid, total, tuple(poses[-1])))
    best, best_cost = None, math.inf
    for v, w, rotation, valid, total, _ in scored:
        if valid and not rotation and total < best_cost:
            best, best_cost = (v, w), total
    looking = math.inf
    for v, w, rotation, valid, total, (x, y, theta) in scored:
        if not (valid and rotation) or (best is not None and total > best_cost):
            continue
        reach = c.heading_lookahead
        ahead = np.array([[x + reach * math.cos(theta), y + reach * math.sin(theta)]])
        (row,), (column,) = _window_cells(offset, origin, res, ahead)
        if not (0 <= row < shape[0] and 0 <= column < shape[1]):
            continue
        stuck = navigator._flags["stuck_left" if w < 0 else "stuck_right"]
        if goal_map[row, column] < looking and not stuck:
            best, best_cost, looking = (v, w), total, goal_map[row, column]
    return best


def _local_window(navigator, obstacles, path_y, goal, shape=(60, 80)):
    """A window from (-0.5, -1) [m], 4 m x 3 m unless `shape` says otherwise: costmap_2d's
    costs around `obstacles` (x, y) [m], the distance to the path y = `path_y` and to the
    local `goal`, each from the cell centre."""
    grid = navigator._grid
    offset = np.array([40, 40])
    rows, columns = np.indices(shape)
    x = grid.origin[0] + (offset[1] + columns + 0.5) * grid.resolution
    y = grid.origin[1] + (offset[0] + rows + 0.5) * grid.resolution
    distance = np.full(x.shape, np.inf)
    for ox, oy in obstacles:
        distance = np.minimum(distance, np.hypot(x - ox, y - oy))
    config = navigator.config
    costs = np.vectorize(lambda d: _costmap_2d(d, navigator._inscribed, config.cost_scaling_factor,
                                               config.inflation_radius))(distance)  # fmt: skip
    return costs, offset, np.abs(y - path_y), np.hypot(x - goal[0], y - goal[1])


@pytest.mark.parametrize(
    "scales",
    [(0.75, 1.0, 0.1), (5.0, 0.1, 0.01), (0.1, 5.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.2, 0.3)],
)
@pytest.mark.parametrize(
    ("pose", "velocity", "obstacles"),
    [
        ((0.2, 0.0, 0.0), (0.3, 0.0), [(1.2, 0.05), (1.2, 0.45)]),
        ((0.2, 0.1, 0.6), (0.0, 0.0), [(0.9, 0.7), (1.5, -0.4)]),
        ((0.5, -0.3, -0.4), (0.45, 0.8), [(1.0, -0.55), (1.0, -0.45), (0.3, 0.35)]),
        ((0.2, 0.0, math.pi / 2), (0.0, 0.0), [(0.2, 0.55), (0.6, 0.5), (-0.2, 0.5)]),
    ],
)
def test_the_chosen_sample_is_trajectory_planners_choice(scales, pose, velocity, obstacles):
    pdist, gdist, occdist = scales
    config = dataclasses.replace(DWA, pdist_scale=pdist, gdist_scale=gdist, occdist_scale=occdist)
    navigator, _ = _navigator(config)
    costs, offset, path_map, goal_map = _local_window(navigator, obstacles, 0.0, (3.0, 0.0))
    samples = navigator._samples(*velocity, 10.0)
    got = navigator._score(samples, pose, costs, offset, path_map, goal_map)
    want = _trajectory_planner_choice(navigator, samples, pose, costs, offset, path_map, goal_map)
    assert got == pytest.approx(want, abs=1e-12) if want is not None else got is None


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, math.pi, -math.pi / 2])
def test_rollouts_that_leave_a_small_window_are_refused_on_every_side(heading):
    # A 1.2 m x 0.8 m window from (-0.5, -1): the footprint fits at (0.11, -0.61), and the
    # faster samples leave the window, whose outside reads lethal.
    navigator, _ = _navigator()
    costs, offset, path_map, goal_map = _local_window(navigator, [], -0.61, (3.0, -0.61), (16, 24))
    samples = navigator._samples(0.0, 0.0, 10.0)
    pose = (0.11, -0.61, heading)
    got = navigator._score(samples, pose, costs, offset, path_map, goal_map)
    want = _trajectory_planner_choice(navigator, samples, pose, costs, offset, path_map, goal_map)
    assert got == pytest.approx(want, abs=1e-12) if want is not None else got is None
    assert got is None or got[0] < 0.5


@pytest.mark.parametrize("heading", [0.0, math.pi / 2])
def test_a_small_footprint_on_the_windows_first_row_or_column_reads_their_distances(heading):
    # A footprint within one cell, driven along the window's first row (heading 0) or
    # first column (heading pi/2). The path map pays 10 in that row or column and nothing
    # elsewhere, so the choice turns off it, towards the window.
    config = dataclasses.replace(
        DWA, footprint=((0.004, 0.0), (-0.004, 0.004), (-0.004, -0.004)), footprint_padding=0.0
    )
    navigator, _ = _navigator(config)
    costs, offset, _, _ = _local_window(navigator, [], 0.0, (3.0, 0.0))
    res = navigator._grid.resolution
    first = np.zeros(costs.shape, dtype=bool)
    if heading == 0.0:
        first[0, :] = True
        pose, goal = (0.0, -1.0 + 0.5 * res, 0.0), (3.0, -1.0 + 0.5 * res)
    else:
        first[:, 0] = True
        pose, goal = (-0.5 + 0.5 * res, 0.0, math.pi / 2), (-0.5 + 0.5 * res, 2.0)
    path_map = np.where(first, 10.0, 0.0)
    rows, columns = np.indices(costs.shape)
    x = navigator._grid.origin[0] + (offset[1] + columns + 0.5) * res
    y = navigator._grid.origin[1] + (offset[0] + rows + 0.5) * res
    goal_map = np.hypot(x - goal[0], y - goal[1])
    samples = navigator._samples(0.0, 0.0, 10.0)
    got = navigator._score(samples, pose, costs, offset, path_map, goal_map)
    want = _trajectory_planner_choice(navigator, samples, pose, costs, offset, path_map, goal_map)
    assert want is not None and want[1] != 0.0
    assert got == pytest.approx(want, abs=1e-12)


def test_a_stuck_flag_rules_out_rotations_that_way_only():
    navigator, _ = _navigator()
    costs, offset, path_map, goal_map = _local_window(navigator, [(1.0, 0.6)], 0.0, (3.0, 0.0))
    # Facing away from the goal, with the in-place rotations only to choose from.
    pose = (0.2, 0.0, math.pi)
    samples = navigator._samples(0.0, 0.0, 10.0)
    samples = samples[samples[:, 2] == 1]
    for stuck in ({}, {"stuck_left": True}, {"stuck_right": True}, {"stuck_left": True,
                  "stuck_right": True}):  # fmt: skip
        navigator._flags.update({"stuck_left": False, "stuck_right": False, **stuck})
        got = navigator._score(samples, pose, costs, offset, path_map, goal_map)
        want = _trajectory_planner_choice(navigator, samples, pose, costs, offset, path_map,
                                          goal_map)  # fmt: skip
        assert got == pytest.approx(want, abs=1e-12) if want is not None else got is None
        if stuck.get("stuck_left"):
            assert got is None or got[1] > 0
        if stuck.get("stuck_right"):
            assert got is None or got[1] < 0


def test_no_sample_no_choice_and_a_window_without_a_way_none_valid():
    navigator, _ = _navigator()
    costs, offset, path_map, goal_map = _local_window(navigator, [], 0.0, (3.0, 0.0))
    pose = (0.2, 0.0, 0.0)
    assert navigator._score(np.zeros((0, 3)), pose, costs, offset, path_map, goal_map) is None
    blocked = np.full(costs.shape, np.inf)
    samples = navigator._samples(0.0, 0.0, 10.0)
    assert navigator._score(samples, pose, costs, offset, blocked, goal_map) is None
    assert navigator._score(samples, pose, costs, offset, path_map, blocked) is None
    # With a way: down the path's axis, through cell centres, the fastest straight sample
    # ends on the path and nearest the goal.
    costs, offset, path_map, goal_map = _local_window(navigator, [], 0.025, (3.0, 0.025))
    got = navigator._score(samples, (0.2, 0.025, 0.0), costs, offset, path_map, goal_map)
    assert got == pytest.approx((0.5, 0.0))
