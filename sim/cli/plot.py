"""``testbed plot``: the searched tree of candidate paths and the chosen one, as the paper's
Figs. 5-7 draw them."""

from __future__ import annotations

import argparse
import io
import math

import numpy as np

import planner
from sim.cli._common import (
    ExitCode,
    add_method_argument,
    add_output_argument,
    add_scenario_argument,
    atomic_write_bytes,
    require_path,
)
from sim.scenario import Scenario, load_scenario

__all__ = ["register", "render_plan", "segment_points"]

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


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``plot`` command."""
    parser = subparsers.add_parser(
        "plot",
        help="draw the tree of candidate paths and the chosen path to a PNG",
        description="Plan the scenario and draw the real and inflated obstacles, every "
        "candidate path the method searched, and the chosen path in bold, as the paper's "
        "Figs. 5-7. If no path exists the figure still shows the searched tree, and the "
        "exit code is 3.",
    )
    add_scenario_argument(parser)
    add_output_argument(parser, "--out", help="the PNG file to write", required=True, suffix=".png")
    add_method_argument(parser)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed plot``."""
    scenario = load_scenario(args.scenario)
    plan = scenario.plan(args.method)
    atomic_write_bytes(args.out, render_plan(scenario, plan))
    require_path(scenario, plan)
    return ExitCode.OK
