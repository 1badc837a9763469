"""The plan plot and the compare chart as images: the field fills its axes at any world size,
paths that coincide all show, the legends say what is drawn, walls frame the field."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from scipy import ndimage

from sim.core.scenario import load_scenario, parse_scenario
from sim.experiments.compare import compare
from sim.media.figures import comparison_figure, plan_figure, segment_points
from tests import ROOT

CORRIDOR = ROOT / "examples" / "corridor.toml"
OBSTACLE_GREY = 0.8 * np.array(to_rgb("#8c8c8c")) * 255 + 0.2 * 255  # alpha 0.8 on white


def _pixels(figure) -> np.ndarray:
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].astype(int)


def _box(axes, image) -> tuple[int, int, int, int]:
    """The axes' frame in image pixels: (left, top, right, bottom)."""
    extent = axes.get_window_extent()
    height = image.shape[0]
    return (
        round(extent.x0),
        round(height - extent.y1),
        round(extent.x1),
        round(height - extent.y0),
    )


def _filled_obstacles(image, box) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of the filled obstacles' pixels inside `box`, in blobs of 30 or more."""
    left, top, right, bottom = box
    inside = image[top:bottom, left:right]
    mask = np.abs(inside - OBSTACLE_GREY).max(axis=-1) <= 4
    labels, count = ndimage.label(mask)
    sizes = np.bincount(labels.ravel(), minlength=count + 1)
    rows, columns = np.nonzero(mask & (sizes[labels] >= 30))
    return rows, columns


def _pixel(axes, image, points) -> np.ndarray:
    """(column, row) image pixels of data `points` (n, 2)."""
    display = axes.transData.transform(np.asarray(points, dtype=float))
    return np.column_stack([display[:, 0], image.shape[0] - display[:, 1]])


def _colour_near(image, pixels, colour, reach: int, tolerance: float = 40.0) -> np.ndarray:
    target = np.array(to_rgb(colour)) * 255
    hits = []
    for column, row in np.rint(pixels).astype(int):
        patch = image[row - reach : row + reach + 1, column - reach : column + reach + 1]
        hits.append(bool((np.linalg.norm(patch - target, axis=-1) < tolerance).any()))
    return np.array(hits)


def test_the_corridor_plot_fills_its_axes():
    scenario = load_scenario(CORRIDOR)
    plan = scenario.plan("exact")
    figure = plan_figure(scenario, plan)
    image = _pixels(figure)
    axes = figure.axes[0]
    left, top, right, bottom = box = _box(axes, image)
    rows, columns = _filled_obstacles(image, box)
    assert len(rows) > 1000
    # The cylinders of the 10 m x 2.6 m field span the axes both ways: no blank half. They
    # cover x = 0.9 to 8.7 m of the 9.4 m from start to goal.
    assert np.ptp(columns) > 0.7 * (right - left)
    assert np.ptp(rows) > 0.7 * (bottom - top)
    # And the figure is shaped like the field, not 8 x 6.5 inches.
    width, height = figure.get_size_inches()
    assert height < 0.65 * width


def test_a_plot_without_a_path_lists_no_chosen_path():
    ring = [
        {"center": [3.0 + 0.6 * np.cos(a), 0.6 * np.sin(a)], "radius": 0.25}
        for a in np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    ]
    walled = parse_scenario(
        {"robot": {"start": [0.0, 0.0]}, "goal": {"position": [3.0, 0.0]}, "obstacles": ring},
        "walled.toml",
    )
    plan = walled.plan("tangent-graph")
    assert not plan.found
    labels = [text.get_text() for text in plan_figure(walled, plan).legends[0].get_texts()]
    assert "chosen path" not in labels and "candidate paths" in labels
    found = load_scenario(CORRIDOR)
    labels = [t.get_text() for t in plan_figure(found, found.plan("exact")).legends[0].get_texts()]
    assert "chosen path" in labels


def test_walls_frame_the_plot():
    scenario = load_scenario(CORRIDOR)
    walls = (0.0, 0.0, 10.0, 2.6)
    figure = plan_figure(scenario, scenario.plan("exact"), walls=walls)
    axes = figure.axes[0]
    (x0, x1), (y0, y1) = axes.get_xlim(), axes.get_ylim()
    assert x0 < 0.0 and x1 > 10.0 and y0 < 0.0 and y1 > 2.6
    # A margin of a few per cent, no more.
    assert (x1 - x0) < 1.1 * 10.0 and (y1 - y0) < 2.6 + 0.1 * 10.0
    image = _pixels(figure)
    along = np.column_stack([np.linspace(0.5, 9.5, 20), np.full(20, 2.6)])
    assert _colour_near(image, _pixel(axes, image, along), "#3c2d1e", 1).all()
    labels = [text.get_text() for text in figure.legends[0].get_texts()]
    assert "wall" in labels


SHARED = parse_scenario(
    {
        "name": "shared",
        "robot": {"start": [0.0, 0.0]},
        "goal": {"position": [4.0, 0.0]},
        "obstacles": [{"center": [2.0, 0.15], "radius": 0.4}],
        "compare": {"targets": [[4.0, 0.0], [4.0, 0.8]], "methods": ["tangent-graph", "exact"]},
    },
    "shared.toml",
)


@pytest.fixture(scope="module")
def shared():
    comparison = compare(SHARED, simulate=False, repeats=1)
    return comparison, comparison_figure(comparison)


def test_coinciding_paths_both_show_in_the_compare_chart(shared):
    comparison, figure = shared
    tangent, exact = comparison.row(1, "tangent-graph"), comparison.row(1, "exact")
    # The two methods find the same path to T1: the case where one would hide the other.
    assert tangent.path_length == pytest.approx(exact.path_length, abs=1e-9)
    image = _pixels(figure)
    field = next(a for a in figure.axes if a.get_title() == "paths to each target")
    points = np.concatenate([segment_points(s) for s in tangent.trajectory.segments])
    samples = np.concatenate([np.linspace(a, b, 12) for a, b in itertools.pairwise(points)])
    pixels = _pixel(field, image, samples)
    # tangent-graph's blue shows within a pixel of every point, on the dashes of exact's line.
    assert _colour_near(image, pixels, "#1f77b4", 1).mean() > 0.97
    assert _colour_near(image, pixels, "#555555", 1, tolerance=60.0).mean() > 0.3


def test_the_compare_field_panel_is_not_half_empty(shared):
    _, figure = shared
    image = _pixels(figure)
    field = next(a for a in figure.axes if a.get_title() == "paths to each target")
    left, top, right, bottom = _box(field, image)
    # Everything drawn (inflated disk, paths, start, targets) spans most of the panel.
    inside = image[top + 3 : bottom - 3, left + 3 : right - 3]
    drawn = (inside < 200).any(axis=-1)
    rows, columns = np.nonzero(drawn)
    assert np.ptp(columns) > 0.85 * (right - left - 6)
    assert np.ptp(rows) > 0.85 * (bottom - top - 6)


def test_every_compare_panel_has_its_legend_and_exact_is_not_a_tree(shared):
    comparison, figure = shared
    for axes in figure.axes:
        assert axes.get_legend() is not None or "arrival" in axes.get_title(), axes.get_title()
    trees = [a for a in figure.axes if a.get_title().startswith(("(c)", "(d)"))]
    assert len(trees) == 2
    for axes in trees:
        names = [text.get_text() for text in axes.get_legend().get_texts()]
        assert names == ["tangent-graph"]
        assert "exact" in axes.get_legend().get_title().get_text()
        # One bar per target, of tangent-graph only.
        assert len(axes.patches) == len(comparison.targets)
    assert figure.get_suptitle().startswith("shared: 2 methods to 2 targets")
