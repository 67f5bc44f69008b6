"""`index.html`: one page (inline CSS and script, no network), self-contained while its figures
are few enough to embed as base64 PNG, else linking the PNG files beside it (INLINE_BYTES).

The page opens with the findings and the overview figure, then the tables, the figures, the suite
and the environment. A few lines of inline script make every data table sortable (click a header),
filterable (a box above it) and, past PAGE_ROWS rows, paged; without script the page reads the
same, less those three.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

from antbench.report.content import Cell, FigureItem, ReportContent, TableItem, scope
from antbench.report.views import COMPARISONS_ANCHOR, COMPARISONS_TITLE
from antbench.results.atomic import write_text

CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5rem auto; max-width: 1320px; color: #111;
       line-height: 1.4; padding: 0 1rem; }
h1 { font-size: 1.6rem; margin-bottom: 0.3rem; }
h1, h2, h3, h4 { line-height: 1.2; }
.lead { margin-top: 0; color: #333; }
#findings { margin: 0.4rem 0 0.8rem; padding-left: 1.2rem; }
#findings li { margin: 0.15rem 0; }
table { border-collapse: collapse; margin: 0.3rem 0 1.2rem; font-size: 0.82rem; }
th, td { border: 1px solid #bbb; padding: 0.15rem 0.4rem; text-align: right; vertical-align: top; }
th { background: #eee; position: sticky; top: 0; cursor: pointer; }
td.text, th.text { text-align: left; }
td { white-space: nowrap; }
td.wrap { white-space: normal; overflow-wrap: anywhere; max-width: 28rem; }
td small { display: block; color: #555; font-size: 0.72rem; }
tr.worse td { background: #fde2e1; }
tr.better td { background: #e1f5e4; }
.legend span { display: inline-block; padding: 0 0.4rem; margin-right: 0.6rem;
               border: 1px solid #bbb; }
.legend .worse { background: #fde2e1; } .legend .better { background: #e1f5e4; }
figure { margin: 0.6rem 0 1.4rem; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figure.overview img { max-width: 900px; }
figcaption { font-size: 0.88rem; color: #333; }
.gallery { display: grid; grid-template-columns: repeat(auto-fill, minmax(600px, 1fr));
           gap: 0 1rem; }
pre { background: #f6f6f6; padding: 0.75rem; overflow-x: auto; font-size: 0.85rem; }
.scroll { overflow-x: auto; max-width: 100%; }
nav a { margin-right: 1rem; }
.pager { font-size: 0.82rem; margin: -0.9rem 0 1.2rem; }
.pager button { font: inherit; }
input.filter { font: inherit; font-size: 0.82rem; margin: 0.2rem 0; padding: 0.1rem 0.3rem;
               width: 16rem; }
details > summary { cursor: pointer; color: #0645ad; margin: 0.2rem 0 0.4rem; }
.verdict table { font-size: 0.86rem; margin-bottom: 0.2rem; }
.verdict td small { display: inline; margin-left: 0.3rem; }
.verdict th { cursor: default; }
.verdict tr.group-start td { border-top: 2px solid #777; }
.verdict td.best { background: #fff1b8; }
.verdict .caption { font-size: 0.8rem; color: #444; margin: 0 0 0.6rem; max-width: 64rem; }
"""

# Sorting, filtering and paging: a filter box above each data table; a header click sorts by its
# column (the cells' data-v values: numbers as numbers, text as text), a second click reverses; a
# table of more than PAGE_ROWS rows shows PAGE_ROWS of the rows that pass the filter at a time,
# with buttons for the next and the previous page. Without script every row shows.
PAGE_ROWS = 50
SCRIPT = """
document.querySelectorAll("table.data").forEach(function (table) {
  var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
  var size = rows.length > PAGE ? PAGE : 0, page = 0, words = "";
  var box = document.createElement("input");
  box.type = "search"; box.className = "filter"; box.placeholder = "filter rows";
  box.setAttribute("aria-label", "filter the rows of this table");
  table.parentNode.parentNode.insertBefore(box, table.parentNode);
  var pager = document.createElement("div"), info = document.createElement("span");
  var back = document.createElement("button"), on = document.createElement("button");
  back.type = on.type = "button"; back.textContent = "previous"; on.textContent = "next";
  pager.className = "pager"; pager.appendChild(back); pager.appendChild(info);
  pager.appendChild(on);
  if (size) { table.parentNode.parentNode.insertBefore(pager, table.parentNode.nextSibling); }
  function show() {
    var kept = rows.filter(function (r) { return words === "" ||
      r.textContent.toLowerCase().indexOf(words) >= 0; });
    var pages = size ? Math.max(1, Math.ceil(kept.length / size)) : 1;
    page = Math.max(0, Math.min(page, pages - 1));
    rows.forEach(function (r) { r.hidden = true; });
    kept.forEach(function (r, i) { r.hidden = size > 0 &&
      (i < page * size || i >= (page + 1) * size); });
    if (size) {
      var first = kept.length ? page * size + 1 : 0;
      info.textContent = " rows " + first + "-" + Math.min(kept.length, (page + 1) * size) +
        " of " + kept.length + " ";
      back.disabled = page === 0; on.disabled = page >= pages - 1;
    }
  }
  back.addEventListener("click", function () { page -= 1; show(); });
  on.addEventListener("click", function () { page += 1; show(); });
  box.addEventListener("input", function () {
    words = box.value.toLowerCase(); page = 0; show();
  });
  Array.prototype.forEach.call(table.tHead.rows[0].cells, function (th, i) {
    th.title = "sort by this column";
    th.addEventListener("click", function () {
      var down = th.dataset.order === "up";
      th.dataset.order = down ? "down" : "up";
      rows.sort(function (a, b) {
        var x = a.cells[i].dataset.v, y = b.cells[i].dataset.v, nx = Number(x), ny = Number(y);
        var c = (x !== "" && y !== "" && !isNaN(nx) && !isNaN(ny)) ? nx - ny :
          String(x).localeCompare(String(y));
        return down ? -c : c;
      });
      rows.forEach(function (r) { body.appendChild(r); });
      show();
    });
  });
  show();
});
""".replace("PAGE", str(PAGE_ROWS))

# The page embeds its figures (one self-contained file) while their PNGs total at most this many
# bytes; past it (a large store's many figures) it links the files beside it in figures/.
INLINE_BYTES = 8_000_000


def _sort_value(cell: Cell) -> str:
    if cell.sort is None:
        return ""
    if isinstance(cell.sort, float):
        return repr(cell.sort)
    return html.escape(str(cell.sort), quote=True)


def _cell(cell: Cell) -> str:
    flags = (("text", not cell.numeric), ("wrap", cell.wrap), ("best", cell.best))
    classes = " ".join(name for name, on in flags if on)
    detail = f"<small>{html.escape(cell.detail)}</small>" if cell.detail else ""
    attr = f' class="{classes}"' if classes else ""
    text = f"<strong>{html.escape(cell.text)}</strong>" if cell.best else html.escape(cell.text)
    return f'<td{attr} data-v="{_sort_value(cell)}">{text}{detail}</td>'


def _data_table(item: TableItem, indices: list[int] | range) -> str:
    numeric = [all(row[i].numeric for row in item.rows) if item.rows else True
               for i in range(len(item.columns))]  # fmt: skip
    head = "".join(
        f"<th>{html.escape(c)}</th>" if numeric[i] else f'<th class="text">{html.escape(c)}</th>'
        for i, c in enumerate(item.columns)
    )
    body = []
    for i in indices:
        shade = item.row_classes[i] if i < len(item.row_classes) else ""
        cls = f' class="{shade}"' if shade else ""
        body.append(f"<tr{cls}>{''.join(_cell(c) for c in item.rows[i])}</tr>")
    kind = "data" if item.interactive else "plain"
    return (
        f'<div class="table"><div class="scroll"><table class="{kind}"><thead><tr>{head}</tr>'
        f"</thead><tbody>{''.join(body)}</tbody></table></div></div>"
    )


def _csv_note(content: ReportContent, item: TableItem) -> str:
    if item.csv is None:
        return ""
    return f" (CSV: <code>{html.escape(content.relative(item.csv))}</code>)"


def _table(content: ReportContent, item: TableItem, level: str = "h3") -> str:
    heading = f'<{level} id="{item.anchor}">{html.escape(item.title)}</{level}>'
    caption = f"<p>{html.escape(item.caption)}{_csv_note(content, item)}</p>"
    every = range(len(item.rows))
    if item.collapsed:
        return (
            f"{heading}{caption}<details><summary>show the {len(item.rows)} rows</summary>"
            f"{_data_table(item, every)}</details>"
        )
    if item.shown is None or len(item.shown) == len(item.rows):
        return heading + caption + _data_table(item, every)
    if item.shown:
        shown = (
            f"<p>{len(item.shown)} of {len(item.rows)} rows differ significantly:</p>"
            + _data_table(item, list(item.shown))
        )
    else:
        shown = f"<p>None of the {len(item.rows)} rows differs significantly.</p>"
    return (
        f"{heading}{caption}{shown}<details><summary>all {len(item.rows)} rows</summary>"
        f"{_data_table(item, every)}</details>"
    )


def _image(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def inline_figures(content: ReportContent) -> bool:
    """Whether the page embeds its figures: while their PNGs total at most INLINE_BYTES."""
    figures = ([content.overview] if content.overview else []) + content.figures
    return sum(f.png.stat().st_size for f in figures) <= INLINE_BYTES


def _figure(content: ReportContent, fig: FigureItem, kind: str = "", inline: bool = True) -> str:
    others = ", ".join(f"<code>{html.escape(content.relative(p))}</code>" for p in fig.others)
    vector = f" (also {others})" if others else ""
    opening = f'<figure class="{kind}">' if kind else "<figure>"
    source = _image(fig.png) if inline else html.escape(content.relative(fig.png), quote=True)
    lazy = "" if inline else ' loading="lazy"'
    return (
        f'{opening}<img src="{source}"{lazy} alt="{html.escape(fig.title)}">'
        f"<figcaption><strong>{html.escape(fig.title)}.</strong> {html.escape(fig.caption)}"
        f"{vector}</figcaption></figure>"
    )


def _verdict(content: ReportContent, item: TableItem) -> str:
    """The verdict table: compact, not sortable (its rows are grouped by family)."""
    caption = f'<p class="caption">{html.escape(item.caption)}{_csv_note(content, item)}.</p>'
    return (
        f'<div id="{item.anchor}" class="verdict">{_data_table(item, range(len(item.rows)))}'
        f"{caption}</div>"
    )


LEGEND = (
    '<p class="legend">Shading: <span class="better">better</span> the planner is significantly '
    "better than the baseline (Holm-adjusted p below alpha and the difference past the "
    'threshold); <span class="worse">worse</span> significantly worse; no shading: no '
    "significant difference. See docs/statistics.md.</p>"
)


def _comparisons(content: ReportContent, items: list[TableItem], baseline: str) -> list[str]:
    parts = [
        f'<h3 id="{COMPARISONS_ANCHOR}">{html.escape(COMPARISONS_TITLE)}</h3>',
        "<p>"
        + (
            "The pairs the suite names (its <code>[report] compare</code>), each planner against "
            "its baseline"
            if content.suite_pairs
            else "Every other planner label against the baseline "
            f"<strong>{html.escape(baseline)}</strong>"
        )
        + ", paired on the same problem and seed: the median of each side, the median "
        "difference (planner minus baseline) with its 95% bootstrap interval, the Wilcoxon "
        "signed-rank p (success: exact McNemar, with b = pairs only the baseline solved and "
        "c = pairs only the planner solved), Holm-adjusted across the maps and the pooled test, "
        "and the rank-biserial effect. Each metric shows the rows that differ; all rows are one "
        "click away and in the CSV."
        + (f" {html.escape(content.baselines_note)}" if content.baselines_note else "")
        + "</p>",
        LEGEND,
    ]
    parts += [_table(content, item, level="h4") for item in items]
    return parts


def _environment(content: ReportContent) -> list[str]:
    env = content.environment()
    if not env:
        return []
    columns = list(env[0])
    return [
        '<div class="scroll"><table><thead><tr>'
        + "".join(f'<th class="text">{html.escape(c)}</th>' for c in columns)
        + "</tr></thead><tbody>"
        + "".join(
            "<tr>"
            + "".join(f'<td class="text wrap">{html.escape(r[c])}</td>' for c in columns)
            + "</tr>"
            for r in env
        )
        + "</tbody></table></div>"
    ]


def write_html(content: ReportContent, path: Path) -> Path:
    results = content.results
    suites = ", ".join(sorted({r.suite_name for r in results.runs}))
    title = f"antbench report: {suites}" if suites else "antbench report"
    inline = inline_figures(content)
    linked = (
        ""
        if inline
        else (
            " The figures are the PNG files in <code>figures/</code> beside this page (too many to "
            "embed): keep the folder with the page."
        )
    )
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(title)}</title><style>{CSS}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f'<p class="lead">{html.escape(scope(results))}, from '
        f"<code>{html.escape(str(results.path))}</code>.{linked}</p>",
        '<h2 id="summary">Summary</h2>',
    ]
    if content.verdict is not None:
        parts.append(_verdict(content, content.verdict))
    if content.findings:
        parts.append('<ul id="findings">')
        parts += [
            f"<li><strong>{html.escape(f.question)}:</strong> {html.escape(f.text)} "
            f'<a href="#{f.evidence}">evidence</a></li>'
            for f in content.findings
        ]
        parts.append("</ul>")
    parts += [f"<p><strong>Note:</strong> {html.escape(note)}</p>" for note in content.notes]
    if content.overview is not None:
        parts.append(_figure(content, content.overview, "overview", inline))
    parts.append(
        '<nav><a href="#tables">Tables</a><a href="#figures">Figures</a>'
        '<a href="#suite">Suite</a><a href="#environment">Environment</a></nav>'
    )
    parts.append('<h2 id="tables">Tables</h2>')
    grouped = [t for t in content.tables if t.group == "comparisons"]
    for item in content.tables:
        if item.group != "comparisons":
            parts.append(_table(content, item))
        elif item is grouped[0]:
            parts += _comparisons(content, grouped, content.baseline)
    parts.append('<h2 id="figures">Figures</h2>')
    section = None
    for fig in content.figures:
        if fig.section != section:
            if section is not None:
                parts.append("</div>")
            section = fig.section
            layout = "gallery" if fig.small else "figures"
            parts.append(f'<h3>{html.escape(section)}</h3><div class="{layout}">')
        parts.append(_figure(content, fig, inline=inline))
    if section is not None:
        parts.append("</div>")
    parts.append('<h2 id="suite">Suite</h2>')
    for name, suite_path, text in content.suites():
        parts.append(
            f"<h3>{html.escape(name)}</h3><p>read from <code>{html.escape(suite_path)}"
            f"</code></p><pre>{html.escape(text)}</pre>"
        )
    parts.append('<h2 id="environment">Environment</h2>')
    parts += _environment(content)
    parts.append(f"<script>{SCRIPT}</script></body></html>")
    write_text(path, "\n".join(parts))
    return path
