"""``testbed compare``: the methods compared over a scenario's target locations, as a table,
a CSV and a chart like the paper's Fig. 8."""

from __future__ import annotations

import argparse
import io
import os
import sys
from pathlib import Path

import numpy as np

import planner
from sim.cli._common import (
    CommandError,
    ExitCode,
    NoPathError,
    OutputError,
    add_scenario_argument,
    atomic_write_bytes,
    atomic_write_text,
)
from sim.cli.plot import segment_points
from sim.scenario import load_scenario

__all__ = ["CSV_NAME", "PNG_NAME", "findings_markdown", "register", "render_comparison"]

#: File names written into ``--out DIR``.
CSV_NAME = "comparison.csv"
PNG_NAME = "comparison.png"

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
    comparison : sim.compare.Comparison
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


def findings_markdown(findings) -> str:
    """The paper's findings per target (`sim.compare.PaperFinding`) as a Markdown table."""

    def mark(value: bool | None) -> str:
        return "–" if value is None else ("yes" if value else "**no**")

    lines = [
        "| Target | TG path ≤ SD | TG arrival ≤ SD | SD fewer paths | SD fewer nodes |",
        "| --- | --- | --- | --- | --- |",
    ]
    for finding in findings:
        cells = (
            f"T{finding.target}",
            mark(finding.shorter_path),
            mark(finding.earlier_arrival),
            mark(finding.fewer_paths),
            mark(finding.fewer_nodes),
        )
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _output_folder(value: str) -> Path:
    path = Path(value)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{value} exists and is not a folder")
    return path


def _positive_int(value: str) -> int:
    try:
        number = int(value)
    except ValueError:
        number = 0
    if number < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {value!r}")
    return number


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``compare`` command."""
    parser = subparsers.add_parser(
        "compare",
        help="compare the methods over the scenario's [compare] targets (the paper's Fig. 8)",
        description="For each target in the scenario's [compare] table and each method, plan "
        "the path with the target as the goal and drive the robot along it in the simulation. "
        "Prints a Markdown table (path length [m], arrival and ideal time [s], tree size in "
        "paths and nodes, planning time [ms], run status) and, when both tangent-graph and "
        "shortest-distance are compared, the paper's findings per target. Writes "
        f"DIR/{CSV_NAME} (one row per target and method, units in the column names) and "
        f"DIR/{PNG_NAME} (the field with every path, and the measures per target); DIR is "
        "created if missing and each file is written whole or not at all. Everything but the "
        "planning time is the same from run to run. Exit code 2 if the scenario has no "
        "[compare] table, 3 if some method finds no path to some target, 1 if a robot "
        "collided or timed out; the files are written in these last two cases too.",
    )
    add_scenario_argument(parser)
    parser.add_argument(
        "--out",
        type=_output_folder,
        required=True,
        metavar="DIR",
        help=f"folder for {CSV_NAME} and {PNG_NAME}",
    )
    parser.add_argument(
        "--methods",
        nargs="+",
        choices=planner.METHODS,
        metavar="M",
        help=f"methods to compare, from {', '.join(planner.METHODS)} (default: the "
        "scenario's compare.methods)",
    )
    parser.add_argument(
        "--no-sim",
        action="store_true",
        help="only plan: no simulation, so no arrival or ideal times (much faster)",
    )
    parser.add_argument(
        "--repeat",
        type=_positive_int,
        default=3,
        metavar="N",
        help="plan each target and method N times and report the fastest planning time "
        "(default: 3)",
    )
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed compare``."""
    from sim.compare import PAPER_METHODS, compare, paper_findings

    scenario = load_scenario(args.scenario)
    comparison = compare(
        scenario, args.methods, simulate=not args.no_sim, repeats=args.repeat, progress=True
    )
    image = render_comparison(comparison)
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(f"cannot create {os.fspath(args.out)}: {err.strerror}") from err
    atomic_write_text(args.out / CSV_NAME, comparison.to_csv())
    atomic_write_bytes(args.out / PNG_NAME, image)

    print(comparison.to_markdown(), end="")
    if all(method in comparison.methods for method in PAPER_METHODS):
        print()
        print(findings_markdown(paper_findings(comparison)), end="")
    print(f"wrote {args.out / CSV_NAME} and {args.out / PNG_NAME}", file=sys.stderr)

    failed = [row for row in comparison.rows if row.status not in ("arrived", "planned")]
    if not failed:
        return ExitCode.OK
    summary = ", ".join(f"T{row.target} {row.method} {row.status}" for row in failed)
    if any(row.status == "no_path" for row in failed):
        raise NoPathError(f"{scenario.path}: {summary}")
    raise CommandError(f"{scenario.path}: {summary}")
