"""Every matplotlib figure of the testbed: the tree of paths (paper Figs. 5-7) and the
comparison chart (Fig. 8). Each returns PNG bytes; matplotlib is imported on first use."""

from __future__ import annotations

import functools
import io
import math
from collections.abc import Callable
from typing import TypeVar

import numpy as np

import planner
from sim.core.scenario import Scenario
from sim.core.text import plural, printable
from sim.errors import OutputError

__all__ = [
    "comparison_figure",
    "literal_text",
    "plan_figure",
    "png_bytes",
    "render_comparison",
    "render_plan",
    "segment_points",
]

_Drawing = TypeVar("_Drawing", bound=Callable)


def literal_text(draw: _Drawing) -> _Drawing:
    """Make the figure function `draw` show every text as it is written.

    matplotlib reads text between two ``$`` as a formula (mathtext), and one it cannot parse,
    such as a scenario or method named ``$\\cmd{$``, fails only when the figure is saved.
    The texts `draw` makes are made with that reading switched off.
    """

    @functools.wraps(draw)
    def drawn(*args, **kwargs):
        import matplotlib

        with matplotlib.rc_context({"text.parse_math": False}):
            return draw(*args, **kwargs)

    return drawn  # type: ignore[return-value]


def png_bytes(figure, **options) -> bytes:
    """`figure` saved as PNG bytes (`options` go to ``savefig``).

    Raises
    ------
    sim.errors.OutputError
        If matplotlib cannot draw it, with matplotlib's reason on one line.
    """
    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, format="png", **options)
    except (ValueError, RuntimeError, OverflowError) as err:
        reason = printable(" ".join(str(err).split()))
        raise OutputError(f"cannot draw the figure: {reason}") from err
    return buffer.getvalue()


#: Largest angle [rad] between two drawn points of an arc: under a degree, arcs look round.
_ARC_STEP = math.radians(1.0)

_COLORS = {
    "obstacle": "#8c8c8c",
    "inflated": "#4d4d4d",
    "tree": "#7aa6d6",
    "path": "#d62728",
    "start": "#2ca02c",
    "goal": "#1f1f1f",
    "wall": "#3c2d1e",
    "trace": "#7b3fa0",
}


def segment_points(segment: planner.Line | planner.Arc) -> np.ndarray:
    """Points [m] that draw `segment`, shape (n, 2): a line's ends, or an arc every degree."""
    if isinstance(segment, planner.Line):
        return np.array([segment.start, segment.end])
    count = max(math.ceil(abs(segment.sweep) / _ARC_STEP), 1) + 1
    return segment.poses(np.linspace(0.0, segment.length, count))[:, :2]


def _field_limits(points, disks, walls) -> tuple[float, float, float, float]:
    """(xmin, ymin, xmax, ymax) [m] of a field's figure: the walls if given, else every point
    (n, 2) and disk (center, radius), with a margin of 5 cm and 3 % of each side."""
    if walls is not None:
        xmin, ymin, xmax, ymax = (float(v) for v in walls)
    else:
        xy = np.asarray(points, dtype=float).reshape(-1, 2)
        low, high = xy.min(axis=0), xy.max(axis=0)
        for center, radius in disks:
            low = np.minimum(low, np.subtract(center, radius))
            high = np.maximum(high, np.add(center, radius))
        (xmin, ymin), (xmax, ymax) = low, high
    # Per axis: a narrow field keeps a narrow margin along its short side.
    pad_x, pad_y = 0.05 + 0.03 * (xmax - xmin), 0.05 + 0.03 * (ymax - ymin)
    return (xmin - pad_x, ymin - pad_y, xmax + pad_x, ymax + pad_y)


def _frame_field(axes, limits, walls) -> None:
    """Equal-aspect axes whose box is the field: no blank band beside it."""
    from matplotlib.patches import Rectangle

    xmin, ymin, xmax, ymax = limits
    axes.set_xlim(xmin, xmax)
    axes.set_ylim(ymin, ymax)
    axes.set_aspect("equal", adjustable="box")
    if walls is not None:
        wx0, wy0, wx1, wy1 = (float(v) for v in walls)
        axes.add_patch(
            Rectangle(
                (wx0, wy0),
                wx1 - wx0,
                wy1 - wy0,
                fill=False,
                edgecolor=_COLORS["wall"],
                lw=2.5,
                zorder=6,
                label="wall",
            )
        )
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.grid(True, lw=0.3, alpha=0.5)


def _aspect(limits) -> float:
    xmin, ymin, xmax, ymax = limits
    return (xmax - xmin) / (ymax - ymin)


@literal_text
def render_plan(
    scenario: Scenario, plan: planner.Plan, dpi: int = 150, walls=None, trace=None
) -> bytes:
    """Draw `plan` of `scenario` (see `plan_figure`) and return the PNG."""
    return _png(plan_figure(scenario, plan, walls, trace), dpi)


@literal_text
def plan_figure(scenario: Scenario, plan: planner.Plan, walls=None, trace=None):
    """The matplotlib figure of `plan` of `scenario`, like the paper's Figs. 5-7.

    Real obstacles are filled, inflated ones dashed; every edge of the searched tree is a
    thin line, the chosen path is bold, the start (with its heading) and goal are marked.
    The axes are the field's extent with a small margin, the figure shaped to fit it, and
    the legend below.

    Parameters
    ----------
    scenario : Scenario
        Where the obstacles, start heading and name come from.
    plan : planner.Plan
        A found plan or one with no path (then only the tree is drawn).
    walls : sequence of float, optional
        The field's walls (xmin, ymin, xmax, ymax) [m]: drawn, and the axes framed to them.
    trace : array-like, shape (n, 2), optional
        Positions [m] the robot drove (the ``x`` and ``y`` of a trace file,
        `sim.core.trace_file.read_trace`): drawn over the path, its end marked.

    Returns
    -------
    matplotlib.figure.Figure
        8 inches wide, as tall as the field needs.
    """
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    problem = plan.problem
    edges = plan.tree.graph.edges(data="segments", default=())
    tree_lines = [segment_points(s) for _, _, segments in edges for s in segments]
    points = [problem.start, problem.goal, *(p for line in tree_lines for p in line)]
    driven = None
    if trace is not None:
        driven = np.asarray(trace, dtype=float).reshape(-1, 2)
        driven = driven[np.isfinite(driven).all(axis=1)]
        points.extend(driven)
    limits = _field_limits(
        points, [(d.center, d.radius) for d in problem.inflated_obstacles], walls
    )
    # 8 inches wide; the height follows the field, plus room for the title and legend.
    height = float(np.clip(7.3 / _aspect(limits) + 1.8, 3.6, 11.0))
    figure = Figure(figsize=(8, height), layout="constrained")
    axes = figure.add_subplot()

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
    axes.add_collection(LineCollection(tree_lines, colors=_COLORS["tree"], linewidths=0.7))
    if plan.found:
        path = np.concatenate([segment_points(s) for s in plan.trajectory.segments])
        axes.plot(path[:, 0], path[:, 1], color=_COLORS["path"], lw=2.8, solid_capstyle="round")

    if driven is not None and len(driven):
        axes.plot(driven[:, 0], driven[:, 1], color=_COLORS["trace"], lw=1.4, zorder=4)
        axes.plot(*driven[-1], "X", color=_COLORS["trace"], ms=9, mec="white", zorder=6)
    start, goal = np.array(problem.start), np.array(problem.goal)
    axes.plot(*start, "o", color=_COLORS["start"], ms=9, zorder=5)
    axes.plot(*goal, "*", color=_COLORS["goal"], ms=15, zorder=5)
    _frame_field(axes, limits, walls)
    arrow = 0.06 * max(limits[2] - limits[0], limits[3] - limits[1])
    heading = scenario.robot.heading
    axes.annotate(
        "",
        xy=start + arrow * np.array([math.cos(heading), math.sin(heading)]),
        xytext=start,
        arrowprops={"arrowstyle": "->", "color": _COLORS["start"], "lw": 1.8},
        zorder=5,
    )

    counts = plan.tree.counts()
    outcome = f"length {plan.length:.3f} m" if plan.found else "no path"
    axes.set_title(
        f"{scenario.name}: {plan.method}, {outcome}\n"
        f"tree: {plural(counts['paths'], 'path')}, {plural(counts['nodes'], 'node')}, "
        f"{plural(counts['edges'], 'edge')}; inflation {problem.inflation:.3g} m"
    )
    legend = [
        Line2D([], [], marker="o", ls="none", color=_COLORS["obstacle"], ms=10, label="obstacle"),
        Line2D([], [], ls="--", color=_COLORS["inflated"], lw=0.8, label="inflated obstacle"),
        Line2D([], [], color=_COLORS["tree"], lw=0.7, label="candidate paths"),
    ]
    if plan.found:
        legend.append(Line2D([], [], color=_COLORS["path"], lw=2.8, label="chosen path"))
    if driven is not None and len(driven):
        legend.append(Line2D([], [], color=_COLORS["trace"], lw=1.4, marker="X", mec="white",
                             ms=8, markevery=[1], label="driven (end ×)"))  # fmt: skip
    legend += [
        Line2D([], [], marker="o", ls="none", color=_COLORS["start"], label="start"),
        Line2D([], [], marker="*", ls="none", color=_COLORS["goal"], ms=12, label="goal"),
    ]
    if walls is not None:
        legend.append(Line2D([], [], color=_COLORS["wall"], lw=2.5, label="wall"))
    figure.legend(
        handles=legend, loc="outside lower center", ncols=min(len(legend), 4),
        fontsize="small", frameon=False,
    )  # fmt: skip
    return figure


def _png(figure, dpi: int) -> bytes:
    return png_bytes(figure, dpi=dpi)


# The paper's two methods in contrasting colours; exact, the reference, in grey.
_METHOD_STYLES = {
    "tangent-graph": {"color": "#1f77b4", "marker": "o", "linestyle": "-"},
    "shortest-distance": {"color": "#ff7f0e", "marker": "s", "linestyle": "-"},
    "exact": {"color": "#555555", "marker": "^", "linestyle": "--"},
}
_FALLBACK_STYLE = {"color": "#2ca02c", "marker": "D", "linestyle": ":"}


def _style(method: str) -> dict[str, str]:
    return _METHOD_STYLES.get(method, _FALLBACK_STYLE)


#: Methods whose tree of paths is the paper's (Fig. 8 c, d); `exact` counts A* search
#: states instead, which are not comparable, and is left out of those panels.
_TREE_METHODS = ("tangent-graph", "shortest-distance")


@literal_text
def render_comparison(comparison, dpi: int = 110, walls=None) -> bytes:
    """Draw `comparison` (see `comparison_figure`) and return the PNG."""
    return _png(comparison_figure(comparison, walls), dpi)


def _speed_text(comparison) -> str:
    """The speed driven, and the one asked for where the wheels cut it."""
    driven, asked = comparison.cruise_speed, comparison.scenario.robot.speed
    if driven < asked:
        return f"{driven:.3g} m/s (asked {asked:g} m/s, beyond the wheels)"
    return f"{driven:g} m/s"


@literal_text
def comparison_figure(comparison, walls=None):
    """The matplotlib figure of `comparison`, like the paper's Fig. 8.

    The field: obstacles, the start, the numbered targets and every method's path, wider
    lines under narrower ones so that paths which coincide all show. Then, per target: path
    length, arrival time (ideal time as a bar mark), and the size of the searched tree
    (start-to-goal paths and nodes) of the paper's methods; each panel has its own legend.
    A field wider than about twice its height goes on top, else on the left.

    Parameters
    ----------
    comparison : sim.experiments.compare.Comparison
        The rows to draw.
    walls : sequence of float, optional
        The field's walls (xmin, ymin, xmax, ymax) [m]: drawn, and the field framed to them.

    Returns
    -------
    matplotlib.figure.Figure
        15 inches wide, or as wide as a field on the left needs.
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
    inflation = scenario.robot_radius() + scenario.planner.clearance
    trajectories = {
        (int(n), m): comparison.row(int(n), m).trajectory for n in numbers for m in methods
    }
    points = [scenario.robot.start, *targets]
    for trajectory in trajectories.values():
        if trajectory is not None:
            points.extend(np.concatenate([segment_points(s) for s in trajectory.segments]))
    disks = [(o.center, o.radius + inflation) for o in scenario.obstacles]
    limits = _field_limits(points, disks, walls)
    aspect = _aspect(limits)

    if aspect > 2.0:  # the field across the top, the four measures in a row below
        field_height = 14.0 / aspect
        figure = Figure(figsize=(15, field_height + 5.0), layout="constrained")
        grid = figure.add_gridspec(2, 4, height_ratios=(field_height, 3.6))
        field = figure.add_subplot(grid[0, :])
        cells = [grid[1, k] for k in range(4)]
    else:  # the field on the left over two rows, the measures in a 2 x 2 block
        field_width = 6.6 * aspect
        figure = Figure(figsize=(field_width + 9.0, 8.0), layout="constrained")
        grid = figure.add_gridspec(2, 3, width_ratios=(field_width, 4.2, 4.2))
        field = figure.add_subplot(grid[:, 0])
        cells = [grid[0, 1], grid[0, 2], grid[1, 1], grid[1, 2]]
    length_axes = figure.add_subplot(cells[0])
    time_axes = figure.add_subplot(cells[1], sharex=length_axes)
    paths_axes = figure.add_subplot(cells[2], sharex=length_axes)
    nodes_axes = figure.add_subplot(cells[3], sharex=length_axes)
    figure.suptitle(
        f"{scenario.name}: {plural(len(methods), 'method')} to "
        f"{plural(len(targets), 'target')}, robot speed {_speed_text(comparison)}",
        weight="bold",
    )

    for obstacle in scenario.obstacles:
        field.add_patch(Circle(obstacle.center, obstacle.radius, color="#8c8c8c", alpha=0.8))
        field.add_patch(
            Circle(
                obstacle.center, obstacle.radius + inflation, fill=False, edgecolor="#4d4d4d",
                linestyle="--", lw=0.7,
            )
        )  # fmt: skip
    for rank, method in enumerate(methods):
        style = _style(method)
        # The first method widest and lowest: where paths coincide, each shows inside the last.
        width = 1.3 + 2.0 * (len(methods) - 1 - rank)
        for number in numbers:
            trajectory = trajectories[(int(number), method)]
            if trajectory is None:
                continue
            path = np.concatenate([segment_points(s) for s in trajectory.segments])
            field.plot(
                *path.T, color=style["color"], ls=style["linestyle"], lw=width, zorder=2 + rank,
                solid_capstyle="round", label=method if number == 1 else None,
            )  # fmt: skip
    field.plot(*scenario.robot.start, "o", color="#2ca02c", ms=9, zorder=9, label="start")
    for number, (x, y) in zip(numbers, targets, strict=True):
        field.plot(x, y, "*", color="#1f1f1f", ms=13, zorder=9,
                   label="target" if number == 1 else None)  # fmt: skip
        field.annotate(
            f"T{number}",
            (x, y),
            xytext=(6, 6),
            textcoords="offset points",
            weight="bold",
            zorder=9,
        )
    _frame_field(field, limits, walls)
    field.set_title("paths to each target")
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
                numbers, values(method, "ideal_time"), color=style["color"], marker="_", ms=14,
                ls="none",
            )  # fmt: skip
    length_axes.set_title("(a) path length")
    length_axes.set_ylabel("path length [m]")
    length_axes.legend(fontsize="small")
    time_axes.set_title("(b) arrival time in the simulation")
    time_axes.set_ylabel("time [s]")
    if comparison.simulated:
        ideal = Line2D([], [], color="#1f1f1f", marker="_", ms=14, ls="none")
        handles, names = time_axes.get_legend_handles_labels()
        time_axes.legend([*handles, ideal], [*names, "ideal time"], fontsize="small")
    else:
        time_axes.text(
            0.5, 0.5, "not simulated (--no-sim)", ha="center", va="center",
            transform=time_axes.transAxes,
        )  # fmt: skip

    tree_methods = [m for m in methods if m in _TREE_METHODS]
    width = 0.8 / max(len(tree_methods), 1)
    for index, method in enumerate(tree_methods):
        offset = (index - (len(tree_methods) - 1) / 2) * width
        color = _style(method)["color"]
        for axes, attribute in ((paths_axes, "tree_paths"), (nodes_axes, "tree_nodes")):
            axes.bar(numbers + offset, values(method, attribute), width, color=color,
                     label=method)  # fmt: skip
    left_out = [m for m in methods if m not in _TREE_METHODS]
    paths_axes.set_title("(c) tree of paths: start-to-goal paths")
    paths_axes.set_ylabel("paths")
    nodes_axes.set_title("(d) tree of paths: nodes")
    nodes_axes.set_ylabel("nodes")
    for axes in (paths_axes, nodes_axes):
        axes.set_xlabel("target")
        axes.yaxis.set_major_locator(MaxNLocator(integer=True))
        if tree_methods:
            # exact's counts are of its A* search, not a tree of paths: in the CSV only.
            note = f"not shown: {', '.join(left_out)} (A* search)" if left_out else None
            axes.legend(fontsize="small", title=note, title_fontsize="x-small")
    for axes in (length_axes, time_axes, paths_axes, nodes_axes):
        axes.grid(True, axis="y", lw=0.3, alpha=0.6)
        axes.set_xticks(numbers, labels)
    return figure
