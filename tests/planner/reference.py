"""A shortest path for a point among disks, by a tangent visibility graph built from scratch
with numpy and networkx: the independent reference that `exact` is checked against."""

from __future__ import annotations

import math
from dataclasses import dataclass

import networkx as nx
import numpy as np

from planner import Problem

TAU = 2.0 * math.pi

#: Margin, relative to the world's size, kept from every disk a segment or arc is not
#: tangent to or running along: it closes the pinch where two disks touch.
MARGIN = 1e-9


@dataclass(frozen=True)
class World:
    """A problem's inflated disks as arrays, the box the centre must stay in, and the
    world's size that tolerances are relative to."""

    centers: np.ndarray
    radii: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    box: np.ndarray | None
    scale: float

    @classmethod
    def of(cls, problem: Problem) -> World:
        disks = problem.inflated_obstacles
        centers = np.array([d.center for d in disks], dtype=float).reshape(-1, 2)
        radii = np.array([d.radius for d in disks], dtype=float)
        extent = [centers - radii[:, None], centers + radii[:, None], [problem.start, problem.goal]]
        box = None
        if problem.bounds is not None:
            lo = np.array(problem.bounds[:2]) + problem.inflation
            hi = np.array(problem.bounds[2:]) - problem.inflation
            box = np.concatenate([lo, hi])
            extent.append([lo, hi])
        points = np.vstack(extent)
        scale = float(np.max(points.max(axis=0) - points.min(axis=0)))
        return cls(centers, radii, np.array(problem.start), np.array(problem.goal), box, scale)

    @property
    def margin(self) -> float:
        return MARGIN * self.scale


def _contained(centers: np.ndarray, radii: np.ndarray, margin: float) -> np.ndarray:
    """Which disks lie inside another (or duplicate an earlier one): they change nothing but
    would cut the boundary of the disk holding them."""
    d = np.hypot(*(centers[:, None, :] - centers[None, :, :]).transpose(2, 0, 1))
    inside = d + radii[:, None] <= radii[None, :] + margin
    np.fill_diagonal(inside, False)
    # Of two equal disks, each inside the other, only the later one goes.
    later = np.arange(len(radii))[:, None] < np.arange(len(radii))[None, :]
    inside &= ~(inside & inside.T & later)
    return inside.any(axis=1)


def _point_segment_distances(a: np.ndarray, b: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distances from each of `points` (n, 2) to each segment a-b (m, 2), shape (m, n)."""
    dx, dy = (b - a).T[:, :, None]
    length2 = np.maximum(dx * dx + dy * dy, 1e-300)
    ex, ey = points[:, 0][None, :] - a[:, :1], points[:, 1][None, :] - a[:, 1:]
    t = np.clip((ex * dx + ey * dy) / length2, 0.0, 1.0)
    return np.hypot(ex - t * dx, ey - t * dy)


def _inside_box(points: np.ndarray, box: np.ndarray | None, margin: float) -> np.ndarray:
    if box is None:
        return np.ones(len(points), dtype=bool)
    return ((points >= box[:2] - margin) & (points <= box[2:] + margin)).all(axis=1)


@dataclass(frozen=True)
class _Points:
    """Start (node 0), goal (node 1) and tangent points: the circle each lies on (-1 for
    start and goal), its angle there [rad, in 0..2pi) and its position."""

    circle: np.ndarray
    angle: np.ndarray
    position: np.ndarray


def _tangents(world: World, alive: np.ndarray) -> tuple[_Points, np.ndarray]:
    """Every tangent from start and goal to the circles and every bitangent between them, as
    points and segments (rows: node a, node b, circle of a, circle of b), not yet checked."""
    c, r = world.centers, world.radii
    ids = np.flatnonzero(alive)
    circles, angles, ends = [], [], []  # per segment: circles, angles at them, start/goal
    for end, p in enumerate((world.start, world.goal)):
        d = np.hypot(*(p - c[ids]).T)
        outside = ids[d > r[ids]]
        d = d[d > r[ids]]
        toward = np.arctan2(p[1] - c[outside, 1], p[0] - c[outside, 0])
        for sign in (1, -1):
            angle = toward + sign * np.arccos(r[outside] / d)
            circles.append(np.column_stack([np.full(len(outside), -1), outside]))
            angles.append(np.column_stack([np.zeros(len(outside)), angle]))
            ends.append(np.full(len(outside), end))
    i, j = np.triu_indices(len(ids), k=1)
    i, j = ids[i], ids[j]
    d = np.hypot(*(c[j] - c[i]).T)
    toward = np.arctan2(c[j, 1] - c[i, 1], c[j, 0] - c[i, 0])
    # Outer tangents touch both circles on the same side of the line of centres, inner
    # ones on opposite sides; the normal to the tangent makes `beta` with that line.
    for exists, cosine, flip in (
        (d > np.abs(r[i] - r[j]), (r[i] - r[j]) / d, 0.0),
        (d > r[i] + r[j], (r[i] + r[j]) / d, math.pi),
    ):
        beta = np.arccos(np.clip(cosine[exists], -1.0, 1.0))
        for sign in (1, -1):
            a = toward[exists] + sign * beta
            circles.append(np.column_stack([i[exists], j[exists]]))
            angles.append(np.column_stack([a, a + flip]))
            ends.append(np.full(int(exists.sum()), -1))
    circles, angles, ends = np.vstack(circles), np.vstack(angles) % TAU, np.concatenate(ends)
    count = len(circles)
    # Each segment gets fresh nodes at its tangent points; a segment from start or goal
    # starts at node 0 or 1 instead.
    node = 2 + np.arange(2 * count).reshape(count, 2)
    node[ends >= 0, 0] = ends[ends >= 0]
    on_circle = circles >= 0
    position = np.zeros((2 + 2 * count, 2))
    position[:2] = world.start, world.goal
    k = circles[on_circle]
    unit = np.column_stack([np.cos(angles[on_circle]), np.sin(angles[on_circle])])
    position[node[on_circle]] = c[k] + r[k][:, None] * unit
    circle = np.full(len(position), -1)
    circle[node[on_circle]] = k
    angle = np.zeros(len(position))
    angle[node[on_circle]] = angles[on_circle]
    segments = np.vstack([np.column_stack([node, circles]), [[0, 1, -1, -1]]])
    return _Points(circle, angle, position), segments


def _clear_segments(world: World, points: _Points, seg: np.ndarray, alive) -> np.ndarray:
    """Which segments keep the margin from every disk other than the ones they touch, and
    stay in the box."""
    a, b = points.position[seg[:, 0]], points.position[seg[:, 1]]
    clear = _inside_box(a, world.box, world.margin) & _inside_box(b, world.box, world.margin)
    if len(world.radii):
        gap = _point_segment_distances(a, b, world.centers) - world.radii[None, :]
        own = np.zeros_like(gap, dtype=bool)
        rows = np.arange(len(seg))
        for column in (2, 3):
            touches = seg[:, column] >= 0
            own[rows[touches], seg[touches, column]] = True
        clear &= ((gap >= world.margin) | own | ~alive[None, :]).all(axis=1)
    return clear


def _covered_intervals(world: World, alive: np.ndarray, i: int):
    """Centre angles and half-widths [rad] of the arcs of circle `i` inside other disks grown
    by the margin."""
    c, r = world.centers, world.radii
    others = np.flatnonzero(alive & (np.arange(len(r)) != i))
    d = np.hypot(*(c[others] - c[i]).T)
    reach = r[others] + world.margin
    overlapping = d < r[i] + reach
    others, d, reach = others[overlapping], d[overlapping], reach[overlapping]
    cosine = (r[i] ** 2 + d**2 - reach**2) / (2 * r[i] * d)
    half = np.arccos(np.clip(cosine, -1.0, 1.0))
    middle = np.arctan2(c[others, 1] - c[i, 1], c[others, 0] - c[i, 0])
    return middle, half


def _arcs_blocked(start, sweep, middle, half) -> np.ndarray:
    """Which counter-clockwise arcs from `start` by `sweep` meet a covered interval."""
    offset = (middle[None, :] - start[:, None]) % TAU
    meets = (offset - half[None, :] < sweep[:, None]) | (offset + half[None, :] > TAU)
    return meets.any(axis=1)


def _arcs_leave_box(center, radius: float, start, sweep, box, margin: float) -> np.ndarray:
    """Which counter-clockwise arcs from `start` by `sweep` reach beyond the box."""
    quarter = np.arange(4) * (math.pi / 2)
    # The arc's farthest reach along +x, +y, -x, -y: the radius if it passes that
    # direction, else the better of its two ends.
    passes = (quarter[None, :] - start[:, None]) % TAU <= sweep[:, None]
    ends = np.stack([start, start + sweep], axis=1)
    along = radius * np.cos(ends[:, :, None] - quarter[None, None, :]).max(axis=1)
    reach = np.where(passes, radius, along)
    room = np.array(
        [box[2] - center[0], box[3] - center[1], center[0] - box[0], center[1] - box[1]]
    )
    return (reach > room[None, :] + margin).any(axis=1)


def _arcs(world: World, points: _Points, used: np.ndarray, alive: np.ndarray) -> np.ndarray:
    """Rows (node a, node b, length) along each circle between angularly consecutive
    tangent points of `used`, where that arc keeps out of other disks and in the box."""
    rows = []
    order = used[np.lexsort((points.angle[used], points.circle[used]))]
    circle = points.circle[order]
    for i in np.flatnonzero(alive):
        nodes = order[circle == i]
        if len(nodes) < 2:
            continue
        start = points.angle[nodes]
        nxt = np.roll(nodes, -1)
        sweep = (points.angle[nxt] - start) % TAU
        clear = ~_arcs_blocked(start, sweep, *_covered_intervals(world, alive, int(i)))
        if world.box is not None:
            clear &= ~_arcs_leave_box(
                world.centers[i], world.radii[i], start, sweep, world.box, world.margin
            )
        rows.append(np.column_stack([nodes[clear], nxt[clear], world.radii[i] * sweep[clear]]))
    return np.vstack(rows) if rows else np.zeros((0, 3))


def tangent_graph(problem: Problem) -> nx.Graph:
    """The tangent visibility graph: node 0 is the start, node 1 the goal, each other node a
    tangent point; edges are clear segments and arcs with their ``weight`` [m]."""
    world = World.of(problem)
    alive = ~_contained(world.centers, world.radii, world.margin)
    points, seg = _tangents(world, alive)
    seg = seg[_clear_segments(world, points, seg, alive)]
    lengths = np.hypot(*(points.position[seg[:, 1]] - points.position[seg[:, 0]]).T)
    # A tangent point no clear segment leaves is of no use; the arc over it is the arc
    # between its neighbours, checked whole.
    used = np.unique(seg[:, :2])
    arcs = _arcs(world, points, used, alive)
    edges = np.vstack([np.column_stack([seg[:, :2], lengths]), arcs])
    # Two nodes may be joined both ways round a circle: added longest first, the shortest
    # way is the one the graph keeps.
    edges = edges[np.argsort(-edges[:, 2], kind="stable")]
    graph = nx.Graph()
    graph.add_nodes_from((0, 1))
    graph.add_weighted_edges_from((int(a), int(b), w) for a, b, w in edges.tolist())
    return graph


def shortest_length(problem: Problem) -> float:
    """Length [m] of the shortest collision-free path from start to goal; inf if none."""
    try:
        return float(nx.dijkstra_path_length(tangent_graph(problem), 0, 1))
    except nx.NetworkXNoPath:
        return math.inf
