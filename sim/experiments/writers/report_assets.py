"""The style sheet and the script of the sweep report: plain CSS and a few lines of JavaScript,
inline in the page, so that it opens without a network.

The script shows the table of runs a page at a time (its rows wait in a template, which the
browser neither styles nor lays out until shown), sorts it by any column (a click on its
heading; again for the other direction; missing values last either way) and filters it by
text, kind of run, robot and status. Nothing else on the page needs it.
"""

from __future__ import annotations

__all__ = ["SCRIPT", "STYLE"]

STYLE = """
:root { --ink: #1e2328; --rule: #d5d9de; --head: #eef1f4; }
* { box-sizing: border-box; }
body { font: 14px/1.45 system-ui, sans-serif; margin: 0 24px 48px; color: var(--ink); }
header { border-bottom: 1px solid var(--rule); padding: 8px 0 12px; }
h1 { font-size: 22px; margin: 12px 0 4px; }
h2 { font-size: 18px; margin: 28px 0 8px; }
h3 { font-size: 14px; margin: 0 0 6px; overflow-wrap: anywhere; }
nav a { margin-right: 14px; }
dl.meta { display: grid; grid-template-columns: max-content 1fr; gap: 2px 16px; margin: 8px 0 0; }
dl.meta dt { font-weight: 600; }
dl.meta dd { margin: 0; overflow-wrap: anywhere; }
code { font-size: 12px; background: #f4f5f7; padding: 1px 4px; border-radius: 3px; }
.scroll { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; font-size: 13px; }
th, td { border: 1px solid var(--rule); padding: 3px 7px; text-align: right; white-space: nowrap; }
th { background: var(--head); position: sticky; top: 0; white-space: normal; min-width: 3em; }
td.l, th.l { text-align: left; }
tr.group th { text-align: left; background: #dfe4ea; }
#runs th { cursor: pointer; user-select: none; }
#runs th[aria-sort="ascending"]::after { content: " \\25B2"; }
#runs th[aria-sort="descending"]::after { content: " \\25BC"; }
#runs tbody tr:nth-child(even) { background: #fafbfc; }
.pager button { font: inherit; }
.sw { display: inline-block; width: 11px; height: 11px; border-radius: 2px; margin-right: 5px;
      vertical-align: -1px; background: var(--c); }
.st { font-weight: 600; color: var(--c); }
.filters { display: flex; flex-wrap: wrap; gap: 8px 14px; align-items: center; margin: 6px 0; }
.figures { display: grid; grid-template-columns: repeat(auto-fill, minmax(520px, 1fr)); gap: 16px; }
.figures figure { margin: 0; }
.figures figcaption { font-weight: 600; margin-bottom: 4px; }
.cards { display: grid; grid-template-columns: repeat(auto-fill, minmax(340px, 1fr)); gap: 16px; }
.card { border: 1px solid var(--rule); border-radius: 6px; padding: 10px; min-width: 0; }
.card ul { list-style: none; padding: 0; margin: 6px 0 0; font-size: 13px; }
.card li { margin: 2px 0; }
.videos { display: grid; grid-template-columns: repeat(auto-fill, minmax(130px, 1fr));
          gap: 8px; margin-top: 8px; }
.videos figure { margin: 0; min-width: 0; }
.videos figcaption { font-size: 12px; overflow-wrap: anywhere; }
.card video, .card .gif { display: block; width: 100%; max-height: 420px;
                          object-fit: contain; background: #f4f5f7; }
img { max-width: 100%; height: auto; }
.note { color: #5c636a; }
"""

SCRIPT = """
(function () {
  "use strict";
  var table = document.getElementById("runs");
  var source = document.getElementById("runs-rows");
  if (!table || !source) { return; }
  var body = table.tBodies[0];
  var all = Array.prototype.slice.call(source.content.querySelectorAll("tr"));
  var heads = Array.prototype.slice.call(table.tHead.rows[0].cells);
  all.forEach(function (row, index) {
    row.searchText = row.textContent.toLowerCase();
    row.order = index;
  });
  var shown = document.getElementById("shown");
  var range = document.getElementById("page-range");
  var back = document.getElementById("page-back");
  var next = document.getElementById("page-next");
  var size = document.getElementById("page-size");
  var query = document.getElementById("filter-text");
  var selects = Array.prototype.slice.call(document.querySelectorAll("select[data-column]"));
  // Text in natural order: world_9 before world_10.
  var collator = new Intl.Collator(undefined, { numeric: true });
  var matching = all;
  var page = 0;

  function render() {
    var per = Number(size.value) || matching.length || 1;
    var pages = Math.max(1, Math.ceil(matching.length / per));
    page = Math.min(page, pages - 1);
    var start = page * per;
    var rows = matching.slice(start, start + per);
    var fragment = document.createDocumentFragment();
    rows.forEach(function (row) { fragment.appendChild(row); });
    body.textContent = "";
    body.appendChild(fragment);
    shown.textContent = String(matching.length);
    range.textContent = rows.length ? (start + 1) + "\u2013" + (start + rows.length) +
      " of " + matching.length : "none";
    back.disabled = page === 0;
    next.disabled = page >= pages - 1;
  }

  function filter() {
    var text = query.value.trim().toLowerCase();
    var wanted = selects.map(function (select) {
      return [Number(select.dataset.column), select.value];
    });
    matching = all.filter(function (row) {
      if (text && row.searchText.indexOf(text) < 0) { return false; }
      return wanted.every(function (pair) {
        return !pair[1] || row.cells[pair[0]].textContent === pair[1];
      });
    });
    page = 0;
    render();
  }

  function sortBy(head) {
    var column = head.cellIndex;
    var ascending = head.getAttribute("aria-sort") !== "ascending";
    heads.forEach(function (other) { other.removeAttribute("aria-sort"); });
    head.setAttribute("aria-sort", ascending ? "ascending" : "descending");
    var keyed = all.map(function (row) {
      var text = row.cells[column].textContent.trim();
      var number = /^-?[0-9.]+(e-?[0-9]+)?/.test(text) ? parseFloat(text) : NaN;
      return { row: row, text: text, number: number };
    });
    var numeric = keyed.some(function (k) { return !isNaN(k.number); }) &&
      keyed.every(function (k) { return !isNaN(k.number) || k.text === "\u2013"; });
    var sign = ascending ? 1 : -1;
    keyed.sort(function (a, b) {
      var missingA = numeric ? isNaN(a.number) : a.text === "\u2013";
      var missingB = numeric ? isNaN(b.number) : b.text === "\u2013";
      if (missingA !== missingB) { return missingA ? 1 : -1; }
      var order = numeric ? a.number - b.number : collator.compare(a.text, b.text);
      return order !== 0 ? sign * order : a.row.order - b.row.order;
    });
    all = keyed.map(function (k) { return k.row; });
    filter();
  }

  heads.forEach(function (head) {
    head.tabIndex = 0;
    head.addEventListener("click", function () { sortBy(head); });
    head.addEventListener("keydown", function (event) {
      if (event.key === "Enter" || event.key === " ") { event.preventDefault(); sortBy(head); }
    });
  });
  query.addEventListener("input", filter);
  selects.forEach(function (select) { select.addEventListener("change", filter); });
  size.addEventListener("change", function () { page = 0; render(); });
  back.addEventListener("click", function () { page -= 1; render(); });
  next.addEventListener("click", function () { page += 1; render(); });
  filter();
})();
"""
