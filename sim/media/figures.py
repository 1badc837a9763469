"""Every matplotlib figure of the testbed: the tree of paths (paper Figs. 5-7) and the
comparison chart (Fig. 8). Each returns PNG bytes; matplotlib is imported on first use."""

from __future__ import annotations

import io
import math

import numpy as np

import planner
from sim.core.scenario import Scenario

__all__ = ["render_comparison", "render_plan", "segment_points"]


#: Largest angle [rad] between two drawn points of an arc: under a degree, arcs look round.
_ARC_STEP = math.radians(1.0)

_COLORS = {
    "obstacle": "#8c8c8c",
    "inflated": "#4d4d4d",
    "tree": "#7aa6d6",
    "path": "#d62728",
    "start": "#2ca02c",
    "goal": "#1f1f1f",
}


def segment_points(segment: planner.Line | planner.Arc) -> np.ndarray:
    """Points [m] that draw `segment`, shape (n, 2): a line's ends, or an arc every degree."""
    if isinstance(segment, planner.Line):
        return np.array([segment.start, segment.end])
    count = max(math.ceil(abs(segment.sweep) / _ARC_STEP), 1) + 1
    return segment.poses(np.linspace(0.0, segment.length, count))[:, :2]


def render_plan(scenario: Scenario, plan: planner.Plan, dpi: int = 150) -> bytes:
    """Draw `plan` of `scenario` and return the PNG.

    Real obstacles are filled, inflated ones dashed; every edge of the searched tree is a
    thin line, the chosen path is bold, the start (with its heading) and goal are marked.

    Parameters
    ----------
    scenario : Scenario
        Where the obstacles, start heading and name come from.
    plan : planner.Plan
        A found plan or one with no path (then only the tree is drawn).
    dpi : int
        Resolution of the 8 x 6.5 inch figure [dots per inch].

    Returns
    -------
    bytes
        The PNG image.
    """
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    figure = Figure(figsize=(8, 6.5), layout="constrained")
    axes = figure.add_subplot()
    problem = plan.problem

    real = [Circle(d.center, d.radius) for d in problem.obstacles]
    inflated = [Circle(d.center, d.radius) for d in problem.inflated_obstacles]
    axes.add_collection(
        PatchCollection(real, facecolor=_COLORS["obstacle"], edgecolor="none", alpha=0.8)
    )
    axes.add_collection(
        PatchCollection(
            inflated, facecolor="none", edgecolor=_COLORS["inflated"], linestyle="--", lw=0.8
        )
    )

    edges = plan.tree.graph.edges(data="segments", default=())
    tree_lines = [segment_points(s) for _, _, segments in edges for s in segments]
    axes.add_collection(LineCollection(tree_lines, colors=_COLORS["tree"], linewidths=0.7))
    if plan.found:
        path = np.concatenate([segment_points(s) for s in plan.trajectory.segments])
        axes.plot(path[:, 0], path[:, 1], color=_COLORS["path"], lw=2.8, solid_capstyle="round")

    start, goal = np.array(problem.start), np.array(problem.goal)
    axes.plot(*start, "o", color=_COLORS["start"], ms=9, zorder=5)
    axes.plot(*goal, "*", color=_COLORS["goal"], ms=15, zorder=5)
    axes.autoscale_view()
    x_low, x_high = axes.get_xlim()
    y_low, y_high = axes.get_ylim()
    arrow = 0.06 * max(x_high - x_low, y_high - y_low)
    heading = scenario.robot.heading
    axes.annotate(
        "",
        xy=start + arrow * np.array([math.cos(heading), math.sin(heading)]),
        xytext=start,
        arrowprops={"arrowstyle": "->", "color": _COLORS["start"], "lw": 1.8},
        zorder=5,
    )

    axes.set_aspect("equal", adjustable="datalim")
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.grid(True, lw=0.3, alpha=0.5)
    counts = plan.tree.counts()
    outcome = f"length {plan.length:.3f} m" if plan.found else "no path"
    axes.set_title(
        f"{scenario.name}: {plan.method}, {outcome}\n"
        f"tree: {counts['paths']} paths, {counts['nodes']} nodes, {counts['edges']} edges; "
        f"inflation {problem.inflation:.3g} m"
    )
    legend = [
        Line2D([], [], marker="o", ls="none", color=_COLORS["obstacle"], ms=10, label="obstacle"),
        Line2D([], [], ls="--", color=_COLORS["inflated"], lw=0.8, label="inflated obstacle"),
        Line2D([], [], color=_COLORS["tree"], lw=0.7, label="candidate paths"),
        Line2D([], [], color=_COLORS["path"], lw=2.8, label="chosen path"),
        Line2D([], [], marker="o", ls="none", color=_COLORS["start"], label="start"),
        Line2D([], [], marker="*", ls="none", color=_COLORS["goal"], ms=12, label="goal"),
    ]
    axes.legend(handles=legend, loc="best", fontsize="small", framealpha=0.9)

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


# The paper's two methods in contrasting colours; exact, the reference, in grey.
_METHOD_STYLES = {
    "tangent-graph": {"color": "#1f77b4", "marker": "o", "linestyle": "-"},
    "shortest-distance": {"color": "#ff7f0e", "marker": "s", "linestyle": "-"},
    "exact": {"color": "#555555", "marker": "^", "linestyle": "--"},
}
_FALLBACK_STYLE = {"color": "#2ca02c", "marker": "D", "linestyle": ":"}


def _style(method: str) -> dict[str, str]:
    return _METHOD_STYLES.get(method, _FALLBACK_STYLE)


def render_comparison(comparison, dpi: int = 130) -> bytes:
    """Draw `comparison` as the paper's Fig. 8 and return the PNG.

    Left, the field: obstacles, the start, the numbered targets and every method's path.
    Right, per target: path length, arrival time (ideal time dotted), and the size of the
    searched tree (start-to-goal paths and nodes), one line or bar per method.

    Parameters
    ----------
    comparison : sim.experiments.compare.Comparison
        The rows to draw.
    dpi : int
        Resolution of the 15 x 8 inch figure [dots per inch].

    Returns
    -------
    bytes
        The PNG image.
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle
    from matplotlib.ticker import MaxNLocator

    scenario = comparison.scenario
    methods = comparison.methods
    targets = comparison.targets
    numbers = np.arange(1, len(targets) + 1)
    labels = [f"T{n}" for n in numbers]

    figure = Figure(figsize=(15, 8), layout="constrained")
    figure.suptitle(
        f"{scenario.name}: {len(methods)} methods to {len(targets)} targets, robot speed "
        f"{scenario.robot.speed:g} m/s",
        weight="bold",
    )
    grid = figure.add_gridspec(2, 3, width_ratios=(1.3, 1, 1))
    field = figure.add_subplot(grid[:, 0])
    length_axes = figure.add_subplot(grid[0, 1])
    time_axes = figure.add_subplot(grid[0, 2], sharex=length_axes)
    paths_axes = figure.add_subplot(grid[1, 1], sharex=length_axes)
    nodes_axes = figure.add_subplot(grid[1, 2], sharex=length_axes)

    inflation = scenario.robot_radius() + scenario.planner.clearance
    for obstacle in scenario.obstacles:
        field.add_patch(Circle(obstacle.center, obstacle.radius, color="#8c8c8c", alpha=0.8))
        field.add_patch(
            Circle(
                obstacle.center,
                obstacle.radius + inflation,
                fill=False,
                edgecolor="#4d4d4d",
                linestyle="--",
                lw=0.7,
            )
        )
    for method in methods:
        style = _style(method)
        for number in numbers:
            trajectory = comparison.row(int(number), method).trajectory
            if trajectory is None:
                continue
            points = np.concatenate([segment_points(s) for s in trajectory.segments])
            label = method if number == 1 else None
            field.plot(*points.T, color=style["color"], ls=style["linestyle"], lw=1.3, label=label)
    field.plot(*scenario.robot.start, "o", color="#2ca02c", ms=9, zorder=5, label="start")
    for number, (x, y) in zip(numbers, targets, strict=True):
        field.plot(x, y, "*", color="#1f1f1f", ms=13, zorder=5)
        field.annotate(
            f"T{number}", (x, y), xytext=(6, 6), textcoords="offset points", weight="bold"
        )
    field.set_aspect("equal", adjustable="datalim")
    field.autoscale_view()
    field.set_xlabel("x [m]")
    field.set_ylabel("y [m]")
    field.set_title("paths to each target")
    field.grid(True, lw=0.3, alpha=0.5)
    field.legend(loc="best", fontsize="small", framealpha=0.9)

    def values(method: str, attribute: str) -> np.ndarray:
        rows = (comparison.row(int(n), method) for n in numbers)
        return np.array([np.nan if (v := getattr(r, attribute)) is None else v for r in rows])

    for method in methods:
        style = _style(method)
        length_axes.plot(numbers, values(method, "path_length"), label=method, **style)
        if comparison.simulated:
            time_axes.plot(numbers, values(method, "arrival_time"), label=method, **style)
            time_axes.plot(
                numbers,
                values(method, "ideal_time"),
                color=style["color"],
                marker="_",
                ms=14,
                ls="none",
            )
    length_axes.set_title("(a) path length")
    length_axes.set_ylabel("path length [m]")
    time_axes.set_title("(b) arrival time in the simulation")
    time_axes.set_ylabel("time [s]")
    if comparison.simulated:
        ideal = Line2D([], [], color="#1f1f1f", marker="_", ms=14, ls="none")
        time_axes.legend([ideal], ["ideal time of the speed profile"], fontsize="small")
    else:
        time_axes.text(
            0.5, 0.5, "not simulated (--no-sim)", ha="center", va="center",
            transform=time_axes.transAxes,
        )  # fmt: skip

    width = 0.8 / len(methods)
    for index, method in enumerate(methods):
        offset = (index - (len(methods) - 1) / 2) * width
        color = _style(method)["color"]
        paths_axes.bar(numbers + offset, values(method, "tree_paths"), width, color=color)
        nodes_axes.bar(
            numbers + offset, values(method, "tree_nodes"), width, color=color, label=method
        )
    paths_axes.set_title("(c) tree of paths: start-to-goal paths")
    paths_axes.set_ylabel("paths")
    nodes_axes.set_title("(d) tree of paths: nodes")
    nodes_axes.set_ylabel("nodes")

    for axes in (length_axes, time_axes, paths_axes, nodes_axes):
        axes.grid(True, axis="y", lw=0.3, alpha=0.6)
        axes.set_xticks(numbers, labels)
    for axes in (paths_axes, nodes_axes):
        axes.set_xlabel("target")
        axes.yaxis.set_major_locator(MaxNLocator(integer=True))
    length_axes.legend(fontsize="small")

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
