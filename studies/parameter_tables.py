"""The docs' tables of planner parameters and iterations, written from the planners' declarations.

A planner declares each parameter once (`antbench.planners.parameters.param`) and what one of its
iterations is (`Planner.iteration`); the tables in README.md and docs/*.md that show them are
written from those declarations, between markers the reader does not see:

    <!-- parameters:astar -->                     name, type, default, allowed values, meaning
    <!-- parameters:aco-classic,aco-modified -->  one default column per planner
    <!-- parameters:aco-classic,aco-mmas changed -->  only the rows whose defaults differ
    <!-- /parameters -->

    <!-- iterations:* -->                         what one iteration is, for every built-in
    <!-- iterations:rrtstar,prmstar -->           ... or for these planners
    <!-- /iterations -->

The iteration table has one row per class that declares `iteration`: its registered names, or
"every `ColonyPlanner`" when the declaring class is a base that is not registered itself (so a
new colony variant adds no row). Rewrite every table with

    python -m studies.parameter_tables          # after changing a declaration
    python -m studies.parameter_tables --check  # exit 1 naming each stale table

A tool for a clone (it edits the clone's docs), like `studies.doc_facts`, and kept
apart from it so that either can move on its own.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from antbench.planners import registry
from antbench.planners.parameters import Param, parameters, shown_default
from antbench.results.labels import iteration_unit

ROOT = Path(__file__).resolve().parent.parent
BUILT_IN = "antbench"  # the distribution whose planners `*` means

_BLOCK = re.compile(r"<!-- (parameters|iterations):([^>]*?) -->\n(.*?)<!-- /\1 -->", re.S)


def doc_files(root: Path = ROOT) -> list[Path]:
    return [root / "README.md", *sorted((root / "docs").glob("*.md"))]


def built_in_names() -> list[str]:
    """The registered planners antbench itself declares, sorted."""
    return sorted(c.name for c in registry.discover() if c.distribution == BUILT_IN)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _code(text: str) -> str:
    return f"`{text}`" if text else ""


def parameter_table(names: list[str], changed: bool = False) -> str:
    """The Markdown table of these planners' parameters (a default column each when several)."""
    specs = {name: {p.name: p for p in parameters(registry.load(name))} for name in names}
    order: list[str] = []
    for found in specs.values():
        order += [key for key in found if key not in order]
    rows = []
    for key in order:
        present = [found[key] for found in specs.values() if key in found]
        first: Param = present[0]
        defaults = [
            shown_default(specs[name][key].default) if key in specs[name] else "-" for name in names
        ]
        if changed and len(set(defaults)) == 1:
            continue
        cells = [_code(key), _cell(first.type_text), _cell(first.allowed)]
        cells += [_code(d) if d != "-" else d for d in defaults]
        cells.append(_cell(first.meaning))
        rows.append(cells)
    if len(names) == 1:
        header = ["parameter", "type", "allowed", "default", "meaning"]
    else:
        header = ["parameter", "type", "allowed", *(f"`{n}`" for n in names), "meaning"]
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += ["| " + " | ".join(cells) + " |" for cells in rows]
    return "\n".join(lines) + "\n"


def _owner(cls: type) -> type:
    """The class whose own body declares `iteration` (the nearest in the MRO)."""
    return next(k for k in cls.__mro__ if "iteration" in k.__dict__)


def iteration_table(names: list[str]) -> str:
    """What one iteration is and the unit the report counts it in (`iteration_unit`), a row per
    declaring class (docs/contract.md's table)."""
    classes = {name: registry.load(name) for name in names}
    registered = {cls: name for name, cls in classes.items()}
    groups: dict[type, list[str]] = {}
    for name, cls in classes.items():
        groups.setdefault(_owner(cls), []).append(name)
    lines = ["| planner | one iteration | counted in |", "| --- | --- | --- |"]
    for owner, members in groups.items():
        if owner in registered:
            label = ", ".join(f"`{n}`" for n in members)
        else:  # a base that is not a planner of its own: its variants share its iteration
            label = f"every `{owner.__name__}`"
        declared = owner.__dict__["iteration"]
        unit = iteration_unit(declared)
        lines.append(f"| {label} | {_cell(declared) or 'not declared'} | {_cell(unit)} |")
    return "\n".join(lines) + "\n"


def _table(kind: str, spec: str) -> str:
    words = spec.split()
    if not words:
        raise KeyError(f"<!-- {kind}: --> names no planner")
    names = built_in_names() if words[0] == "*" else [n for n in words[0].split(",") if n]
    options = words[1:]
    if kind == "iterations":
        if options:
            raise KeyError(f"<!-- iterations:{spec} -->: no options, got {options}")
        return iteration_table(names)
    if options not in ([], ["changed"]):
        raise KeyError(f"<!-- parameters:{spec} -->: the one option is 'changed', got {options}")
    return parameter_table(names, changed=bool(options))


def render(text: str) -> tuple[str, list[str]]:
    """The text with every table current; and which tables were stale."""
    stale: list[str] = []

    def block(match: re.Match[str]) -> str:
        kind, spec, shown = match.group(1), match.group(2), match.group(3)
        table = _table(kind, spec)
        if shown != table:
            stale.append(f"the {kind} table of {spec.strip()}")
        return f"<!-- {kind}:{spec} -->\n{table}<!-- /{kind} -->"

    return _BLOCK.sub(block, text), stale


def update(root: Path = ROOT, *, write: bool) -> list[str]:
    """Render every doc file; write the changes when `write`. Returns 'FILE: stale ...' lines."""
    report = []
    for path in doc_files(root):
        text = path.read_text(encoding="utf-8")
        new, stale = render(text)
        report += [f"{path.relative_to(root).as_posix()}: {line}" for line in stale]
        if write and new != text:
            path.write_text(new, encoding="utf-8")
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m studies.parameter_tables")
    parser.add_argument(
        "--check", action="store_true", help="change nothing; exit 1 when a table is stale"
    )
    args = parser.parse_args(argv)
    stale = update(write=not args.check)
    for line in stale:
        print(line, file=sys.stderr)
    if args.check:
        return 1 if stale else 0
    print(f"{len(stale)} tables rewritten", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
