"""The sweep report (HTML, CSV), the Planner Arena database and generated worlds written out."""

from __future__ import annotations

import base64
import csv
import html
import html.parser
import io
import json
import sqlite3
import tomllib

import pytest

from sim.core.scenario import parse_scenario
from sim.experiments.sweep import generated_worlds, make_jobs, run_job
from sim.experiments.worlds.generate import CellularSpec, WorldSpec, spec_from_params
from sim.experiments.writers.planner_arena import STATUS_ENUM, write_planner_arena
from sim.experiments.writers.report import report_csv, report_html
from sim.versions import describe, versions


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    worlds = generated_worlds(WorldSpec(seed=4, disks=(2, 4)), 2)
    records = [run_job(job) for job in make_jobs(worlds, ["exact", "tangent-graph"])]
    path = folder / "results.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in records))
    return path, records


class _Page(html.parser.HTMLParser):
    """The page's images, the rows of each table by its id, its links and its header's
    terms and definitions."""

    def __init__(self):
        super().__init__()
        self.images, self.links, self.scripts = [], [], []
        self.rows: dict[str, int] = {}
        self.meta: dict[str, str] = {}
        self._table, self._term, self._in = None, None, None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "img":
            self.images.append(attrs["src"])
        if tag in ("table", "template"):
            self._table = attrs.get("id", "")
        if tag == "tr" and self._table is not None:
            self.rows[self._table] = self.rows.get(self._table, 0) + 1
        if tag == "link" or (tag == "a" and "href" in attrs):
            self.links.append(attrs.get("href", ""))
        if tag == "script":
            self.scripts.append(attrs)
        if tag in ("dt", "dd"):
            self._in = tag
            if tag == "dd":
                self.meta[self._term] = ""

    def handle_endtag(self, tag):
        if tag in ("table", "template"):
            self._table = None
        if tag in ("dt", "dd"):
            self._in = None

    def handle_data(self, data):
        if self._in == "dt":
            self._term = data
        elif self._in == "dd":
            self.meta[self._term] += data


def test_the_report_is_self_contained_with_a_row_per_kind_and_run(results):
    path, records = results
    page = _Page()
    page.feed(report_html(path, worst=2))
    # The header, one robot's group, a row per method.
    assert page.rows["summary-table"] == 1 + 1 + len({r["method"] for r in records})
    # The table's heading, and a row per run waiting in its template.
    assert page.rows["runs"] == 1 and page.rows["runs-rows"] == len(records)
    # Nothing fetched: no style sheet, no script file, links only within the page.
    assert page.scripts == [{}]
    assert all(link.startswith("#") for link in page.links)
    for source in page.images:
        prefix = "data:image/png;base64,"
        assert source.startswith(prefix)
        assert base64.b64decode(source[len(prefix) :]).startswith(b"\x89PNG")
    # 4 distributions and 2 worlds drawn
    assert len(page.images) == 4 + 2


def _meta(page_text: str) -> dict[str, str]:
    page = _Page()
    page.feed(page_text)
    return page.meta


def test_the_report_says_which_versions_made_the_runs_and_itself(results, tmp_path):
    path, records = results
    made = describe(versions())
    assert all(record["versions"] == versions() for record in records)
    meta = _meta(report_html(path, worst=0))
    assert meta["Made with"] == made
    assert meta["This report"].startswith(f"{made}, ")
    older = {"diffbot-testbed": "0.0.1", "pybullet": "3.2.5", "numpy": "1.24.0"}
    mixed = tmp_path / "results.jsonl"
    mixed.write_text(
        "".join(json.dumps(r) + "\n" for r in [{**records[0], "versions": older}, *records])
    )
    assert _meta(report_html(mixed, worst=0))["Made with"] == (
        f"diffbot-testbed 0.0.1 (pybullet 3.2.5, numpy 1.24.0); {made}"
    )


def test_the_csv_has_one_row_per_run_and_exact_is_its_own_reference(results):
    _, records = results
    rows = list(csv.DictReader(io.StringIO(report_csv(records))))
    assert [r["id"] for r in rows] == [r["id"] for r in records]
    for row, record in zip(rows, records, strict=True):
        assert row["status"] == record["status"]
        if row["method"] == "exact" and record["planned_length"]:
            assert float(row["length_over_exact"]) == 1.0


def test_the_planner_arena_database_holds_one_run_per_record(results, tmp_path):
    _, records = results
    db = tmp_path / "arena.db"
    assert write_planner_arena(records, db) == len(records)
    with sqlite3.connect(db) as connection:
        tables = {row[0] for row in connection.execute("SELECT name FROM sqlite_master")}
        assert {"experiments", "plannerConfigs", "runs", "enums"} <= tables
        runs = connection.execute(
            "SELECT plannerConfigs.name, runs.status, runs.arrival_time, runs.contacts "
            "FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id ORDER BY runs.id"
        ).fetchall()
        enums = dict(connection.execute("SELECT value, description FROM enums").fetchall())
    assert len(runs) == len(records)
    for (method, status, arrival, contacts), record in zip(runs, records, strict=True):
        assert (method, enums[status], arrival, contacts) == (
            record["method"],
            record["status"],
            record["arrival_time"],
            len(record["contacts"]),
        )
    assert set(enums.values()) == set(STATUS_ENUM)
    with sqlite3.connect(db) as connection:
        (version,) = connection.execute("SELECT version FROM experiments").fetchone()
    assert version == describe(versions())


def test_the_planner_arena_version_names_every_set_of_versions_of_the_runs(results, tmp_path):
    _, records = results
    unrecorded = {k: v for k, v in records[0].items() if k != "versions"}
    db = tmp_path / "arena.db"
    write_planner_arena([*records, unrecorded], db)
    with sqlite3.connect(db) as connection:
        (version,) = connection.execute("SELECT version FROM experiments").fetchone()
    assert version == f"{describe(versions())}; unrecorded versions"


@pytest.mark.parametrize("spec", [WorldSpec(seed=2), CellularSpec(seed=2)], ids=["random", "barn"])
def test_a_generated_world_written_as_toml_reads_back_as_the_same_world(spec):
    text = spec.toml(3)
    assert parse_scenario(tomllib.loads(text), "w.toml").obstacles == spec.scenario(3).obstacles
    assert spec_from_params(spec.params()) == spec


def test_cellular_worlds_stand_inside_their_walls():
    scenario = CellularSpec(seed=5).scenario(0)
    xmin, ymin, xmax, ymax = scenario.field.bounds
    assert scenario.obstacles
    for obstacle in scenario.obstacles:
        x, y = obstacle.center
        assert xmin + obstacle.radius <= x <= xmax - obstacle.radius
        assert ymin < y - obstacle.radius and y + obstacle.radius < ymax


def test_runs_of_two_robots_are_summarised_apart_and_barn_runs_get_barn_s_table(tmp_path):
    from sim.experiments.challenge import barn_jobs
    from sim.experiments.worlds.barn import bundled_worlds

    worlds = bundled_worlds()
    records = []
    for robot, speed in (("jackal", 2.0), ("diffbot", 0.5)):
        for job in barn_jobs(worlds, [0, 100], "exact",
                             overrides={"robot.model": robot, "robot.speed": speed}):  # fmt: skip
            records.append(run_job(job))
    path = tmp_path / "barn.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in records))
    page = report_html(path, worst=1)
    # Two kinds of run under one method: a summary row each, named by robot and speed.
    assert "exact · jackal 2 m/s" in page and "exact · diffbot 0.5 m/s" in page
    section = page[page.index("<h2>BARN challenge</h2>") :]
    rows = section[: section.index("</table>")].split("<tr>")[2:]
    assert len(rows) == 2
    for row, robot in zip(rows, ("jackal", "diffbot"), strict=True):
        own = [r for r in records if r["robot"] == robot]
        cells = [c.split(">")[-1] for c in row.split("</t")[:-1]]
        success = sum(r["status"] == "arrived" for r in own) / len(own)
        metric = sum(r["nav_metric"] for r in own) / len(own)
        assert cells[0] == robot and cells[1] == "oracle:exact"
        assert cells[4:6] == ["2", "2"] and cells[6] == f"{success:.3f}"
        assert cells[10] == f"{metric:.4f}"
