"""A sweep's results as one self-contained HTML page, a results browser that opens without a
network, and a CSV of its runs.

The page: the runs' metadata (robots and speeds, navigators, metric versions, the versions
that made them, when and by which command); a summary per kind of run, grouped by robot,
speed and metric version; figures that suit their data; every run in one table that sorts
and filters; and the worst worlds drawn first, each with every run's planned and driven
path, its contacts, and its video where one was recorded. A kind of run keeps one colour
everywhere (`sim.media.sweep_figures.kind_styles`).
"""

from __future__ import annotations

import base64
import csv
import html
import io
import os
import re
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import planner
from sim.core.output import csv_table
from sim.core.resources import DEFAULT_MAX_DISKS
from sim.core.scenario import Scenario, load_scenario
from sim.core.status import STATUSES, RunStatus
from sim.core.text import plural, printable
from sim.errors import BadInputError
from sim.experiments.recorded import now
from sim.experiments.results import read_results
from sim.experiments.sweep import (
    ERROR,
    REFERENCE_METHOD,
    MethodSummary,
    length_ratio_list,
    run_kinds,
    summarize,
    world_of,
)
from sim.experiments.worlds.generate import spec_from_params
from sim.experiments.writers.report_assets import SCRIPT, STYLE
from sim.versions import describe, made_with, versions

__all__ = [
    "ALL_WORLDS",
    "CSV_COLUMNS",
    "CSV_KIND",
    "find_world",
    "kinds_of",
    "report_csv",
    "report_html",
    "worst_worlds",
]

#: Columns of the CSV, one row per run.
CSV_COLUMNS = (
    "id", "world", "method", "kind", "robot", "speed", "navigator", "metric_version", "status",
    "arrival_time", "ideal_time", "planned_length", "length_over_exact", "plan_time_s",
    "contacts", "first_contact_time", "first_contact_x", "first_contact_y", "min_clearance",
    "nav_metric", "date", "trace", "video",
)  # fmt: skip

#: `report_html`'s ``worst`` for a card for every world.
ALL_WORLDS = -1

_STATUSES = (*STATUSES, ERROR)
_MISSING = "–"
# Points of a driven path drawn in a card; a trace has one per physics step.
_MAX_DRAWN_POINTS = 1500


def kinds_of(records: Sequence[dict[str, Any]]) -> list[str]:
    """The kind of run of each record, as the report names and colours it: `run_kinds`
    (the method or navigator, and the robot and speed when there are several), and the
    metric version when the records hold several."""
    labels = run_kinds(records)
    metrics = {r.get("metric_version") for r in records if r.get("status") != ERROR}
    if len(metrics) > 1:
        labels = [
            f"{label} · metric {record.get('metric_version') or _MISSING}"
            for label, record in zip(labels, records, strict=True)
        ]
    # Drawn in figures as well as written: a name that is not valid text is shown escaped.
    return [printable(label) for label in labels]


def _ordered_kinds(records: Sequence[dict[str, Any]], kinds: Sequence[str]) -> list[str]:
    """The kinds of run in an order that does not hang on which run finished first: by
    robot, speed and metric version, then the built-in methods in their order, then name.
    Colours are given in this order, so one sweep's report colours alike every time."""
    first: dict[str, dict[str, Any]] = {}
    for record, kind in zip(records, kinds, strict=True):
        if kind not in first or first[kind].get("status") == ERROR:
            first[kind] = record

    def key(kind: str) -> tuple:
        record = first[kind]
        method = str(record.get("method", ""))
        rank = planner.METHODS.index(method) if method in planner.METHODS else len(planner.METHODS)
        speed = record.get("speed")
        version = record.get("metric_version")
        return (
            str(record.get("robot") or ""), speed if isinstance(speed, int | float) else -1.0,
            version if isinstance(version, int) else -1, rank, method, kind,
        )  # fmt: skip

    return sorted(first, key=key)


def _first_contact(record: dict[str, Any]) -> dict[str, Any] | None:
    contacts = record.get("contacts") or ()
    return min(contacts, key=lambda c: c.get("time", 0.0)) if contacts else None


#: What the report's CSV is, for ``report`` to tell whether it may replace a file.
CSV_KIND = csv_table(CSV_COLUMNS[:3])

# A cell a spreadsheet would run as a formula starts with one of these (OWASP's list).
_FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def _csv_value(value: Any) -> Any:
    """A CSV cell: empty for None; a string as printable text, with a ``'`` before one that
    a spreadsheet would take for a formula."""
    if value is None:
        return ""
    if isinstance(value, str):
        text = printable(value)
        return "'" + text if text.startswith(_FORMULA_STARTS) else text
    return value


def report_csv(records: Sequence[dict[str, Any]]) -> str:
    """One CSV row per run, `CSV_COLUMNS`; ``contacts`` is their count, ``first_contact_*``
    the time [s] and place [m] of the first, missing values empty. Numbers are written as
    the shortest decimal of their float."""
    ratios = length_ratio_list(records)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for record, ratio, kind in zip(records, ratios, kinds_of(records), strict=True):
        first = _first_contact(record)
        point = (first or {}).get("point") or (None, None)
        row = {
            **record, "world": world_of(record), "kind": kind, "length_over_exact": ratio,
            "contacts": len(record.get("contacts") or ()),
            "first_contact_time": (first or {}).get("time"),
            "first_contact_x": point[0], "first_contact_y": point[1],
        }  # fmt: skip
        writer.writerow([_csv_value(row.get(c)) for c in CSV_COLUMNS])
    return buffer.getvalue()


def worst_worlds(records: Sequence[dict[str, Any]], count: int) -> list[str]:
    """The `count` worlds to look at first (all of them for `ALL_WORLDS`): most runs that did
    not arrive, then the largest length over `exact`'s, then name."""
    score: dict[str, list[float]] = {}
    for record, ratio in zip(records, length_ratio_list(records), strict=True):
        world = world_of(record)
        failed, worst = score.setdefault(world, [0, 1.0])
        score[world] = [
            failed + (record.get("status") != RunStatus.ARRIVED),
            max(worst, ratio if ratio is not None else 1.0),
        ]
    ranked = sorted(score, key=lambda world: (-score[world][0], -score[world][1], world))
    return ranked if count == ALL_WORLDS else ranked[: max(count, 0)]


def find_world(
    record: dict[str, Any],
    folders: Sequence[Path],
    barn_worlds: Callable[[str], Any] | None = None,
    *,
    as_named: bool = False,
) -> Scenario | None:
    """The scenario a record ran, with the ``--set`` values it ran with: drawn again from its
    ``generator``, rebuilt from its BARN world (`barn_worlds(source)` gives the worlds of a
    source, by index through ``get``; see `sim.experiments.challenge.row_scenario`), or its
    file found in one of `folders`, or first as named (from the current folder) if
    `as_named`; None if none works."""
    overrides = record.get("overrides") or None
    generator = record.get("generator")
    if generator is not None:
        params = {k: v for k, v in generator.items() if k != "index"}
        return spec_from_params(params).scenario(int(generator["index"]), overrides)
    if "barn" in record and barn_worlds is not None:
        from sim.experiments.challenge import row_scenario

        return row_scenario(record, barn_worlds)
    name = world_of(record)
    for folder in (Path(), *folders) if as_named else folders:
        path = folder / name
        if path.is_file():
            return load_scenario(path, overrides)
    return None


class _FolderWorlds:
    """The BARN worlds of a folder, each read when first asked for: a card needs a few."""

    def __init__(self, folder: str) -> None:
        self._folder = folder
        self._read: dict[int, Any] = {}

    def get(self, index: int) -> Any:
        if index not in self._read:
            from sim.experiments.worlds.barn import read_world

            self._read[index] = read_world(self._folder, index)
        return self._read[index]


class _BarnWorlds:
    """The BARN worlds of each source: the bundled ones, or a folder's, read as needed."""

    def __init__(self) -> None:
        self._sources: dict[str, Any] = {}

    def __call__(self, source: str) -> Any:
        if source not in self._sources:
            from sim.experiments.challenge import BUNDLED
            from sim.experiments.worlds.barn import bundled_worlds

            if source == BUNDLED:
                self._sources[source] = bundled_worlds()
            elif Path(source).is_dir():
                self._sources[source] = _FolderWorlds(source)
            else:
                self._sources[source] = {}
        return self._sources[source]


# --- pieces of the page ---------------------------------------------------------------------


def _e(text: Any) -> str:
    """Any text of a record as HTML: printable (`sim.core.text.printable`), escaped."""
    return html.escape(printable(str(text)))


def _image(png: bytes, alt: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return f'<img alt="{_e(alt)}" src="data:image/png;base64,{data}">'


def _number(value: float | None, digits: int = 3, scale: float = 1.0) -> str:
    return _MISSING if value is None else f"{value * scale:.{digits}f}"


def _swatch(style: tuple[str, str]) -> str:
    """A square of a kind's colour: a class per colour (`_colour_classes`), not a style per
    element, so that a page of 10 000 runs styles quickly."""
    return f'<i class="sw c{style[0][1:]}"></i>'


def _status(status: Any) -> str:
    from sim.media.sweep_figures import STATUS_COLOURS

    name = str(status) if str(status) in STATUS_COLOURS else "error"
    return f'<span class="st s-{name}">{_e(status)}</span>'


def _colour_classes(styles: Mapping[str, tuple[str, str]]) -> str:
    """The rules of the colour classes of `_swatch` and `_status`."""
    from sim.media.sweep_figures import STATUS_COLOURS

    kinds = dict.fromkeys(colour for colour, _ in styles.values())
    rules = [f".c{colour[1:]} {{ --c: {colour}; }}" for colour in kinds]
    rules += [f".s-{name} {{ --c: {colour}; }}" for name, colour in STATUS_COLOURS.items()]
    return "\n".join(rules)


def _robot(record: dict[str, Any]) -> str:
    robot, speed = record.get("robot"), record.get("speed")
    if not robot:
        return "robot not recorded"
    return f"{robot} at {speed:g} m/s" if isinstance(speed, int | float) else str(robot)


def _group(record: dict[str, Any]) -> str:
    version = record.get("metric_version")
    metric = f" · BARN metric {version}" if version is not None else ""
    return _robot(record) + metric


def _counted(values: Sequence[Any], unknown: str = "not recorded") -> str:
    counts = Counter(values)
    parts = [f"{_e(unknown if value is None else value)} ({n} runs)" for value, n in
             counts.items()]  # fmt: skip
    return "; ".join(parts)


def _dates(records: Sequence[dict[str, Any]]) -> str:
    dates = sorted(r["date"] for r in records if isinstance(r.get("date"), str))
    missing = len(records) - len(dates)
    if not dates:
        return "not recorded (rows written before sweeps recorded it)"
    text = dates[0] if dates[0] == dates[-1] else f"{dates[0]} to {dates[-1]}"
    return _e(text) + (f"; not recorded for {missing} runs" if missing else "")


def _commands(records: Sequence[dict[str, Any]]) -> str:
    commands = [r.get("command") for r in records]
    if not any(commands):
        return "not recorded (rows written before sweeps recorded it)"
    counts = Counter(commands)
    return "<br>".join(
        ("not recorded" if c is None else f"<code>{_e(c)}</code>") + f" ({n} runs)"
        for c, n in counts.items()
    )


def _header(records: Sequence[dict[str, Any]], names: Sequence[str], kinds: Sequence[str]) -> str:
    worlds = len({world_of(r) for r in records})
    ran = [r for r in records if r.get("status") != ERROR]
    navigators = [r.get("navigator") or None for r in ran]
    metrics = [r.get("metric_version") for r in ran]
    metric = _counted(metrics, "no BARN metric") if any(m is not None for m in metrics) else "none"
    made = "; ".join(made_with(records))
    rows = [
        ("Runs", f"{plural(len(records), 'run')} on {plural(worlds, 'world')}, "
                 f"{plural(len(set(kinds)), 'kind')} of run"),
        ("Robots", _counted([_robot(r) for r in ran]) or "none ran"),
        ("Navigators", _counted(navigators)),
        ("Metric", metric),
        ("Made with", _e(made)),
        ("Dates", _dates(records)),
        ("Commands", _commands(records)),
        ("This report", f"{_e(describe(versions()))}, {_e(now())}, from "
                        f"{_e(', '.join(names))}"),
    ]  # fmt: skip
    items = "".join(f"<dt>{title}</dt><dd>{text}</dd>" for title, text in rows)
    title = _e(", ".join(Path(n).name for n in names))
    nav = (
        '<nav><a href="#summary">Summary</a><a href="#figures">Figures</a>'
        '<a href="#runs-section">Runs by world</a><a href="#worlds">Worst worlds</a></nav>'
    )
    return f'<header><h1>Sweep report: {title}</h1>{nav}<dl class="meta">{items}</dl></header>'


_SUMMARY_HEADS = (
    "kind of run", "navigator", "runs", "success", "collided", "timeout", "no path", "error",
    "contacts", "length/exact mean", "max", "arrival median [s]", "p95 [s]", "plan median [ms]",
    "p95 [ms]", "nav metric",
)  # fmt: skip


def _summary(
    records: Sequence[dict[str, Any]],
    kinds: Sequence[str],
    styles: Mapping[str, tuple[str, str]],
) -> str:
    summaries = {s.method: s for s in summarize(records, kinds)}
    first: dict[str, dict[str, Any]] = {}
    for record, kind in zip(records, kinds, strict=True):
        if kind not in first or first[kind].get("status") == ERROR:
            first[kind] = record
    groups: dict[str, list[str]] = {}
    for kind in styles:  # in the stable order of `_ordered_kinds`
        groups.setdefault(_group(first[kind]), []).append(kind)
    heads = "".join(
        f"<th{' class=l' if k < 2 else ''}>{_e(h)}</th>" for k, h in enumerate(_SUMMARY_HEADS)
    )
    body = []
    for group, members in groups.items():
        body.append(f'<tr class="group"><th colspan="{len(_SUMMARY_HEADS)}">{_e(group)}</th></tr>')
        body += [_summary_row(summaries[k], first[k], styles[k]) for k in members]
    rows = "\n".join(body)
    return f'<div class="scroll"><table id="summary-table"><tr>{heads}</tr>\n{rows}\n</table></div>'


def _summary_row(s: MethodSummary, record: dict[str, Any], style: tuple[str, str]) -> str:
    rates = f"<td>{100 * s.success_rate:.1f}%</td>" + "".join(
        f"<td>{s.statuses.get(status, 0)}</td>" for status in _STATUSES[1:]
    )
    navigator = record.get("navigator") or f"oracle:{record.get('method', '?')}"
    return (
        f'<tr><th class="l">{_swatch(style)}{_e(s.method)}</th><td class="l">{_e(navigator)}</td>'
        f"<td>{s.runs}</td>{rates}<td>{s.contacts}</td><td>{_number(s.length_ratio_mean)}</td>"
        f"<td>{_number(s.length_ratio_max)}</td><td>{_number(s.arrival_median)}</td>"
        f"<td>{_number(s.arrival_p95)}</td><td>{_number(s.plan_time_median, 1, 1000)}</td>"
        f"<td>{_number(s.plan_time_p95, 1, 1000)}</td><td>{_number(s.nav_metric_mean)}</td></tr>"
    )


def _barn_section(records: Sequence[dict[str, Any]]) -> str:
    """BARN's summary, one row per robot, navigator and metric version, when the results are
    BARN runs (`sim.experiments.challenge`); nothing otherwise."""
    runs = [r for r in records if "barn" in r and r.get("metric_version") is not None]
    if not runs:
        return ""
    from sim.experiments.challenge import summarize as barn_summarize

    heads = "".join(f"<th>{h}</th>" for h in (
        "robot", "navigator", "speed [m/s]", "metric version", "worlds", "runs", "success",
        "collision", "timeout", "average time [s]", "average metric"))  # fmt: skip
    rows = "\n".join(
        f"<tr><th>{_e(s.robot)}</th><td>{_e(s.navigator)}</td>"
        f"<td>{_number(s.speed, 2)}</td><td>{s.metric_version}</td><td>{s.worlds}</td>"
        f"<td>{s.runs}</td><td>{_number(s.success_rate)}</td><td>{_number(s.collision_rate)}</td>"
        f"<td>{_number(s.timeout_rate)}</td><td>{_number(s.average_time, 2)}</td>"
        f"<td>{_number(s.average_metric, 4)}</td></tr>"
        for s in barn_summarize(runs)
    )
    return f"<h2>BARN challenge</h2><table><tr>{heads}</tr>\n{rows}\n</table>"


def _figures(
    records: Sequence[dict[str, Any]],
    kinds: Sequence[str],
    styles: Mapping[str, tuple[str, str]],
) -> str:
    from sim.media.sweep_figures import distribution_figure, status_figure

    ratios = length_ratio_list(records)
    by_kind: dict[str, list[int]] = {kind: [] for kind in styles}
    for index, kind in enumerate(kinds):
        by_kind[kind].append(index)

    def values(pick: Callable[[int], float | None]) -> dict[str, list[float]]:
        picked = {k: [pick(i) for i in indices] for k, indices in by_kind.items()}
        return {k: [v for v in vs if v is not None] for k, vs in picked.items()}

    def key(name: str) -> Callable[[int], float | None]:
        return lambda i: records[i].get(name)

    def arrived(i: int) -> float | None:
        record = records[i]
        return record.get("arrival_time") if record.get("status") == RunStatus.ARRIVED else None

    statuses = {
        kind: Counter(str(records[i].get("status", ERROR)) for i in indices)
        for kind, indices in by_kind.items()
    }
    rates = {k: {s: n / sum(c.values()) for s, n in c.items()} for k, c in statuses.items()}
    figures = [("Outcome of the runs", status_figure(rates, styles))]
    # exact's own length over itself is 1: the figure says something only beside another.
    if any(ratio is not None and r.get("method") != REFERENCE_METHOD
           for r, ratio in zip(records, ratios, strict=True)):  # fmt: skip
        figures.append(("Planned length over exact's (same world, robot and speed)",
                        distribution_figure(values(lambda i: ratios[i]), "length / exact",
                                            colours=styles)))  # fmt: skip
    figures += [
        ("Arrival time of the runs that arrived",
         distribution_figure(values(arrived), "arrival time [s]", colours=styles)),
        ("Planning time",
         distribution_figure(values(key("plan_time_s")), "planning time [s]", log=True,
                             colours=styles)),
    ]  # fmt: skip
    metric = values(key("nav_metric"))
    if any(metric.values()):
        figures.append(("BARN navigation metric",
                        distribution_figure(metric, "nav metric", colours=styles)))  # fmt: skip
    parts = "".join(
        f"<figure><figcaption>{_e(title)}</figcaption>{_image(png, title)}</figure>"
        for title, png in figures
    )
    return f'<div class="figures">{parts}</div>'


@dataclass(frozen=True, slots=True)
class _Files:
    """Where a record's trace and video are: as the report links them, and on disk."""

    links: dict[str, str]
    paths: dict[str, Path]


def _files(record: dict[str, Any], base: Path, page: Path | None) -> _Files:
    links, paths = {}, {}
    for key in ("trace", "video"):
        name = record.get(key)
        if not isinstance(name, str):
            continue
        path = (base / name).resolve()
        if not path.is_file():
            continue
        paths[key] = path
        here = page.resolve().parent if page is not None else Path.cwd()
        links[key] = Path(os.path.relpath(path, here)).as_posix()
    return _Files(links, paths)


def _contact_text(record: dict[str, Any]) -> str:
    first = _first_contact(record)
    if first is None:
        return _MISSING
    from sim.core.world import WALLS

    index = int(first.get("obstacle", 0))
    what = f"obstacle {index}" if index >= 0 else f"{WALLS[-1 - index]} wall"
    x, y = (first.get("point") or (0.0, 0.0))[:2]
    return f"{first.get('time', 0.0):.3f} s, {what} ({x:.2f}, {y:.2f})"


_RUN_HEADS = (
    ("world", True), ("kind of run", True), ("robot", True), ("status", True),
    ("arrival [s]", False), ("ideal [s]", False), ("length [m]", False),
    ("length/exact", False), ("plan [ms]", False), ("contacts", False),
    ("first contact", True), ("clearance [mm]", False), ("nav metric", False),
    ("files", True),
)  # fmt: skip
_KIND_COLUMN, _ROBOT_COLUMN, _STATUS_COLUMN = 1, 2, 3


def _runs_table(
    records: Sequence[dict[str, Any]],
    kinds: Sequence[str],
    styles: Mapping[str, tuple[str, str]],
    files: Sequence[_Files],
    cards: Mapping[str, str],
) -> str:
    ratios = length_ratio_list(records)
    order = sorted(range(len(records)), key=lambda i: (_natural(world_of(records[i])), kinds[i]))
    lines = []
    for i in order:
        record, kind = records[i], kinds[i]
        world = world_of(record)
        anchor = cards.get(world)
        world_cell = f'<a href="#{anchor}">{_e(world)}</a>' if anchor else _e(world)
        links = " ".join(f'<a href="{_e(link)}">{key}</a>' for key, link in files[i].links.items())
        clearance = record.get("min_clearance")
        lines.append(
            f'<tr><td class="l">{world_cell}<td class="l">{_swatch(styles[kind])}{_e(kind)}'
            f'<td class="l">{_e(_robot(record))}<td class="l">{_status(record.get("status"))}'
            f"<td>{_number(record.get('arrival_time'))}<td>{_number(record.get('ideal_time'))}"
            f"<td>{_number(record.get('planned_length'))}<td>{_number(ratios[i], 4)}"
            f"<td>{_number(record.get('plan_time_s'), 1, 1000)}"
            f'<td>{len(record.get("contacts") or ())}<td class="l">{_e(_contact_text(record))}'
            f"<td>{_number(clearance, 1, 1000)}<td>{_number(record.get('nav_metric'), 4)}"
            f'<td class="l">{links or _MISSING}</tr>'
        )
    heads = "".join(
        f'<th scope="col"{" class=l" if left else ""}>{_e(h)}</th>' for h, left in _RUN_HEADS
    )

    def select(label: str, column: int, values: Sequence[str]) -> str:
        options = "".join(f"<option>{_e(v)}</option>" for v in dict.fromkeys(values))
        return (
            f'<label>{label} <select data-column="{column}"><option value="">all</option>'
            f"{options}</select></label>"
        )

    statuses = [str(r.get("status")) for r in records]
    filters = (
        '<div class="filters"><label>filter <input id="filter-text" type="search" '
        'placeholder="world, kind, status..."></label>'
        f"{select('kind', _KIND_COLUMN, kinds)}"
        f"{select('robot', _ROBOT_COLUMN, [_robot(r) for r in records])}"
        f"{select('status', _STATUS_COLUMN, statuses)}"
        f'<span><span id="shown">{len(records)}</span> of {len(records)} runs match; '
        "click a heading to sort</span></div>"
    )
    pager = (
        '<div class="filters pager"><button type="button" id="page-back">&lsaquo; back</button>'
        '<span>runs <span id="page-range">–</span></span>'
        '<button type="button" id="page-next">next &rsaquo;</button>'
        '<label>per page <select id="page-size"><option>100</option>'
        "<option selected>250</option><option>1000</option>"
        '<option value="0">all</option></select></label></div>'
    )
    # The rows wait in a template, which the browser parses but neither styles nor lays
    # out: the script shows a page of them at a time, so 10 000 runs open in a blink.
    return (
        f'{filters}{pager}<div class="scroll"><table id="runs"><thead><tr>{heads}</tr></thead>'
        f'<tbody></tbody></table></div><template id="runs-rows">\n{chr(10).join(lines)}\n'
        "</template><noscript><p>The table of runs needs JavaScript; the CSV beside this page "
        "holds every run.</p></noscript>"
    )


def _natural(text: str) -> tuple:
    """A key that orders ``world_9`` before ``world_10``: numbers by value, text as text."""
    return tuple(int(part) if part.isdigit() else part for part in re.split(r"(\d+)", text))


def _decimated(points: np.ndarray) -> np.ndarray:
    points = points[np.isfinite(points).all(axis=1)]
    if len(points) <= _MAX_DRAWN_POINTS:
        return points
    keep = np.unique(np.linspace(0, len(points) - 1, _MAX_DRAWN_POINTS).round().astype(int))
    return points[keep]


def _card(
    world: str,
    anchor: str,
    members: Sequence[int],
    records: Sequence[dict[str, Any]],
    kinds: Sequence[str],
    styles: Mapping[str, tuple[str, str]],
    files: Sequence[_Files],
    folders: Sequence[Path],
    barn_worlds: _BarnWorlds,
) -> str:
    from sim.core.trace_file import TraceFileError, read_trace
    from sim.media.sweep_figures import FieldRun, field_figure, path_points

    runs, notes, lines, media = [], [], [], []
    scenario_drawn: Scenario | None = None
    order = list(styles)  # the stable order of the kinds: the first drawn widest
    sorted_members = sorted(members, key=lambda i: (order.index(kinds[i]), i))
    for i in sorted_members:
        record, kind = records[i], kinds[i]
        scenario = None
        try:
            scenario = find_world(record, folders, barn_worlds)
        except (BadInputError, planner.PlannerError, OSError) as error:
            notes.append(f"{kind}: cannot read its world ({error})")
        planned = None
        method = record.get("method")
        if scenario is not None and method in planner.methods():
            scenario_drawn = scenario_drawn or scenario
            planned = path_points(scenario.plan(method))
        driven = None
        if "trace" in files[i].paths:
            try:
                columns = read_trace(files[i].paths["trace"])
                driven = _decimated(np.column_stack([columns["x"], columns["y"]]))
            except TraceFileError as error:
                notes.append(f"{kind}: {error}")
        contacts = np.array(
            [c["point"][:2] for c in record.get("contacts") or () if c.get("point")], dtype=float
        ).reshape(-1, 2)
        runs.append(FieldRun(kind, styles[kind], planned, driven, contacts))
        status = record.get("status")
        if status == RunStatus.ARRIVED and record.get("arrival_time") is not None:
            outcome = f" in {record['arrival_time']:.2f} s"
        elif record.get("contacts"):
            outcome = f" at {_contact_text(record)}"
        elif record.get("error"):
            outcome = f": {record['error']}"
        else:
            outcome = ""
        links = "".join(
            f' · <a href="{_e(link)}">{key}</a>' for key, link in files[i].links.items()
        )
        lines.append(
            f"<li>{_swatch(styles[kind])}{_e(kind)}: {_status(status)}{_e(outcome)}{links}</li>"
        )
        video = files[i].links.get("video")
        if video is not None:
            label = _e(f"video of {kind}")
            if video.lower().endswith(".gif"):
                clip = f'<img class="gif" alt="{label}" src="{_e(video)}">'
            else:
                # A moment in: the browser shows that frame, not a black box, until played.
                clip = (f'<video controls muted preload="metadata" title="{label}" '
                        f'src="{_e(video)}#t=0.1"></video>')  # fmt: skip
            media.append(f"<figure>{clip}<figcaption>{_swatch(styles[kind])}{_e(kind)}"
                         "</figcaption></figure>")  # fmt: skip
    if scenario_drawn is None:
        picture = '<p class="note">(world file not found: cannot draw it)</p>'
    else:
        picture = _image(field_figure(scenario_drawn, runs), f"field of {world}")
    # Runs that found no path or raised drove nothing: no trace is missing for them.
    driven = [k for k, i in enumerate(sorted_members) if records[i].get("status") not in
              (RunStatus.NO_PATH, ERROR)]  # fmt: skip
    traced = sum(runs[k].driven is not None for k in driven)
    if traced < len(driven):
        notes.append(
            "driven paths are drawn where a trace was recorded (sweep --traces DIR): "
            f"{traced} of {len(driven)} runs that drove"
        )
    note = "".join(f'<p class="note">{_e(n)}</p>' for n in notes)
    videos = f'<div class="videos">{"".join(media)}</div>' if media else ""
    return (
        f'<article class="card" id="{anchor}"><h3>{_e(world)}</h3>{picture}'
        f"<ul>{''.join(lines)}</ul>{videos}{note}</article>"
    )


def _read(
    results: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    worlds_anywhere: bool,
    max_disks: int,
):
    sources = [results] if isinstance(results, str | os.PathLike) else list(results)
    records: list[dict[str, Any]] = []
    bases: list[Path] = []
    for source in sources:
        root = None if worlds_anywhere else Path(source).parent
        found = read_results(source, world_root=root, max_disks=max_disks)
        records += found
        bases += [Path(source).parent] * len(found)
    if not records:
        names = ", ".join(os.fspath(s) for s in sources)
        raise BadInputError(f"{names}: no results in it")
    return [os.fspath(s) for s in sources], records, bases


def report_html(
    results: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    *,
    worst: int = 12,
    progress: Callable[[str], None] | None = None,
    out: str | os.PathLike[str] | None = None,
    worlds_anywhere: bool = False,
    max_disks: int = DEFAULT_MAX_DISKS,
) -> str:
    """The report of the results file `results` (a sweep's JSON lines, or several files) as
    one HTML page.

    Parameters
    ----------
    results : path-like or sequence of path-like
        The results files; world files are looked for as named and beside them, and the
        traces and videos their rows name, relative to them.
    worst : int
        How many of the worst worlds (`worst_worlds`) get a card, `ALL_WORLDS` for every
        world: the field with every run's path planned again (planning is deterministic, so
        it is the path that ran), the path it drove where its trace was recorded, its
        contacts, and its video where one was.
    progress : callable or None
        Called with a short note as each part is made.
    out : path-like, optional
        Where the page will be written: the traces and videos are linked relative to it
        (default: relative to the current folder).
    worlds_anywhere : bool
        Read the world files the rows name from anywhere, not only from under their
        results file's folder (`sim.experiments.results.read_results`).
    max_disks : int
        The most disks of a generated world the report draws.

    Raises
    ------
    BadInputError
        If the files hold no results.
    """
    names, records, bases = _read(results, worlds_anywhere, max_disks)
    note = progress or (lambda text: None)
    page = Path(out) if out is not None else None
    kinds = kinds_of(records)
    from sim.media.sweep_figures import kind_styles

    styles = kind_styles(_ordered_kinds(records, kinds))
    files = [_files(r, base, page) for r, base in zip(records, bases, strict=True)]
    note("figures")
    figures = _figures(records, kinds, styles)
    drawn = worst_worlds(records, worst)
    cards = {world: f"w{k}" for k, world in enumerate(drawn)}
    members: dict[str, list[int]] = {}
    for index, record in enumerate(records):
        members.setdefault(world_of(record), []).append(index)
    folders = list(dict.fromkeys(bases))
    barn_worlds = _BarnWorlds()
    panels = []
    for number, world in enumerate(drawn, start=1):
        note(f"world {number}/{len(drawn)}")
        panels.append(_card(world, cards[world], members[world], records, kinds, styles, files,
                            folders, barn_worlds))  # fmt: skip
    table = _runs_table(records, kinds, styles, files, cards)
    title = _e(", ".join(Path(n).name for n in names))
    shown = f"{len(drawn)} of {len(members)}"
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>Sweep report: {title}</title><style>{STYLE}
{_colour_classes(styles)}</style></head><body>
{_header(records, names, kinds)}
<section id="summary"><h2>Summary by robot, speed and metric version</h2>
{_summary(records, kinds, styles)}
{_barn_section(records)}</section>
<section id="figures"><h2>Figures</h2>{figures}</section>
<section id="runs-section"><h2>Runs by world</h2>{table}</section>
<section id="worlds"><h2>Worst worlds first ({shown} worlds)</h2>
<div class="cards">{"".join(panels)}</div></section>
<script>{SCRIPT}</script>
</body></html>
"""
