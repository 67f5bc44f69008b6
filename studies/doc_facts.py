"""The figures the README and docs quote, each from one source, so that none goes stale unseen.

A figure is either computed from the code (the shipped suites' trials, maps, problems, labels,
seeds) or measured (`benchmarks/measurements.toml`: each with its value, date, commit, machine
and command). In README.md and docs/*.md it is written as a span the reader does not see:

    the default suite has <!-- fact:suite.default.trials -->520<!-- /fact --> trials

and docs/harness.md holds the generated table of the measurements between `<!-- measurements -->`
and `<!-- /measurements -->`. Rewrite every span and the table from their sources with

    python -m studies.doc_facts          # after changing a suite or measuring again
    python -m studies.doc_facts --check  # exit 1 naming each stale span (tests do)

A measured figure changes only when someone measures again and edits measurements.toml. A tool
for a clone (it edits the clone's README and docs), not for an installed antbench.
"""

from __future__ import annotations

import argparse
import re
import sys
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MEASUREMENTS = ROOT / "benchmarks" / "measurements.toml"
TABLE_DOC = "docs/harness.md"

_SPAN = re.compile(r"<!-- fact:([\w.-]+) -->(.*?)<!-- /fact -->", re.S)
_TABLE = re.compile(r"(<!-- measurements -->\n)(.*?)(<!-- /measurements -->)", re.S)


@dataclass(frozen=True)
class Measurement:
    """One measured figure and what a reader needs to trust or repeat it."""

    name: str
    shown: str  # as the docs quote it, e.g. "58 s"
    what: str
    date: str
    commit: str  # the antbench commit measured
    machine: str
    command: str


def doc_files(root: Path = ROOT) -> list[Path]:
    return [root / "README.md", *sorted((root / "docs").glob("*.md"))]


def suite_facts() -> dict[str, str]:
    """`suite.NAME.{trials,maps,problems,labels,seeds,pairs}` for every shipped suite.

    `pairs` is what a paired comparison of two labels gets: problems x seeds.
    """
    from antbench.benchmarks.errors import SuiteError
    from antbench.benchmarks.suite import load_suite, packaged_suites

    facts = {}
    for name, path in packaged_suites().items():
        try:
            suite = load_suite(path)
        except SuiteError:
            # the literature and movingai-scale suites need map folders outside the repository
            # (docs/suites.md gives their counts as `antbench run` prints them); every other one
            # always loads (tests/test_suite.py)
            continue
        problems = sum(len(suite_map.problems) for suite_map in suite.maps)
        counts = {
            "trials": len(suite.trials()),
            "maps": len(suite.maps),
            "problems": problems,
            "labels": len(suite.planners),
            "seeds": len(suite.seeds),
            "pairs": problems * len(suite.seeds),
        }
        facts.update({f"suite.{name}.{key}": str(value) for key, value in counts.items()})
    return facts


def measurements(path: Path = MEASUREMENTS) -> dict[str, Measurement]:
    """The measured figures; each table of the file must give every field."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    found = {}
    for name, entry in data.items():
        fields = ("shown", "what", "date", "commit", "machine", "command")
        missing = [key for key in fields if not str(entry.get(key, "")).strip()]
        if missing or set(entry) - set(fields):
            raise ValueError(
                f"{path}: [{name}] needs exactly {', '.join(fields)}; missing {missing}, "
                f"unknown {sorted(set(entry) - set(fields))}"
            )
        found[name] = Measurement(name, **{key: str(entry[key]) for key in fields})
    return found


def all_facts() -> dict[str, str]:
    measured = {f"measured.{m.name}": m.shown for m in measurements().values()}
    return {**suite_facts(), **measured}


def measurement_table(found: Iterable[Measurement]) -> str:
    rows = [
        "| figure | value | measured | machine | command |",
        "| --- | --- | --- | --- | --- |",
    ]
    rows += [
        f"| {m.what} (`measured.{m.name}`) | {m.shown} | {m.date}, commit {m.commit} | "
        f"{m.machine} | `{m.command}` |"
        for m in found
    ]
    return "\n".join(rows) + "\n"


def render(text: str, facts: dict[str, str], table: str | None = None) -> tuple[str, list[str]]:
    """The text with every span (and the measurement table) current; and what was stale."""
    stale: list[str] = []

    def span(match: re.Match[str]) -> str:
        name, shown = match.group(1), match.group(2)
        if name not in facts:
            raise KeyError(f"unknown fact {name!r} (known: {', '.join(sorted(facts))})")
        if shown != facts[name]:
            stale.append(f"{name}: the text says {shown!r}, the source {facts[name]!r}")
        return f"<!-- fact:{name} -->{facts[name]}<!-- /fact -->"

    text = _SPAN.sub(span, text)
    if table is not None:
        match = _TABLE.search(text)
        if match is None:
            raise KeyError("no <!-- measurements --> ... <!-- /measurements --> block")
        if match.group(2) != table:
            stale.append("the measurement table")
        text = text[: match.start(2)] + table + text[match.end(2) :]
    return text, stale


def update(root: Path = ROOT, *, write: bool) -> list[str]:
    """Render every doc file; write the changes when `write`. Returns 'FILE: stale ...' lines."""
    facts = all_facts()
    table = measurement_table(measurements().values())
    report = []
    for path in doc_files(root):
        text = path.read_text(encoding="utf-8")
        relative = path.relative_to(root).as_posix()
        new, stale = render(text, facts, table if relative == TABLE_DOC else None)
        report += [f"{relative}: {line}" for line in stale]
        if write and new != text:
            path.write_text(new, encoding="utf-8")
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m studies.doc_facts")
    parser.add_argument(
        "--check", action="store_true", help="change nothing; exit 1 when a figure is stale"
    )
    args = parser.parse_args(argv)
    stale = update(write=not args.check)
    for line in stale:
        print(line, file=sys.stderr)
    if args.check:
        return 1 if stale else 0
    print(f"{len(stale)} figures rewritten", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
