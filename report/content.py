"""What a report holds, built once from a store and written out as HTML and as Markdown."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from antbench.results.reader import Results


@dataclass(frozen=True)
class FigureItem:
    section: str  # "maps", "convergence", ...
    title: str
    caption: str
    png: Path
    others: tuple[Path, ...] = ()  # the same figure in the other formats asked for (SVG, PDF)
    small: bool = False  # shown two to a row (the maps)


@dataclass(frozen=True)
class Cell:
    """One shown cell: its text, an optional second line (an interval), and its sort key."""

    text: str
    detail: str = ""  # the interval or quartiles, shown after the text
    sort: float | str | None = None  # what a click on the column header sorts by
    numeric: bool = True
    wrap: bool = False  # long text (a sentence) that may break over lines in HTML
    best: bool = False  # the best of its column (the verdict table): bold on the page and in MD


@dataclass(frozen=True)
class TableItem:
    """A table as shown (human headers, rounded cells), with the CSV that holds every value.

    `shown` are the indices of the rows shown by default (None: all); the others are one click
    away (HTML) or in the CSV (Markdown). `collapsed` tables start folded in HTML.
    """

    title: str
    anchor: str
    caption: str
    columns: tuple[str, ...]
    rows: list[tuple[Cell, ...]]
    csv: Path | None = None
    row_classes: tuple[str, ...] = ()  # "better", "worse" or "" per row (the shading)
    shown: tuple[int, ...] | None = None
    collapsed: bool = False
    group: str = ""  # tables of one group (the comparisons) share a heading and a legend
    interactive: bool = True  # a filter box and sortable columns on the page


@dataclass(frozen=True)
class Finding:
    """One sentence of the summary: the question it answers, the answer, where the evidence is."""

    question: str
    text: str
    evidence: str  # an anchor of the page (a table or figure section)


@dataclass
class ReportContent:
    results: Results
    out_dir: Path
    figures: list[FigureItem] = field(default_factory=list)
    tables: list[TableItem] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)
    overview: FigureItem | None = None
    verdict: TableItem | None = None  # the table the report opens with
    csv_files: list[Path] = field(default_factory=list)
    baseline: str = ""
    # the paired tables are the suite's own `[report] compare` pairs (not "every other label
    # against the baseline")
    suite_pairs: bool = False
    # what the page says of pairs whose baseline is not `baseline` ("" when there are none)
    baselines_note: str = ""

    def environment(self) -> list[dict[str, str]]:
        """One row per `antbench run` invocation: where, when, with what."""
        rows = []
        for run in self.results.runs:
            versions = ", ".join(f"{k} {v}" for k, v in sorted(run.versions.items()))
            rows.append(
                {
                    "run": str(run.run_id),
                    "suite": run.suite_name,
                    "status": run.status,
                    "started": run.started_at or "",
                    "ended": run.ended_at or "",
                    "antbench": run.antbench_version,
                    "git commit": run.git_commit or "",
                    "host": run.host,
                    "cpu": run.cpu,
                    "python": run.python.split()[0] if run.python else "",
                    "packages": versions,
                }
            )
        return rows

    def suites(self) -> list[tuple[str, str, str]]:
        """(name, path, text) of each distinct suite text in the store."""
        seen: dict[str, tuple[str, str, str]] = {}
        for run in self.results.runs:
            seen.setdefault(
                run.suite_hash or run.suite_text,
                # a suite given as text (the Python API) has no file: NULL suite_path
                (run.suite_name, run.suite_path or "(no file: given as text)", run.suite_text),
            )
        return list(seen.values())

    def relative(self, path: Path) -> str:
        return path.relative_to(self.out_dir).as_posix()


def counted(n: int, noun: str) -> str:
    """'1 map', '18 maps'."""
    return f"{n} {noun}{'s' * (n != 1)}"


def scope(results: Results) -> str:
    """What the report covers: '558 trials of 4 planner labels on 18 maps (18 problems)'."""
    return (
        f"{counted(len(results.trials), 'trial')} of "
        f"{counted(len(results.labels), 'planner label')} on {counted(len(results.maps), 'map')} "
        f"({counted(len(results.problems), 'problem')})"
    )
