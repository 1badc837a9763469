"""The picture of a navigator's run: the world it could not see, the map it built as it went,
the scans that made it replan, every path it planned and the path it drove.

`NavigationTrace` observes the run (the driven poses, and a scan now and then for a
navigator that keeps none of its own); `render_navigation` draws it into a PNG. matplotlib is
imported on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from sim.core.loop import Ending, Observation, RunObserver
from sim.core.sensors import LIDAR
from sim.media.figures import _aspect, _field_limits, _frame_field, _png, segment_points

if TYPE_CHECKING:
    from sim.core.scenario import Scenario
    from sim.core.world import World

__all__ = ["NavigationTrace", "navigation_figure", "render_navigation"]

_WORLD = "#d0d0d0"
_DRIVEN = "#1f4fbf"
_SCAN = "#e6550d"
_CONTACT = "#d62728"


class NavigationTrace(RunObserver):
    """Records what the figure draws: the robot's positions (every step) and a scan every
    `scan_every` [s].

    Parameters
    ----------
    scan_every : float
        Time [s] between two scans kept.
    """

    def __init__(self, scan_every: float = 2.0) -> None:
        self.positions: list[tuple[float, float]] = []
        self.scans: list[tuple[float, np.ndarray]] = []
        self._every = float(scan_every)
        self._next = 0.0

    def observe(self, world: World, observation: Observation) -> Ending | None:
        state = observation.state
        self.positions.append((state.x, state.y))
        reading = observation.readings.get(LIDAR)
        if reading is not None and reading.time >= self._next - 1e-9:
            self.scans.append((reading.time, reading.value.points()))
            self._next = reading.time + self._every
        return None


def render_navigation(
    scenario: Scenario, navigator: Any, trace: NavigationTrace, result, dpi: int = 130
) -> bytes:
    """Draw the run (see `navigation_figure`) and return the PNG."""
    return _png(navigation_figure(scenario, navigator, trace, result), dpi)


def navigation_figure(scenario: Scenario, navigator: Any, trace: NavigationTrace, result):
    """The figure of a navigator's run.

    The world's disks are pale: the navigator never saw them as such. Over them: the disks
    it mapped (``mapped_disks``), outlined in the colour of the time each was first seen,
    or the costmap cells it marked (``mapped_points``); every path it planned (``events``
    of `sim.core.replan.ReplanNavigator`, ``plans`` of `sim.core.dwa.DWANavigator`) in the
    colour of its time; the scans that made it replan (or those `trace` kept) as dots; and
    the path it drove, bold, with its contacts.

    Parameters
    ----------
    scenario : Scenario
        The world, start and goal.
    navigator : object
        The navigator after the run.
    trace : NavigationTrace
        What the run recorded.
    result : sim.core.runner.RunResult
        The run's outcome, for the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib import colormaps
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    end = max(result.steps * float(scenario.sim.timestep), 1e-9)
    colours = colormaps["viridis"]
    norm = Normalize(0.0, end)
    driven = np.asarray(trace.positions, dtype=float).reshape(-1, 2)
    disks = [(o.center, o.radius) for o in scenario.obstacles]
    walls = scenario.field.bounds
    limits = _field_limits([scenario.robot.start, scenario.goal.position, *driven], disks, walls)
    height = float(np.clip(7.0 / _aspect(limits) + 2.0, 4.0, 12.0))
    figure = Figure(figsize=(7.5, height), layout="constrained")
    axes = figure.add_subplot()
    axes.add_collection(PatchCollection(
        [Circle(c, r) for c, r in disks], facecolor=_WORLD, edgecolor="none", zorder=1,
    ))  # fmt: skip

    mapped = getattr(navigator, "mapped_disks", None)
    if mapped is not None and len(mapped):
        first = getattr(getattr(navigator, "map", None), "first_seen", np.zeros(len(mapped)))
        axes.add_collection(PatchCollection(
            [Circle(d[:2], d[2]) for d in mapped], facecolor="none",
            edgecolor=colours(norm(first)), lw=0.9, zorder=3,
        ))  # fmt: skip
    marks = getattr(navigator, "mapped_points", None)
    if marks is not None and len(marks):
        axes.plot(marks[:, 0], marks[:, 1], "s", color="#444444", ms=1.2, zorder=3)

    plans = _plans(navigator)
    if plans:
        lines = [points for _, points in plans]
        axes.add_collection(LineCollection(
            lines, colors=[colours(norm(t)) for t, _ in plans], linewidths=1.1, zorder=4,
            alpha=0.9,
        ))  # fmt: skip
    scans = _scans(navigator, trace)
    for t, points in scans:
        axes.plot(points[:, 0], points[:, 1], ".", color=colours(norm(t)), ms=1.5, zorder=2)

    if len(driven):
        axes.plot(driven[:, 0], driven[:, 1], color=_DRIVEN, lw=2.4, zorder=5)
    for contact in result.contacts:
        axes.plot(*contact.point[:2], "o", color=_CONTACT, ms=7, zorder=6)
    start, goal = np.array(scenario.robot.start), np.array(scenario.goal.position)
    axes.plot(*start, "o", color="#2ca02c", ms=8, zorder=6)
    axes.plot(*goal, "*", color="#1f1f1f", ms=14, zorder=6)
    _frame_field(axes, limits, walls)
    figure.colorbar(_mappable(colours, norm), ax=axes, shrink=0.6, label="time seen / planned [s]")
    axes.set_title(_title(scenario, result))
    legend = [
        Line2D([], [], marker="o", ls="none", color=_WORLD, ms=9, label="world (unseen)"),
        Line2D([], [], color=_DRIVEN, lw=2.4, label="driven"),
        Line2D([], [], color=colours(0.6), lw=1.1, label="planned paths"),
        Line2D([], [], marker=".", ls="none", color=colours(0.6), label="scans"),
    ]
    if mapped is not None:
        legend.insert(1, Line2D([], [], marker="o", ls="none", mfc="none",
                                color=colours(0.6), ms=9, label="mapped disks"))  # fmt: skip
    if marks is not None:
        legend.insert(1, Line2D([], [], marker="s", ls="none", color="#444444", ms=3,
                                label="marked cells"))  # fmt: skip
    figure.legend(handles=legend, loc="outside lower center", ncols=3, fontsize="small",
                  frameon=False)  # fmt: skip
    return figure


def _plans(navigator: Any) -> list[tuple[float, np.ndarray]]:
    """(time, points (n, 2)) of every path the navigator planned."""
    events = getattr(navigator, "events", None)
    if events is not None:
        return [
            (event.time, np.concatenate([segment_points(s) for s in event.trajectory.segments]))
            for event in events
            if event.trajectory is not None
        ]
    plans = getattr(navigator, "plans", None)
    return [(t, np.asarray(points)) for t, points in plans] if plans else []


def _scans(navigator: Any, trace: NavigationTrace) -> list[tuple[float, np.ndarray]]:
    events = getattr(navigator, "events", None)
    if events:
        return [(event.time, event.scan) for event in events if len(event.scan)]
    return trace.scans


def _mappable(colours, norm):
    from matplotlib.cm import ScalarMappable

    return ScalarMappable(norm=norm, cmap=colours)


def _title(scenario: Scenario, result) -> str:
    outcome = str(result.status)
    if result.arrival_time is not None:
        outcome += f" in {result.arrival_time:.2f} s"
    parts = [f"{scenario.name}: {result.navigator}, {outcome}"]
    details = []
    if result.replans is not None:
        details.append(f"{result.replans} replans")
    if result.map_error is not None:
        error = result.map_error
        details.append(
            f"map {error.mapped} disks: {error.missed} of {error.seen} seen missed, "
            f"{error.invented} invented, {error.duplicates} twice"
        )
    if result.cycle_time_mean is not None:
        details.append(f"cycle {1e3 * result.cycle_time_mean:.2g} ms")
    if details:
        parts.append("; ".join(details))
    return "\n".join(parts)
