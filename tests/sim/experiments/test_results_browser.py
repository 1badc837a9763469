"""The report as a results browser: its header of metadata, one colour per kind of run,
groups by robot, the table of runs, the world cards with planned and driven paths, contacts
and videos, figures that suit their data, and the CSV."""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import re
import shutil

import numpy as np
import pytest
from PIL import Image

from sim.cli import main
from sim.experiments.writers.report import report_csv, report_html
from sim.media.sweep_figures import (
    CONTACT_COLOUR,
    GOAL_COLOUR,
    KIND_COLOURS,
    MARKER_COLOURS,
    STATUS_COLOURS,
    distribution_figure,
    kind_styles,
    shows_shares,
)

FLAGS = ["--generate", "2", "--seed", "4", "--disks", "2", "4", "--workers", "1",
         "--method", "exact", "tangent-graph"]  # fmt: skip


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    folder = tmp_path_factory.mktemp("browser")
    results = folder / "runs" / "results.jsonl"
    argv = ["sweep", *FLAGS, "--out", str(results), "--traces", str(folder / "runs" / "traces")]
    assert main(argv) == 0
    records = [json.loads(line) for line in results.read_text().splitlines()]
    return folder, results, records


def _rgb(hex_colour: str) -> np.ndarray:
    return np.array([int(hex_colour[k : k + 2], 16) for k in (1, 3, 5)])


def _pixels(png: bytes, colour, tolerance=20) -> int:
    image = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)
    return int((np.abs(image - np.asarray(colour)).sum(axis=2) <= tolerance).sum())


def _cards(page: str) -> list[str]:
    return re.findall(r'<article class="card".*?</article>', page, re.S)


def _card_png(card: str) -> bytes:
    import base64

    data = re.search(r'src="data:image/png;base64,([^"]+)"', card)[1]
    return base64.b64decode(data)


def test_the_header_says_who_ran_what_when_and_how(swept):
    _, results, records = swept
    page = report_html(results, worst=0)
    header = page[page.index("<header>") : page.index("</header>")]
    assert "<dt>Runs</dt><dd>4 runs on 2 worlds, 2 kinds of run</dd>" in header
    assert "<dt>Robots</dt><dd>diffbot at 0.5 m/s (4 runs)</dd>" in header
    assert "<dt>Navigators</dt><dd>oracle:exact (2 runs); oracle:tangent-graph (2 runs)</dd>" in (
        header
    )
    assert "<dt>Metric</dt><dd>none</dd>" in header
    dates = sorted(r["date"] for r in records)
    assert f"<dt>Dates</dt><dd>{dates[0]} to {dates[-1]}</dd>" in header or (
        dates[0] == dates[-1] and f"<dt>Dates</dt><dd>{dates[0]}</dd>" in header
    )
    command = records[0]["command"]
    assert command.startswith("testbed sweep --generate 2")
    assert f"<code>{command}</code> (4 runs)" in header


def test_rows_written_before_the_metadata_existed_still_report(swept, tmp_path):
    _, _, records = swept
    old = [{k: v for k, v in r.items() if k not in ("date", "command", "robot", "speed",
                                                      "navigator", "planner", "trace")}
           for r in records]  # fmt: skip
    path = tmp_path / "old.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in old))
    page = report_html(path, worst=1)
    header = page[page.index("<header>") : page.index("</header>")]
    assert "<dt>Dates</dt><dd>not recorded (rows written before sweeps recorded it)" in header
    assert "<dt>Commands</dt><dd>not recorded" in header
    assert "<dt>Robots</dt><dd>robot not recorded (4 runs)</dd>" in header
    one = tmp_path / "one.jsonl"
    one.write_text(json.dumps(records[0]) + "\n")
    assert "<dt>Runs</dt><dd>1 run on 1 world, 1 kind of run</dd>" in report_html(one, worst=0)
    assert "driven paths are drawn where a trace was recorded" in page


def test_a_kind_of_run_keeps_one_colour_everywhere_and_none_is_a_marker_s(swept):
    _, results, _ = swept
    page = report_html(results, worst=2)
    # The built-in methods in their order: colours that do not hang on which run ended first.
    styles = kind_styles(["tangent-graph", "exact"])
    rules = dict(re.findall(r"\.(c[0-9a-f]{6}) \{ --c: (#[0-9a-f]{6}); \}", page))
    for kind, (colour, _) in styles.items():
        # Every swatch before the kind's name, in the summary, the table and the cards.
        found = re.findall(rf'<i class="sw (c[0-9a-f]{{6}})"></i>{kind}\b', page)
        assert len(found) >= 1 + 4 // 2 + 2 and {rules[c] for c in found} == {colour}
    reserved = [*MARKER_COLOURS, *STATUS_COLOURS.values()]
    for colour in KIND_COLOURS:
        distances = [np.abs(_rgb(colour) - _rgb(other)).sum() for other in reserved]
        assert min(distances) > 90, colour
    # Far enough apart to tell one kind from another too.
    for a, b in itertools.combinations(KIND_COLOURS, 2):
        assert np.abs(_rgb(a) - _rgb(b)).sum() > 80, (a, b)


def test_a_world_s_field_draws_the_planned_path_the_driven_band_and_the_contacts():
    from sim.core.scenario import parse_scenario
    from sim.media.sweep_figures import FieldRun, field_figure

    world = {"robot": {"start": [0, 0]}, "goal": {"position": [4, 0]},
             "obstacles": [{"center": [2, 1.5], "radius": 0.3}]}  # fmt: skip
    scenario = parse_scenario(world, "w.toml")
    colour = KIND_COLOURS[0]
    planned = np.array([[0.0, 0.0], [4.0, 0.0]])
    driven = np.array([[0.0, -0.6], [4.0, -0.6]])  # apart from the plan, to be seen alone
    band = 0.3 * _rgb(colour) + 0.7 * 255  # 30 % over the white ground
    style = (colour, "-")
    bare = field_figure(scenario, [FieldRun("exact", style, planned, None, np.zeros((0, 2)))])
    full = field_figure(scenario, [FieldRun("exact", style, planned, driven,
                                            np.array([[2.0, 0.0]]))])  # fmt: skip
    assert _pixels(bare, _rgb(colour), 30) > 300 and _pixels(full, _rgb(colour), 30) > 300
    assert _pixels(bare, band, 12) < 60 < 1000 < _pixels(full, band, 12)
    red = _rgb(CONTACT_COLOUR)
    assert _pixels(bare, red, 30) == 0 and _pixels(full, red, 30) > 40
    # The goal's star shows in the field: the legend sits below it, covering nothing.
    image = np.asarray(Image.open(io.BytesIO(full)).convert("RGB"), dtype=int)
    gold = np.abs(image - _rgb(GOAL_COLOUR)).sum(axis=2) <= 30
    rows = np.flatnonzero(gold.any(axis=1))
    legend_top = 0.75 * image.shape[0]
    assert gold[: int(legend_top)].sum() > 40 and gold[int(legend_top) :].sum() > 10
    assert rows.min() < legend_top


def test_a_kind_s_colour_does_not_hang_on_the_order_of_the_rows(swept, tmp_path):
    _, results, records = swept
    backwards = tmp_path / "backwards.jsonl"
    backwards.write_text("".join(json.dumps(r) + "\n" for r in reversed(records)))

    def colours(page: str) -> dict[str, str]:
        rules = dict(re.findall(r"\.(c[0-9a-f]{6}) \{ --c: (#[0-9a-f]{6}); \}", page))
        found = re.findall(r'<i class="sw (c[0-9a-f]{6})"></i>([a-z-]+)<', page)
        return {kind: rules[c] for c, kind in found}

    assert colours(report_html(results, worst=0)) == colours(report_html(backwards, worst=0))
    assert colours(report_html(results, worst=0))["tangent-graph"] == KIND_COLOURS[0]


def test_a_card_draws_the_path_each_run_drove_from_its_trace(swept, tmp_path):
    _, results, records = swept
    cards = _cards(report_html(results, worst=2))
    assert len(cards) == 2
    band = 0.3 * _rgb(KIND_COLOURS[0]) + 0.7 * 255
    untraced = tmp_path / "untraced.jsonl"
    untraced.write_text("".join(json.dumps({**r, "trace": None}) + "\n" for r in records))
    bare = _cards(report_html(untraced, worst=2))
    for card, without in zip(cards, bare, strict=True):
        assert card.count("<h3>") == 1 and "<h3>gen-" in card
        assert "driven paths are drawn where" not in card
        assert "a trace was recorded (sweep --traces DIR): 0 of 2 runs that drove" in without
        assert _pixels(_card_png(card), band, 12) > 3 * _pixels(_card_png(without), band, 12)
    # A run that found no path drove nothing: its missing trace is not one.
    no_path = results.parent / "no-path.jsonl"  # beside the traces its rows name
    rows = [{**r, "status": "no_path", "trace": None} if r["method"] == "exact" else r
            for r in records]  # fmt: skip
    no_path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert "driven paths are drawn where" not in report_html(no_path, worst=2)


def test_a_card_marks_where_a_run_touched(swept, tmp_path):
    _, results, records = swept
    first = records[0]
    point = [first["planned_length"] * 0, 0.0, 0.1]
    touched = {**first, "status": "collided", "contacts": [
        {"time": 1.5, "obstacle": 1, "point": point, "peak_penetration": 0.0, "impulse": 0.1}
    ]}  # fmt: skip
    path = tmp_path / "touched.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in [touched, *records[1:]]))
    page = report_html(path, worst=1)
    (card,) = _cards(page)
    assert (
        touched["world"] in card and "collided</span> at 1.500 s, obstacle 1 (0.00, 0.00)" in card
    )
    assert _pixels(_card_png(card), _rgb(CONTACT_COLOUR), 30) > 20
    clean = _cards(report_html(results, worst=1))[0]
    assert _pixels(_card_png(clean), _rgb(CONTACT_COLOUR), 30) == 0
    # The table says it too.
    row = next(r for r in page.split("<tr>") if touched["world"] in r and "collided" in r)
    assert "1.500 s, obstacle 1 (0.00, 0.00)" in row


def test_a_card_links_its_runs_videos_relative_to_the_page(swept, tmp_path):
    _, results, records = swept
    media = tmp_path / "media"
    media.mkdir()
    shutil.copy(results.parent / records[0]["trace"], media / "a.csv")
    (media / "a.mp4").write_bytes(b"\0")
    (media / "b.gif").write_bytes(b"\0")
    rows = [{**records[0], "trace": "media/a.csv", "video": "media/a.mp4"},
            {**records[1], "video": "media/b.gif", "trace": None}]  # fmt: skip
    path = tmp_path / "with-videos.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    page = report_html(path, worst=2, out=tmp_path / "site" / "report.html")
    assert '<video controls muted preload="metadata"' in page
    assert 'src="../media/a.mp4#t=0.1"' in page and 'class="gif"' in page
    assert 'src="../media/b.gif"' in page and 'href="../media/a.csv">trace</a>' in page


def test_runs_of_two_robots_are_grouped_apart(swept, tmp_path):
    _, results, records = swept
    jackal = [{**r, "robot": "jackal", "speed": 2.0} for r in records]
    other = tmp_path / "jackal.jsonl"
    other.write_text("".join(json.dumps(r) + "\n" for r in jackal))
    out = tmp_path / "deep" / "er" / "report.html"
    assert main(["report", str(results), str(other), "--out", str(out), "--worst", "1"]) == 0
    page = out.read_text()
    groups = re.findall(r'<tr class="group"><th colspan="\d+">([^<]+)</th>', page)
    assert groups == ["diffbot at 0.5 m/s", "jackal at 2 m/s"]
    assert "exact · jackal 2 m/s" in page and "tangent-graph · diffbot 0.5 m/s" in page
    table = list(csv.DictReader(out.with_suffix(".csv").open()))
    assert [row["robot"] for row in table] == ["diffbot"] * 4 + ["jackal"] * 4


def test_the_csv_names_the_first_contact_and_each_robot_s_length_over_its_exact(swept):
    _, _, records = swept
    touched = {**records[1], "contacts": [
        {"time": 2.25, "obstacle": -2, "point": [1.5, -0.5, 0.1]},
        {"time": 0.75, "obstacle": 3, "point": [0.25, 0.125, 0.1]},
    ]}  # fmt: skip
    jackal = [{**r, "robot": "jackal", "speed": 2.0, "planned_length": 2 * r["planned_length"]}
              for r in records]  # fmt: skip
    rows = list(csv.DictReader(io.StringIO(report_csv([touched, *records[2:], *jackal]))))
    assert (rows[0]["contacts"], rows[0]["first_contact_time"]) == ("2", "0.75")
    assert (rows[0]["first_contact_x"], rows[0]["first_contact_y"]) == ("0.25", "0.125")
    for row, record in zip(rows[-4:], jackal, strict=True):
        exact = next(r for r in jackal if r["world"] == record["world"] and r["method"] == "exact")
        assert float(row["length_over_exact"]) == record["planned_length"] / exact["planned_length"]
        assert row["kind"] == f"{record['method']} · jackal 2 m/s"


def test_a_measure_of_few_values_is_drawn_as_their_shares():
    metric = {"exact": [0.0, 0.5] * 20, "tangent-graph": [0.5] * 30 + [0.0] * 10}
    times = {"exact": list(np.linspace(4, 9, 40))}
    assert shows_shares(metric) and not shows_shares(times)
    assert not shows_shares({"exact": [0.0, 0.5]})  # two runs: each value taken once
    greys = [(0xCE, 0xD4, 0xDA), (0x21, 0x25, 0x29)]  # the two values' bars
    shares = distribution_figure(metric, "nav metric")
    boxes = distribution_figure(times, "arrival time [s]")
    assert all(_pixels(shares, grey, 6) > 2000 for grey in greys)
    assert all(_pixels(boxes, grey, 6) < 200 for grey in greys)


def test_a_log_axis_reads_as_decimals_not_as_formula_source(monkeypatch):
    from sim.media import sweep_figures

    drawn = []
    monkeypatch.setattr(sweep_figures, "_png", lambda figure: drawn.append(figure) or b"")
    times = {"exact": [0.004, 0.01, 0.03, 0.2], "tangent-graph": [0.005, 0.05, 0.09]}
    distribution_figure(times, "planning time [s]", log=True)
    (axes,) = drawn[0].axes
    assert axes.get_xscale() == "log"
    drawn[0].canvas.draw()
    labels = [t.get_text() for t in axes.get_xticklabels() if t.get_text()]
    assert labels and "$" not in "".join(labels)
    shown = [float(t) for t in labels]  # every label a plain decimal: 0.01, 0.1
    assert all(math.isclose(math.log10(v), round(math.log10(v))) for v in shown)
    assert {0.01, 0.1} <= set(shown)


def test_the_table_lists_worlds_in_natural_order_and_skips_a_figure_of_exact_alone(swept, tmp_path):
    _, _, records = swept
    exact = [r for r in records if r["method"] == "exact"]
    renamed = [{**exact[0], "world": "world_10", "id": "world_10#exact"},
               {**exact[1], "world": "world_9", "id": "world_9#exact"}]  # fmt: skip
    path = tmp_path / "named.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in renamed))
    page = report_html(path, worst=0)
    table = page[page.index('<table id="runs">') :]
    assert table.index(">world_9<") < table.index(">world_10<")
    assert "Planned length over exact" not in page
    assert "Planned length over exact" in report_html(swept[1], worst=0)
