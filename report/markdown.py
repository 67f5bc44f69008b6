"""`report.md`: the same content for a repository or a paper draft, PNG figures beside it."""

from __future__ import annotations

import re
from pathlib import Path

from antbench.report.content import Cell, FigureItem, ReportContent, TableItem, scope
from antbench.report.views import COMPARISONS_TITLE
from antbench.results.atomic import write_text

# The characters that make Markdown of text anywhere in a line: emphasis, code, links and images,
# raw HTML and entities, table cells, strikethrough, and the backslash itself. Labels, names and
# paths come from users and plugins and are shown as text, as html.escape does in the HTML report
# (CommonMark lets a backslash escape any ASCII punctuation). `.`, `-`, `+` and `:` act only at
# the start of a line, where no user text is put; `_` inside a word (planner_label) is no emphasis.
_ACTIVE = re.compile(r"([\\`*\[\]<>#!|~&]|(?<![A-Za-z0-9])_|_(?![A-Za-z0-9]))")


def _escape(text: str) -> str:
    """Plain text for Markdown: every active character backslash-escaped, one line."""
    return _ACTIVE.sub(lambda m: "\\" + m.group(0), " ".join(str(text).splitlines()))


def _code(text: str) -> str:
    """An inline code span that no backtick in `text` can close early."""
    text = " ".join(str(text).splitlines())
    ticks = "`" * (max((len(r) for r in re.findall(r"`+", text)), default=0) + 1)
    pad = " " if text.startswith("`") or text.endswith("`") else ""
    return f"{ticks}{pad}{text}{pad}{ticks}"


def _fence(text: str) -> str:
    """A code fence longer than any run of backticks in `text`."""
    return "`" * max(3, max((len(r) for r in re.findall(r"`+", text)), default=0) + 1)


def _link_target(path: str) -> str:
    """A relative link target that spaces, parentheses or `<` in a name cannot break."""
    if not re.search(r"[\s()<>]", path):
        return path
    return "<" + path.replace("<", "%3C").replace(">", "%3E") + ">"


def _cells(item: TableItem, indices: list[int] | range) -> list[str]:
    lines = ["| " + " | ".join(_escape(c) for c in item.columns) + " |"]
    lines.append(
        "| " + " | ".join("---:" if i > 1 else "---" for i in range(len(item.columns))) + " |"
    )
    for i in indices:
        cells = [_shown(c) for c in item.rows[i]]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _shown(cell: Cell) -> str:
    """A cell's text and detail as Markdown; the best of its column in bold."""
    text = _escape(f"{cell.text} {cell.detail}".strip())
    return f"**{text}**" if cell.best and text else text


def _table(content: ReportContent, item: TableItem, level: str = "###") -> list[str]:
    csv = f" (CSV: {_code(content.relative(item.csv))})" if item.csv is not None else ""
    lines = [f"{level} {_escape(item.title)}", "", f"{_escape(item.caption)}{csv}", ""]
    if item.shown is None or len(item.shown) == len(item.rows):
        return [*lines, *_cells(item, range(len(item.rows))), ""]
    if not item.shown:
        return [*lines, f"None of the {len(item.rows)} rows differs significantly.", ""]
    lines += [
        f"{len(item.shown)} of {len(item.rows)} rows differ significantly (all rows: the CSV).",
        "",
    ]
    return [*lines, *_cells(item, list(item.shown)), ""]


def _figure(content: ReportContent, fig: FigureItem) -> list[str]:
    others = ", ".join(_code(content.relative(p)) for p in fig.others)
    also = f" (also {others})" if others else ""
    return [
        f"![{_escape(fig.title)}]({_link_target(content.relative(fig.png))})",
        "",
        f"*{_escape(fig.title)}.* {_escape(fig.caption)}{also}",
        "",
    ]


def write_markdown(content: ReportContent, path: Path) -> Path:
    results = content.results
    suites = ", ".join(sorted({r.suite_name for r in results.runs})) or "results"
    lines = [
        f"# antbench report: {_escape(suites)}",
        "",
        f"{scope(results)}, from {_code(results.path)}.",
        "",
        "## Summary",
        "",
    ]
    if content.verdict is not None:
        verdict = content.verdict
        csv = f" (CSV: {_code(content.relative(verdict.csv))})" if verdict.csv else ""
        lines += [*_cells(verdict, range(len(verdict.rows))), ""]
        lines += [f"{_escape(verdict.caption)}{csv}.", ""]
    lines += [
        f"- **{_escape(f.question)}:** {_escape(f.text)} ([evidence](#{f.evidence}))"
        for f in content.findings
    ]
    if content.findings:
        lines.append("")
    lines += [f"**Note:** {_escape(note)}\n" for note in content.notes]
    if content.overview is not None:
        lines += _figure(content, content.overview)
    lines += ["## Tables", ""]
    grouped = [t for t in content.tables if t.group == "comparisons"]
    for item in content.tables:
        if item.group != "comparisons":
            lines += _table(content, item)
        elif item is grouped[0]:
            lines += [
                f"### {COMPARISONS_TITLE}",
                "",
                (
                    "The pairs the suite names (its `[report] compare`), each planner against its "
                    "baseline"
                    if content.suite_pairs
                    else "Every other planner label against the baseline "
                    f"**{_escape(content.baseline)}**"
                )
                + ", paired on "
                "the same problem and seed: medians of each side, the median difference (planner "
                "minus baseline) with its 95% bootstrap interval (success: b = pairs only the "
                "baseline solved, c = pairs only the planner solved), Holm-adjusted p, "
                "rank-biserial effect. A verdict `better` or `worse` means significant after "
                "Holm's correction (docs/statistics.md)."
                + (f" {_escape(content.baselines_note)}" if content.baselines_note else ""),
                "",
            ]
            lines += [line for table in grouped for line in _table(content, table, "####")]
    lines += ["## Figures", ""]
    section = None
    for fig in content.figures:
        if fig.section != section:
            section = fig.section
            lines += [f"### {_escape(section)}", ""]
        lines += _figure(content, fig)
    lines += ["## Suite", ""]
    for name, suite_path, text in content.suites():
        fence = _fence(text)
        lines += [
            f"### {_escape(name)}",
            "",
            f"read from {_code(suite_path)}",
            "",
            f"{fence}toml",
            text.rstrip(),
            fence,
            "",
        ]
    lines += ["## Environment", ""]
    env = content.environment()
    if env:
        columns = list(env[0])
        lines.append("| " + " | ".join(columns) + " |")
        lines.append("| " + " | ".join("---" for _ in columns) + " |")
        lines += ["| " + " | ".join(_escape(r[c]) for c in columns) + " |" for r in env]
    write_text(path, "\n".join(lines) + "\n")
    return path
