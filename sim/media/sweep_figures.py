"""Figures of a sweep's results for its report: statuses, distributions per kind of run, and
one world's field with every run's planned and driven path and its contacts. matplotlib is
imported on first use.

Every kind of run (a method, a navigator, a robot) keeps one colour in every figure of a
report (`kind_styles`), and no kind gets a colour of a marker (start, goal, contact) or of a
status.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sim.media.figures import literal_text, segment_points

if TYPE_CHECKING:
    import planner
    from sim.core.scenario import Scenario

__all__ = [
    "CONTACT_COLOUR",
    "GOAL_COLOUR",
    "KIND_COLOURS",
    "MARKER_COLOURS",
    "MAX_SHARE_VALUES",
    "START_COLOUR",
    "STATUS_COLOURS",
    "FieldRun",
    "distribution_figure",
    "field_figure",
    "kind_styles",
    "path_points",
    "shows_shares",
    "status_figure",
]

#: Colours of the statuses, in the outcome figure and the report's tables.
STATUS_COLOURS = {
    "arrived": "#2a9d8f",
    "collided": "#e63946",
    "timeout": "#f4a261",
    "no_path": "#6c757d",
    "error": "#222222",
}
#: The start's ring, the goal's star and a contact's cross in a world's field.
START_COLOUR = "#111111"
GOAL_COLOUR = "#f2b705"
CONTACT_COLOUR = STATUS_COLOURS["collided"]
MARKER_COLOURS = (START_COLOUR, GOAL_COLOUR, CONTACT_COLOUR)
#: The colours of the kinds of run, in the order kinds first appear; far from every marker
#: and status colour. A ninth kind takes the first colour again, dashed.
KIND_COLOURS = ("#1f5fbf", "#7b3fa0", "#d0459b", "#8c5a2b", "#4c9a2a", "#00bcd4", "#4a148c",
                "#808000")  # fmt: skip
_DASHES = ("-", "--", "-.", ":")
_OBSTACLE_COLOUR = "#a9b1ba"
_WALL_COLOUR = "#333333"
#: A measure with at most this many distinct values is drawn as the share of runs with each
#: value, not as a distribution (a box of 0s and 0.5s says nothing).
MAX_SHARE_VALUES = 6
# Grey steps for the values of a share figure, light to dark; n values take n spread evenly.
_SHARE_GREYS = ("#ced4da", "#adb5bd", "#868e96", "#495057", "#343a40", "#212529")


def kind_styles(kinds: Sequence[str]) -> dict[str, tuple[str, str]]:
    """A colour and a line style for each of `kinds` (distinct labels, in order): the
    colours of `KIND_COLOURS`, solid, then again dashed.

    Examples
    --------
    >>> styles = kind_styles(["exact", "tangent-graph"])
    >>> styles["exact"], styles["tangent-graph"]
    (('#1f5fbf', '-'), ('#7b3fa0', '-'))
    """
    count = len(KIND_COLOURS)
    return {
        kind: (KIND_COLOURS[k % count], _DASHES[(k // count) % len(_DASHES)])
        for k, kind in enumerate(dict.fromkeys(kinds))
    }


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=100)
    _pyplot().close(figure)
    return buffer.getvalue()


def _colour_labels(axes, colours: Mapping[str, tuple[str, str]] | None) -> None:
    if colours is None:
        return
    for label in axes.get_yticklabels():
        style = colours.get(label.get_text())
        if style is not None:
            label.set_color(style[0])
            label.set_fontweight("bold")


@literal_text
def status_figure(
    rates: Mapping[str, Mapping[str, float]],
    colours: Mapping[str, tuple[str, str]] | None = None,
) -> bytes:
    """Stacked horizontal bars: per kind of run (keys), the share [%] of each status; each
    kind's name in its colour (`kind_styles`)."""
    plt = _pyplot()
    methods = list(rates)
    figure, axes = plt.subplots(figsize=(7, 0.9 + 0.4 * len(methods)), layout="constrained")
    left = np.zeros(len(methods))
    for status, colour in STATUS_COLOURS.items():
        share = np.array([100 * rates[m].get(status, 0.0) for m in methods])
        axes.barh(methods, share, left=left, color=colour, label=status)
        left += share
    axes.set_xlim(0, 100)
    axes.set_xlabel("runs [%]")
    axes.invert_yaxis()
    _colour_labels(axes, colours)
    figure.legend(ncols=5, loc="outside upper center", frameon=False)
    return _png(figure)


def _distinct(values: Mapping[str, Sequence[float]]) -> list[float]:
    every = {round(float(v), 12) for points in values.values() for v in points}
    return sorted(every)


def shows_shares(values: Mapping[str, Sequence[float]]) -> bool:
    """Whether `distribution_figure` draws `values` as the shares of their values: at most
    `MAX_SHARE_VALUES` distinct values, with at least three runs for each.

    Examples
    --------
    >>> shows_shares({"exact": [0.0, 0.5, 0.5, 0.0, 0.5, 0.5]}), shows_shares({"a": [1.0, 2.0]})
    (True, False)
    """
    distinct = _distinct(values)
    count = sum(len(v) for v in values.values())
    return 0 < len(distinct) <= MAX_SHARE_VALUES and count >= 3 * len(distinct)


@literal_text
def distribution_figure(
    values: Mapping[str, Sequence[float]],
    label: str,
    log: bool = False,
    colours: Mapping[str, tuple[str, str]] | None = None,
) -> bytes:
    """The values of each kind of run (keys), as suits them: a box plot with every value as
    a dot in the kind's colour (on a log axis with `log`, where they span over 20 times);
    or, when the values take at most `MAX_SHARE_VALUES`
    distinct values (such as BARN's metric of 0 and 0.5) and there are at least three runs
    for each, a bar per kind of the share of its runs with each value. `label` names the
    measure."""
    plt = _pyplot()
    methods = [m for m in values if len(values[m])]
    distinct = _distinct({m: values[m] for m in methods})
    height = 0.9 + 0.45 * max(1, len(methods))
    figure, axes = plt.subplots(figsize=(7, height), layout="constrained")
    if shows_shares(values):
        _shares(figure, axes, {m: values[m] for m in methods}, distinct, label)
    elif methods:
        _boxes(axes, [np.asarray(values[m], dtype=float) for m in methods], methods, colours)
        # A log axis where the values span decades; a linear one reads better within one.
        if log and distinct[0] > 0 and distinct[-1] / distinct[0] > 20:
            _plain_log_axis(axes)
        axes.set_xlabel(label)
    else:
        axes.set_xlabel(label)
        axes.text(0.5, 0.5, "no values", ha="center", va="center", transform=axes.transAxes)
    _colour_labels(axes, colours)
    axes.grid(axis="x", alpha=0.3)
    return _png(figure)


def _plain_log_axis(axes) -> None:
    """A log x axis whose ticks read as decimals (0.01, 0.1): its default labels are
    formulas, which `literal_text` shows as their source."""
    from matplotlib import ticker

    axes.set_xscale("log")
    axes.xaxis.set_major_formatter(ticker.FuncFormatter(lambda value, _: f"{value:g}"))
    axes.xaxis.set_minor_formatter(ticker.NullFormatter())


def _boxes(axes, data: list[np.ndarray], methods: list[str], colours) -> None:
    plt = _pyplot()
    positions = np.arange(1, len(data) + 1)
    # Drawn by hand on horizontal lines: the boxplot keywords for orientation differ across
    # matplotlib versions.
    for row, points, method in zip(positions, data, methods, strict=True):
        colour = colours[method][0] if colours and method in colours else "#1d3557"
        low, q1, median, q3, high = np.percentile(points, [0, 25, 50, 75, 100])
        axes.plot([low, high], [row, row], color="#555", lw=1)
        axes.add_patch(plt.Rectangle((q1, row - 0.25), q3 - q1, 0.5, fc="#eef1f4", ec="#555"))
        jitter = np.linspace(-0.18, 0.18, len(points)) if len(points) > 1 else [0.0]
        alpha = 0.6 if len(points) < 500 else 0.25
        axes.plot(points, row + np.asarray(jitter), ".", ms=3, alpha=alpha, color=colour)
        axes.plot([median, median], [row - 0.3, row + 0.3], color="#111", lw=2)
    axes.set_yticks(positions, methods)
    axes.invert_yaxis()


def _shares(figure, axes, values, distinct: list[float], label: str) -> None:
    methods = list(values)
    left = np.zeros(len(methods))
    steps = np.linspace(0, len(_SHARE_GREYS) - 1, len(distinct)).round().astype(int)
    greys = [_SHARE_GREYS[k] for k in steps] if len(distinct) > 1 else [_SHARE_GREYS[2]]
    for value, grey in zip(distinct, greys, strict=True):
        share = np.array(
            [100 * np.mean(np.isclose(np.asarray(values[m], float), value)) for m in methods]
        )
        bars = axes.barh(methods, share, left=left, color=grey, edgecolor="white",
                         label=f"{value:g}")  # fmt: skip
        dark = grey in _SHARE_GREYS[2:]
        for bar, part in zip(bars, share, strict=True):
            if part >= 8:
                x = bar.get_x() + bar.get_width() / 2
                axes.text(x, bar.get_y() + bar.get_height() / 2, f"{value:g}: {part:.0f}%",
                          ha="center", va="center", fontsize=8,
                          color="white" if dark else "#111")  # fmt: skip
        left += share
    axes.set_xlim(0, 100)
    axes.set_xlabel(f"runs [%] by value of {label}")
    axes.invert_yaxis()
    figure.legend(ncols=len(distinct), loc="outside upper center", frameon=False,
                  title=label, title_fontsize="small")  # fmt: skip


@dataclass(frozen=True, slots=True)
class FieldRun:
    """One run drawn on its world's field.

    Attributes
    ----------
    kind : str
        Its kind's label, in the legend.
    style : tuple of str
        Its kind's colour and line style (`kind_styles`).
    planned : ndarray or None
        Points (n, 2) [m] of the path it planned; None if it found none.
    driven : ndarray or None
        Points (m, 2) [m] it drove (from its trace); None if no trace was recorded.
    contacts : ndarray
        Points (k, 2) [m] where it first touched something, one per contact episode.
    """

    kind: str
    style: tuple[str, str]
    planned: np.ndarray | None
    driven: np.ndarray | None
    contacts: np.ndarray


def path_points(plan: planner.Plan | None) -> np.ndarray | None:
    """Points (n, 2) [m] that draw `plan`'s path, or None if it has none."""
    if plan is None or plan.trajectory is None:
        return None
    return np.vstack([segment_points(s) for s in plan.trajectory.segments])


@literal_text
def field_figure(scenario: Scenario, runs: Sequence[FieldRun]) -> bytes:
    """A scenario's field from above: walls, obstacles, start (a ring) and goal (a star), and
    for each run its planned path (a line, the first run's widest so that coinciding paths
    all show), the path it drove (a wide translucent band of
    the same colour, where traced) and its contacts (crosses); the legend, below the field so
    that it covers nothing, names the driven band and the contacts only where there are some."""
    plt = _pyplot()
    from matplotlib.lines import Line2D

    points = [np.asarray(scenario.robot.start), np.asarray(scenario.goal.position)]
    for run in runs:
        points += [p for p in (run.planned, run.driven) if p is not None and len(p)]
    xy = np.vstack(points)
    low, high = xy.min(axis=0), xy.max(axis=0)
    for obstacle in scenario.obstacles:
        low = np.minimum(low, np.subtract(obstacle.center, obstacle.radius))
        high = np.maximum(high, np.add(obstacle.center, obstacle.radius))
    bounds = scenario.field.bounds
    if bounds is not None:
        low, high = np.minimum(low, bounds[:2]), np.maximum(high, bounds[2:])
    span = np.maximum(high - low, 1e-3)
    pad = 0.04 * span.max()
    aspect = (span[0] + 2 * pad) / (span[1] + 2 * pad)
    width = 4.6
    legend_rows = 2 + (len(runs) + 5) // 2
    height = float(np.clip(width / aspect, 2.4, 7.5)) + 0.22 * legend_rows + 0.2
    figure, axes = plt.subplots(figsize=(width, height), layout="constrained")
    from matplotlib.collections import PatchCollection

    # One collection: a BARN world's hundreds of disks drawn at once.
    disks = [plt.Circle(o.center, o.radius) for o in scenario.obstacles]
    axes.add_collection(PatchCollection(disks, facecolor=_OBSTACLE_COLOUR, edgecolor="none"))
    if bounds is not None:
        xmin, ymin, xmax, ymax = bounds
        axes.add_patch(plt.Rectangle((xmin, ymin), xmax - xmin, ymax - ymin, fill=False, lw=2.5,
                                     ec=_WALL_COLOUR))  # fmt: skip
    handles = []
    for rank, run in enumerate(runs):
        colour, dash = run.style
        # The first run's path widest and lowest: where paths coincide, each shows inside the
        # one before.
        width = 1.5 + 1.5 * (len(runs) - 1 - rank)
        if run.planned is not None:
            axes.plot(*run.planned.T, color=colour, ls=dash, lw=width, zorder=3,
                      solid_capstyle="round")  # fmt: skip
        if run.driven is not None and len(run.driven):
            # A wide translucent band under the planned paths: where they coincide, both show.
            axes.plot(*run.driven.T, color=colour, lw=width + 5, alpha=0.3, zorder=2,
                      solid_capstyle="round")  # fmt: skip
        if len(run.contacts):
            axes.plot(*np.asarray(run.contacts).T, "X", color=CONTACT_COLOUR, mec="white",
                      mew=0.8, ms=9, zorder=6)  # fmt: skip
        handles.append(Line2D([], [], color=colour, ls=dash, lw=2, label=run.kind))
    axes.plot(*scenario.robot.start, "o", ms=8, mfc="white", mec=START_COLOUR, mew=2, zorder=5)
    axes.plot(*scenario.goal.position, "*", ms=14, color=GOAL_COLOUR, mec="#111", mew=0.7,
              zorder=5)  # fmt: skip
    axes.set_xlim(low[0] - pad, high[0] + pad)
    axes.set_ylim(low[1] - pad, high[1] + pad)
    axes.set_aspect("equal", adjustable="box")
    axes.tick_params(labelsize=7)
    handles.append(Line2D([], [], color="#444", lw=1.8, label="planned"))
    if any(run.driven is not None and len(run.driven) for run in runs):
        handles.append(Line2D([], [], color="#444", lw=5.5, alpha=0.3, label="driven"))
    handles += [
        Line2D([], [], marker="o", ls="none", mfc="white", mec=START_COLOUR, mew=2, label="start"),
        Line2D([], [], marker="*", ls="none", color=GOAL_COLOUR, mec="#111", ms=11, label="goal"),
    ]  # fmt: skip
    if any(len(run.contacts) for run in runs):
        handles.append(Line2D([], [], marker="X", ls="none", color=CONTACT_COLOUR, mec="white",
                              ms=9, label="contact"))  # fmt: skip
    # Long names (a method and a robot) in two columns, so that none runs off the figure.
    columns = 2 if max((len(run.kind) for run in runs), default=0) > 18 else 3
    figure.legend(handles=handles, loc="outside lower center", ncols=columns, fontsize=7,
                  frameon=False)  # fmt: skip
    return _png(figure)
