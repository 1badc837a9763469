"""Figures of a sweep's results for its report: statuses, distributions per method, and one
world's field with every method's path. matplotlib is imported on first use."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

import planner
from sim.core.text import printable
from sim.media.figures import literal_text, png_bytes, segment_points

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = ["distribution_figure", "field_figure", "status_figure"]

_STATUS_COLOURS = {
    "arrived": "#2a9d8f",
    "collided": "#e63946",
    "timeout": "#f4a261",
    "no_path": "#6c757d",
    "error": "#222222",
}
_METHOD_COLOURS = ("#1d3557", "#e76f51", "#2a9d8f", "#8338ec", "#ffb703")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(figure) -> bytes:
    try:
        return png_bytes(figure, dpi=100, bbox_inches="tight")
    finally:
        _pyplot().close(figure)


@literal_text
def status_figure(rates: Mapping[str, Mapping[str, float]]) -> bytes:
    """Stacked horizontal bars: per method (keys), the share [%] of each status."""
    plt = _pyplot()
    methods = list(rates)
    figure, axes = plt.subplots(figsize=(7, 0.5 + 0.45 * len(methods)))
    left = np.zeros(len(methods))
    names = [printable(m) for m in methods]
    for status, colour in _STATUS_COLOURS.items():
        share = np.array([100 * rates[m].get(status, 0.0) for m in methods])
        axes.barh(names, share, left=left, color=colour, label=status)
        left += share
    axes.set_xlim(0, 100)
    axes.set_xlabel("runs [%]")
    axes.invert_yaxis()
    axes.legend(ncol=5, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    return _png(figure)


@literal_text
def distribution_figure(
    values: Mapping[str, Sequence[float]], label: str, log: bool = False
) -> bytes:
    """Box plots of `values` per method (keys), with every value as a dot; `label` names the
    axis."""
    plt = _pyplot()
    methods = [m for m in values if len(values[m])]
    figure, axes = plt.subplots(figsize=(7, 0.6 + 0.5 * max(1, len(methods))))
    if methods:
        data = [np.asarray(values[m], dtype=float) for m in methods]
        positions = np.arange(1, len(data) + 1)
        # Drawn as vertical boxes' statistics on horizontal lines: the boxplot keywords for
        # orientation differ across matplotlib versions.
        for row, points in zip(positions, data, strict=True):
            low, q1, median, q3, high = np.percentile(points, [0, 25, 50, 75, 100])
            axes.plot([low, high], [row, row], color="#555", lw=1)
            axes.add_patch(_pyplot().Rectangle((q1, row - 0.25), q3 - q1, 0.5, fc="#dfe7f1",
                                               ec="#555"))  # fmt: skip
            axes.plot([median, median], [row - 0.25, row + 0.25], color="#e63946", lw=2)
        axes.set_yticks(positions, [printable(m) for m in methods])
        for row, points in enumerate(data, start=1):
            jitter = np.linspace(-0.15, 0.15, len(points)) if len(points) > 1 else [0.0]
            axes.plot(points, row + np.asarray(jitter), ".", alpha=0.5, color="#1d3557")
        axes.invert_yaxis()
    if log:
        axes.set_xscale("log")
    axes.set_xlabel(label)
    axes.grid(axis="x", alpha=0.3)
    return _png(figure)


@literal_text
def field_figure(scenario: Scenario, plans: Mapping[str, planner.Plan | None], title: str) -> bytes:
    """A scenario's field from above: walls, obstacles, start, goal and each method's path."""
    plt = _pyplot()
    figure, axes = plt.subplots(figsize=(4.5, 4.5))
    for obstacle in scenario.obstacles:
        axes.add_patch(plt.Circle(obstacle.center, obstacle.radius, color="#8d99ae"))
    bounds = scenario.field.bounds
    if bounds is not None:
        xmin, ymin, xmax, ymax = bounds
        axes.add_patch(
            plt.Rectangle((xmin, ymin), xmax - xmin, ymax - ymin, fill=False, lw=3, ec="#333")
        )
    for colour, (method, plan) in zip(_METHOD_COLOURS * 4, plans.items(), strict=False):
        if plan is None or plan.trajectory is None:
            continue
        points = np.vstack([segment_points(s) for s in plan.trajectory.segments])
        axes.plot(points[:, 0], points[:, 1], color=colour, lw=1.6, label=printable(method))
    axes.plot(*scenario.robot.start, "o", color="#2a9d8f", label="start")
    axes.plot(*scenario.goal.position, "*", ms=12, color="#e63946", label="goal")
    axes.set_aspect("equal")
    axes.autoscale_view()
    axes.set_title(printable(title), fontsize=9)
    axes.legend(fontsize=7, loc="best")
    return _png(figure)
