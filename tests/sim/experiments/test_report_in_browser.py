"""The report in a real browser (headless Chromium over the DevTools protocol): no script
error, the table sorts under a mouse click and filters as one types, every image and video
loads, and the page lays out as expected at a wide and a narrow window.

Without Chromium the tests are skipped, unless TESTBED_REQUIRE_BROWSER=1 (as CI sets it),
which makes a missing browser a failure.
"""

from __future__ import annotations

import json
import math
import os

import pytest
from PIL import Image

from sim.cli import main
from sim.core.runner import run
from sim.experiments.worlds.generate import WorldSpec
from sim.media.video import record
from tests.browser import Browser, chromium

_CHROMIUM = chromium()
if _CHROMIUM is None and os.environ.get("TESTBED_REQUIRE_BROWSER") == "1":
    raise RuntimeError("TESTBED_REQUIRE_BROWSER=1, but there is no chromium on the path")
pytestmark = pytest.mark.skipif(_CHROMIUM is None, reason="no chromium to open the report in")

SPEC_FLAGS = ["--seed", "3", "--disks", "4", "8", "--density", "0.2"]
SPEC = WorldSpec(seed=3, disks=(4, 8), density=0.2)
WORLDS = 4
METHODS = ("exact", "tangent-graph", "shortest-distance")

#: What the page looks like at each window width [CSS px]: figures and cards per row.
EXPECTED_LAYOUT = {1280: {"figures": 2, "cards": 3}, 700: {"figures": 1, "cards": 1}}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """A fixed report: 4 random worlds with 3 methods, traced, two runs with a video each (an
    MP4 and a GIF), and one run that does not arrive."""
    folder = tmp_path_factory.mktemp("report")
    results = folder / "results.jsonl"
    traces = str(folder / "traces")
    argv = ["sweep", "--generate", str(WORLDS), *SPEC_FLAGS, "--method", *METHODS,
            "--workers", "1", "--out", str(results), "--traces", traces]  # fmt: skip
    assert main(argv) == 0
    records = [json.loads(line) for line in results.read_text().splitlines()]
    for suffix, record_ in zip((".mp4", ".gif"), records[:2], strict=True):
        scenario = SPEC.scenario(int(record_["world"].rsplit("-", 1)[1]))
        video = folder / "videos" / f"{record_['method']}{suffix}"
        video.parent.mkdir(exist_ok=True)
        result, info = record(scenario, video, record_["method"], size=(160, 160),
                              progress=False)  # fmt: skip
        assert info is not None and result.steps == record_["steps"]
        record_["video"] = f"videos/{video.name}"
    # One run stopped short: a timeout whose arrival is missing, for the sort to put last.
    short = run(SPEC.scenario(0), "exact", max_time=0.5)
    records[2] |= {"status": str(short.status), "arrival_time": None}
    results.write_text("".join(json.dumps(r) + "\n" for r in records))
    page = folder / "site" / "report.html"
    assert main(["report", str(results), "--out", str(page), "--worst", "all"]) == 0
    return page, records


@pytest.fixture(scope="module")
def browser(report):
    with Browser(_CHROMIUM, width=1280, height=900) as opened:
        opened.open(report[0].as_uri())
        yield opened


def _column(browser, heading: str) -> list[str]:
    index = browser.evaluate(
        f"Array.from(document.querySelectorAll('#runs thead th')).findIndex("
        f"th => th.textContent.trim() === {json.dumps(heading)})"
    )
    assert index >= 0, heading
    return browser.evaluate(
        f"Array.from(document.querySelectorAll('#runs tbody tr')).filter(r => !r.hidden)"
        f".map(r => r.cells[{index}].textContent.trim())"
    )


def _click_heading(browser, heading: str) -> str:
    centre = browser.evaluate(
        f"(() => {{ const th = Array.from(document.querySelectorAll('#runs thead th')).find("
        f"th => th.textContent.trim().startsWith({json.dumps(heading)}));"
        f"th.scrollIntoView({{block: 'center'}}); const r = th.getBoundingClientRect();"
        f"return [r.x + r.width / 2, r.y + r.height / 2]; }})()"
    )
    browser.click(*centre)
    return browser.evaluate(
        f"Array.from(document.querySelectorAll('#runs thead th')).find(th => "
        f"th.textContent.trim().startsWith({json.dumps(heading)})).getAttribute('aria-sort')"
    )


def test_the_page_logs_no_script_error(browser):
    assert browser.evaluate("document.readyState") == "complete"
    assert browser.evaluate("document.getElementById('shown').textContent") == str(
        WORLDS * len(METHODS)
    )
    assert browser.errors() == []


def test_a_click_on_a_heading_sorts_the_table_and_a_second_reverses_it(browser, report):
    _, records = report
    as_written = _column(browser, "arrival [s]")
    assert _click_heading(browser, "arrival [s]") == "ascending"
    ascending = _column(browser, "arrival [s]")
    expected = sorted(f"{r['arrival_time']:.3f}" for r in records if r["arrival_time"] is not None)
    assert ascending == [*sorted(expected, key=float), "–"]
    assert ascending != as_written
    assert _click_heading(browser, "arrival [s]") == "descending"
    assert _column(browser, "arrival [s]") == [*sorted(expected, key=float, reverse=True), "–"]
    assert _click_heading(browser, "world") == "ascending"
    assert _column(browser, "world") == sorted(r["world"] for r in records)
    assert browser.errors() == []


def test_typing_in_the_filter_keeps_the_matching_runs(browser, report):
    _, records = report
    centre = browser.evaluate(
        "(() => { const e = document.getElementById('filter-text'); e.scrollIntoView();"
        "const r = e.getBoundingClientRect(); return [r.x + 10, r.y + r.height / 2]; })()"
    )
    browser.click(*centre)
    browser.type("shortest")
    kinds = _column(browser, "kind of run")
    assert kinds == ["shortest-distance"] * WORLDS
    assert browser.evaluate("document.getElementById('shown').textContent") == str(WORLDS)
    browser.evaluate(
        "(() => { const e = document.getElementById('filter-text'); e.value = '';"
        "e.dispatchEvent(new Event('input')); })()"
    )
    assert len(_column(browser, "kind of run")) == len(records)


def test_every_image_and_video_loads(browser):
    images = browser.evaluate(
        "Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth])"
    )
    # 4 figures, a card per world, and the GIF.
    assert len(images) == 4 + WORLDS + 1
    assert all(complete and width > 0 for _, complete, width in images), images
    videos = browser.evaluate(
        "Promise.all(Array.from(document.querySelectorAll('video')).map(v => new Promise("
        "done => { const report = () => done([v.readyState, v.videoWidth, v.error === null]);"
        "if (v.readyState >= 1) { report(); return; }"
        "v.addEventListener('loadedmetadata', report); v.addEventListener('error', report);"
        "setTimeout(report, 30000); })))"
    )
    assert videos == [[videos[0][0], 160, True]] and videos[0][0] >= 1
    assert browser.errors() == []


def _layout(browser) -> dict:
    return browser.evaluate(
        """(() => {
        const box = e => { const r = e.getBoundingClientRect();
          return {x: r.x + scrollX, y: r.y + scrollY, w: r.width, h: r.height}; };
        const rows = sel => { const tops = Array.from(document.querySelectorAll(sel))
          .map(e => Math.round(box(e).y)); return tops.filter(t => t === tops[0]).length; };
        return {
          width: innerWidth, scrollWidth: document.documentElement.scrollWidth,
          height: document.documentElement.scrollHeight,
          sections: ['header', '#summary', '#figures', '#runs-section', '#worlds']
            .map(s => box(document.querySelector(s))),
          figures: rows('.figures figure'), cards: rows('.card'),
          inCards: Array.from(document.querySelectorAll('.card')).map(c => {
            const outer = box(c);
            return Array.from(c.querySelectorAll('img, video')).every(e => { const b = box(e);
              return b.x >= outer.x - 1 && b.x + b.w <= outer.x + outer.w + 1 && b.w > 100; });
          }),
          runsTable: box(document.getElementById('runs')),
        }; })()"""
    )


@pytest.mark.parametrize("width", sorted(EXPECTED_LAYOUT, reverse=True))
def test_the_page_lays_out_as_expected_at_a_wide_and_a_narrow_window(browser, tmp_path, width):
    browser.call("Emulation.setDeviceMetricsOverride", width=width, height=900,
                 deviceScaleFactor=1, mobile=False)  # fmt: skip
    layout = _layout(browser)
    assert layout["width"] == width
    # Nothing wider than the window but inside its own scrolling box.
    assert layout["scrollWidth"] <= width
    tops = [section["y"] for section in layout["sections"]]
    assert tops == sorted(tops) and len(set(tops)) == len(tops)
    for section in layout["sections"]:
        assert section["w"] <= width and section["x"] >= 0
    expected = EXPECTED_LAYOUT[width]
    assert (layout["figures"], layout["cards"]) == (expected["figures"], expected["cards"])
    assert all(layout["inCards"]) and len(layout["inCards"]) == WORLDS
    # The screenshot shows that page: as wide as the window, as tall as the page.
    shot = tmp_path / f"report-{width}.png"
    browser.screenshot(shot)
    with Image.open(shot) as image:
        assert image.size == (width, math.ceil(layout["height"]))
        # The figures are where the layout says: many colours in the first figure's box.
        figure = browser.evaluate(
            "(() => { const r = document.querySelector('.figures img').getBoundingClientRect();"
            "return [r.x + scrollX, r.y + scrollY, r.width, r.height]; })()"
        )
        x, y, w, h = (round(v) for v in figure)
        colours = image.convert("RGB").crop((x, y, x + w, y + h)).getcolors(1 << 16)
        assert colours is not None and len(colours) > 20
    browser.call("Emulation.setDeviceMetricsOverride", width=1280, height=900,
                 deviceScaleFactor=1, mobile=False)  # fmt: skip


def test_many_runs_show_a_page_at_a_time_and_sort_across_every_page(browser, report, tmp_path):
    page, records = report
    # 300 runs: the 12 of the fixed report, again and again under other world names.
    many = [{**r, "world": f"w{k:03d}-{r['world']}", "id": f"w{k:03d}#{r['method']}",
             "arrival_time": None if r["arrival_time"] is None else r["arrival_time"] + k}
            for k in range(25) for r in records]  # fmt: skip
    results = tmp_path / "many.jsonl"
    results.write_text("".join(json.dumps(r) + "\n" for r in many))
    site = tmp_path / "many.html"
    assert main(["report", str(results), "--out", str(site), "--worst", "1"]) == 0
    browser.open(site.as_uri())
    try:
        assert len(_column(browser, "world")) == 250
        assert browser.evaluate("document.getElementById('page-range').textContent") == (
            "1–250 of 300"
        )
        # The last arrival time of all is on the second page, once sorted.
        _click_heading(browser, "arrival [s]")
        _click_heading(browser, "arrival [s]")
        latest = max(r["arrival_time"] for r in many if r["arrival_time"] is not None)
        assert _column(browser, "arrival [s]")[0] == f"{latest:.3f}"
        centre = browser.evaluate(
            "(() => { const b = document.getElementById('page-next'); b.scrollIntoView();"
            "const r = b.getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2];"
            "})()"
        )
        browser.click(*centre)
        second = _column(browser, "arrival [s]")
        assert len(second) == 50 and second[-1] == "–"
        assert browser.errors() == []
    finally:
        browser.open(page.as_uri())
