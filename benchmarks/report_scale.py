"""How the report scales with the runs: for each count, the time and peak memory of `testbed
report`, the page's size, and in headless Chromium the time it takes to open and to sort its
runs table by a click.

The runs are BARN rows: the bundled worlds run once with each built-in method, then repeated
as further runs of those worlds, so that every card finds its world.

    python benchmarks/report_scale.py [--counts 1000 10000]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _measure import measured

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.browser import Browser, chromium  # noqa: E402

#: Clicks the runs table's arrival heading and returns how long [ms] the page took to sort it
#: and draw the first page again.
_SORT = """new Promise(done => {
  const heading = [...document.querySelectorAll('#runs th')]
    .find(th => th.textContent.trim().startsWith('arrival'));
  const started = performance.now();
  heading.click();
  requestAnimationFrame(() => setTimeout(() => done(performance.now() - started), 0));
})"""


def barn_rows(folder: Path) -> list[dict]:
    """One run of each bundled BARN world with each built-in method, as `testbed barn` writes
    them."""
    rows = []
    for method in ("tangent-graph", "shortest-distance", "exact"):
        out = folder / f"{method}.jsonl"
        command = [sys.executable, "-m", "sim", "barn", "--method", method, "--out", str(out),
                   "--no-progress"]  # fmt: skip
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
        rows += [json.loads(line) for line in out.read_text().splitlines()]
    return rows


def repeated(rows: list[dict], count: int) -> list[dict]:
    """`count` rows: `rows` again and again, each repeat as a further run of its world."""
    out = []
    for k in range(count):
        row = json.loads(json.dumps(rows[k % len(rows)]))
        run = k // len(rows)
        world = row["barn"]["world"]
        row["barn"]["run"] = run
        row["world"] = f"world_{world}/run_{run}"
        row["id"] = f"{row['world']}#{row['method']}"
        out.append(row)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--counts", type=int, nargs="+", default=[1000, 10000])
    args = parser.parse_args()
    browser_path = chromium()
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        rows = barn_rows(folder)
        print(f"{'runs':>6} {'report [s]':>10} {'peak [MB]':>9} {'page [MB]':>9} "
              f"{'open [s]':>8} {'sort [ms]':>9}")  # fmt: skip
        for count in args.counts:
            results = folder / f"runs{count}.jsonl"
            results.write_text("".join(json.dumps(r) + "\n" for r in repeated(rows, count)))
            page = folder / f"report{count}.html"
            made = measured([sys.executable, "-m", "sim", "report", str(results), "--out",
                             str(page)], ROOT, timeout=900)  # fmt: skip
            if made.code != 0:
                raise SystemExit(f"report of {count} runs failed: {made.stderr.strip()}")
            opened = sorted_ms = float("nan")
            if browser_path is not None:
                with Browser(browser_path, width=1400, height=1000) as browser:
                    started = time.perf_counter()
                    browser.open(page.as_uri())
                    opened = time.perf_counter() - started
                    sorted_ms = float(browser.evaluate(_SORT))
            print(f"{count:6d} {made.seconds:10.2f} {made.peak_mb:9.0f} "
                  f"{page.stat().st_size / 1e6:9.2f} {opened:8.2f} {sorted_ms:9.0f}")  # fmt: skip
    if browser_path is None:
        print("no Chromium on the path: open and sort times not measured")


if __name__ == "__main__":
    main()
