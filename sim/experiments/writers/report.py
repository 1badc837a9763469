"""A sweep's results as one self-contained HTML page (figures embedded, nothing fetched) and a
CSV of its runs: rates, distributions per method, and the worst worlds drawn first.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import planner
from sim.core.output import csv_table
from sim.core.resources import DEFAULT_MAX_DISKS
from sim.core.scenario import Scenario, load_scenario
from sim.core.status import STATUSES, RunStatus
from sim.core.text import printable
from sim.errors import BadInputError
from sim.experiments.results import read_results
from sim.experiments.sweep import (
    ERROR,
    MethodSummary,
    length_ratios,
    run_kinds,
    summarize,
    world_of,
)
from sim.experiments.worlds.generate import spec_from_params
from sim.versions import describe, made_with, versions

__all__ = ["CSV_COLUMNS", "CSV_KIND", "find_world", "report_csv", "report_html", "worst_worlds"]

#: Columns of the CSV, one row per run.
CSV_COLUMNS = (
    "id", "world", "method", "status", "arrival_time", "ideal_time", "planned_length",
    "length_over_exact", "plan_time_s", "contacts", "min_clearance", "nav_metric",
)  # fmt: skip

_STATUSES = (*STATUSES, ERROR)


#: What the report's CSV is, for ``report`` to tell whether it may replace a file.
CSV_KIND = csv_table(CSV_COLUMNS[:4])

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
    """One CSV row per run, `CSV_COLUMNS`; ``contacts`` is their count, missing values empty,
    and no text cell starts a formula (such as ``=1+1``, written ``'=1+1``)."""
    ratios = length_ratios(records)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for record in records:
        row = {**record, "world": world_of(record), "length_over_exact": ratios.get(record["id"])}
        row["contacts"] = len(record.get("contacts") or ())
        writer.writerow([_csv_value(row.get(column)) for column in CSV_COLUMNS])
    return buffer.getvalue()


def worst_worlds(records: Sequence[dict[str, Any]], count: int) -> list[str]:
    """The `count` worlds to look at first: most runs that did not arrive, then the largest
    length over `exact`'s, then name."""
    ratios = length_ratios(records)
    score: dict[str, list[float]] = {}
    for record in records:
        world = world_of(record)
        failed, ratio = score.setdefault(world, [0, 1.0])
        score[world] = [
            failed + (record.get("status") != RunStatus.ARRIVED),
            max(ratio, ratios.get(record.get("id"), 1.0)),
        ]
    ranked = sorted(score, key=lambda world: (-score[world][0], -score[world][1], world))
    return ranked[:count]


def find_world(
    record: dict[str, Any], folders: Sequence[Path], *, as_named: bool = False
) -> Scenario | None:
    """The scenario a record ran: drawn again from its ``generator``, or its file found in
    one of `folders`, or first as named (from the current folder) if `as_named`; None if
    none works."""
    generator = record.get("generator")
    if generator is not None:
        params = {k: v for k, v in generator.items() if k != "index"}
        return spec_from_params(params).scenario(int(generator["index"]))
    name = world_of(record)
    for folder in (Path(), *folders) if as_named else folders:
        path = folder / name
        if path.is_file():
            return load_scenario(path)
    return None


def _image(png: bytes, alt: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return f'<img alt="{_text(alt)}" src="data:image/png;base64,{data}">'


def _number(value: float | None, digits: int = 3, scale: float = 1.0) -> str:
    return "–" if value is None else f"{value * scale:.{digits}f}"


def _summary_rows(summaries: Sequence[MethodSummary]) -> str:
    rows = []
    for s in summaries:
        rates = "".join(f"<td>{100 * s.rate(status):.1f}%</td>" for status in _STATUSES)
        rows.append(
            f"<tr><th>{_text(s.method)}</th><td>{s.runs}</td>{rates}"
            f"<td>{s.contacts}</td><td>{_number(s.length_ratio_mean)}</td>"
            f"<td>{_number(s.length_ratio_max)}</td><td>{_number(s.arrival_median)}</td>"
            f"<td>{_number(s.arrival_p95)}</td><td>{_number(s.plan_time_median, 1, 1000)}</td>"
            f"<td>{_number(s.plan_time_p95, 1, 1000)}</td>"
            f"<td>{_number(s.nav_metric_mean)}</td></tr>"
        )
    return "\n".join(rows)


_STYLE = """
body { font-family: sans-serif; margin: 2em; max-width: 1200px; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 14px; }
th, td { border: 1px solid #ccc; padding: 4px 8px; text-align: right; }
th { background: #f1f3f5; }
.worlds { display: flex; flex-wrap: wrap; gap: 1em; }
.world { border: 1px solid #ddd; padding: 0.5em; font-size: 13px; }
img { max-width: 100%; }
"""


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
        f"<tr><th>{html.escape(s.robot)}</th><td>{html.escape(s.navigator)}</td>"
        f"<td>{_number(s.speed, 2)}</td><td>{s.metric_version}</td><td>{s.worlds}</td>"
        f"<td>{s.runs}</td><td>{_number(s.success_rate)}</td><td>{_number(s.collision_rate)}</td>"
        f"<td>{_number(s.timeout_rate)}</td><td>{_number(s.average_time, 2)}</td>"
        f"<td>{_number(s.average_metric, 4)}</td></tr>"
        for s in barn_summarize(runs)
    )
    return f"<h2>BARN challenge</h2><table><tr>{heads}</tr>\n{rows}\n</table>"


def _text(value: Any) -> str:
    """Any text of a record as HTML."""
    return html.escape(printable(str(value)))


def _world_panel(
    world: str, group: list[dict[str, Any]], folders: Sequence[Path], as_named: bool
) -> str:
    lines = "".join(
        f"<li>{_text(r.get('method', '?'))}: {_text(r.get('status'))}"
        f"{' — ' + _text(r['error']) if r.get('error') else ''}</li>"
        for r in group
    )
    scenario = find_world(group[0], folders, as_named=as_named)
    if scenario is None:
        picture = "<p>(world file not found: cannot draw it)</p>"
    else:
        plans: dict[str, planner.Plan | None] = {}
        for record in group:
            method = record.get("method")
            plans[method] = scenario.plan(method) if method in planner.methods() else None
        from sim.media.sweep_figures import field_figure

        picture = _image(field_figure(scenario, plans, world), f"field of {world}")
    return f'<div class="world"><h3>{_text(world)}</h3>{picture}<ul>{lines}</ul></div>'


def report_html(
    results: str | os.PathLike[str],
    *,
    worst: int = 6,
    progress: Callable[[str], None] | None = None,
    worlds_anywhere: bool = False,
    max_disks: int = DEFAULT_MAX_DISKS,
) -> str:
    """The report of the results file `results` (a sweep's JSON lines) as HTML text.

    Parameters
    ----------
    results : path-like
        The results file, read through its schema (`sim.experiments.results.read_results`);
        world files are looked for under its folder.
    worst : int
        How many of the worst worlds (`worst_worlds`) to draw, with every method's path
        planned again (planning is deterministic, so it is the path that ran).
    progress : callable or None
        Called with a short note as each part is made.
    worlds_anywhere : bool
        Let world files lie outside the results file's folder (absolute paths, ``..``), and
        look for them as named first (``report --worlds-anywhere``).
    max_disks : int
        The most disks a generated world to draw may hold (``report --max-disks``).

    Raises
    ------
    BadInputError
        If the file holds no results.
    sim.experiments.results.ResultsError
        Naming the line and the field of the first record that is not a result.
    sim.errors.LimitError
        If a generated world may hold more than `max_disks` disks.
    """
    from sim.media.sweep_figures import distribution_figure, status_figure

    folder = Path(results).parent
    records = read_results(
        results, world_root=None if worlds_anywhere else folder, max_disks=max_disks
    )
    if not records:
        raise BadInputError(f"{os.fspath(results)}: no results in it")
    note = progress or (lambda text: None)
    summaries = summarize(records)
    ratios = length_ratios(records)
    by_method: dict[str, list[dict[str, Any]]] = {}
    for record, kind in zip(records, run_kinds(records), strict=True):
        by_method.setdefault(kind, []).append(record)

    def values(key: str) -> dict[str, list[float]]:
        return {m: [r[key] for r in g if r.get(key) is not None] for m, g in by_method.items()}

    note("figures")
    arrived = {m: [r["arrival_time"] for r in g if r.get("status") == RunStatus.ARRIVED]
               for m, g in by_method.items()}  # fmt: skip
    rates = {s.method: {status: s.rate(status) for status in _STATUSES} for s in summaries}
    own_ratios = {
        m: [ratios[r["id"]] for r in g if r.get("id") in ratios] for m, g in by_method.items()
    }
    figures = [
        ("Outcome of the runs", status_figure(rates)),
        (
            "Planned length over exact's on the same world",
            distribution_figure(own_ratios, "length / exact"),
        ),
        ("Arrival time of the runs that arrived", distribution_figure(arrived, "arrival time [s]")),
        (
            "Planning time",
            distribution_figure(values("plan_time_s"), "planning time [s]", log=True),
        ),
    ]
    metric = values("nav_metric")
    if any(metric.values()):
        figures.append(("BARN navigation metric", distribution_figure(metric, "nav metric")))
    worlds = worst_worlds(records, worst)
    panels = []
    for index, world in enumerate(worlds, start=1):
        note(f"world {index}/{len(worlds)}")
        group = [r for r in records if world_of(r) == world]
        panels.append(_world_panel(world, group, [folder], worlds_anywhere))
    heads = "".join(f"<th>{h}</th>" for h in (
        "method", "runs", "arrived", "collided", "timeout", "no path", "error", "contacts",
        "length/exact mean", "max", "arrival median [s]", "p95 [s]", "plan median [ms]",
        "p95 [ms]", "nav metric"))  # fmt: skip
    sections = "\n".join(f"<h2>{html.escape(t)}</h2>{_image(png, t)}" for t, png in figures)
    name = _text(Path(results).name)
    made = html.escape("; ".join(made_with(records)))
    reporter = html.escape(describe(versions()))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Sweep report: {name}</title>
<style>{_STYLE}</style></head><body>
<h1>Sweep report: {name}</h1>
<p>{len(records)} runs on {len({world_of(r) for r in records})} worlds.</p>
<p>Runs made with {made}; this report with {reporter}.</p>
<table><tr>{heads}</tr>
{_summary_rows(summaries)}
</table>
{_barn_section(records)}
{sections}
<h2>Worst worlds first</h2>
<div class="worlds">{"".join(panels)}</div>
</body></html>
"""
