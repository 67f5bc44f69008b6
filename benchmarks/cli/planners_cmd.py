"""`antbench planners [NAME]`: the installed planners, where each comes from and what it promises.

The list comes from entry-point metadata alone: name, class, distribution and version; nothing is
imported to make it (a plugin's module runs code when imported, and may be heavy). A name two
packages claim is shown with its error on its row. `--strict` imports every planner to check it
(its capabilities then shown, or its import error on its row) and exits 1 when any fails.

With NAME, one planner in full, from its own declarations: its parameters (name, type, default,
allowed values, meaning: `antbench.planners.parameters`), capabilities, what one iteration is and
the metrics it reports (`Planner.metrics`). A plain dataclass field of a plugin is listed with its
annotation and default. An unknown NAME is one line with the nearest names.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from typing import Any

from antbench.benchmarks.cli.options import describe_exit_status
from antbench.planners import registry
from antbench.planners.errors import PlannerError
from antbench.planners.parameters import parameters, shown_default
from antbench.results.labels import iteration_unit

EXIT_STATUS = {
    0: "the list (rows with an error included, unless --strict), or the planner NAME, is printed",
    1: "--strict, and a planner failed to import or a name is claimed by two packages",
    2: "bad input: an unknown NAME, or NAME fails to import (one line on stderr)",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "name",
        nargs="?",
        metavar="NAME",
        help="show this planner's parameters, capabilities, iteration and metrics",
    )
    parser.add_argument(
        "--json", action="store_true", help="print JSON (a list; one object with NAME)"
    )
    parser.add_argument(
        "--strict",
        action="store_true",
        help="import every planner to check it (and show its capabilities); exit with status 1 "
        "when one fails to import or a name is claimed twice",
    )
    describe_exit_status(parser, EXIT_STATUS)


def rows(imported: bool = False) -> list[dict[str, Any]]:
    """One row per declaration: name, class, distribution, version, capabilities, error. Without
    `imported` from the metadata alone (capabilities None; only a contested name is an error);
    with it, each planner is imported to read its capabilities or its import error."""
    declared = registry.discover()
    claims: dict[str, list[registry.PlannerInfo]] = {}
    for found in declared:
        claims.setdefault(found.name, []).append(found)
    out = []
    for found in declared:
        row: dict[str, Any] = {
            "name": found.name,
            "class": found.target,
            "distribution": found.distribution,
            "version": found.version,
            "capabilities": None,
            "error": None,
        }
        if imported:
            try:
                cls = registry.load_info(found)
                row["capabilities"] = dataclasses.asdict(cls.capabilities)
            except PlannerError as error:
                row["error"] = str(error)
        others = [c for c in claims[found.name] if c is not found]
        if others:
            who = ", ".join(c.origin for c in others)
            row["error"] = f"name {found.name!r} is also registered by {who}; uninstall one"
        out.append(row)
    return out


def describe_capabilities(capabilities: dict[str, bool]) -> str:
    words = [name for name in ("complete", "optimal") if capabilities.get(name)]
    words.append("continuous" if capabilities.get("continuous") else "grid")
    words.append("stochastic" if capabilities.get("stochastic") else "deterministic")
    return ", ".join(words)


def format_table(table: list[dict[str, Any]]) -> str:
    """NAME, CLASS, FROM, and CAPABILITIES (or the row's error) when any row has them."""
    shown = any(row["capabilities"] is not None or row["error"] for row in table)
    header = ("NAME", "CLASS", "FROM", "CAPABILITIES")[: 4 if shown else 3]
    lines = [
        (
            row["name"],
            row["class"],
            f"{row['distribution']} {row['version']}" if row["distribution"] else "-",
            f"ERROR: {row['error']}"
            if row["error"]
            else describe_capabilities(row["capabilities"])
            if row["capabilities"] is not None
            else "-",
        )[: len(header)]
        for row in table
    ]
    widths = [max(len(cells[i]) for cells in [header, *lines]) for i in range(len(header) - 1)]
    return "\n".join(
        "  ".join(cell.ljust(width) for cell, width in zip(cells[:-1], widths, strict=True))
        + "  "
        + cells[-1]
        for cells in [header, *lines]
    )


def _description(cls: type) -> str:
    """The first paragraph of the class's own docstring, as one line ("" without one: a
    dataclass without a docstring gets its signature as `__doc__`)."""
    doc = cls.__dict__.get("__doc__") or ""
    if not doc.strip() or doc.startswith(f"{cls.__name__}("):
        return ""
    first = doc.strip().split("\n\n")[0]
    return " ".join(line.strip() for line in first.splitlines())


def planner_facts(name: str) -> dict[str, Any]:
    """Everything `antbench planners NAME` shows, as plain values (what `--json` prints)."""
    found = registry.info(name)
    cls = registry.load_info(found)
    return {
        "name": found.name,
        "class": found.target,
        "distribution": found.distribution,
        "version": found.version,
        "description": _description(cls),
        "family": cls.family,
        "capabilities": dataclasses.asdict(cls.capabilities),
        "iteration": cls.iteration,
        "iteration_unit": iteration_unit(cls.iteration),
        "parameters": [spec.describe() for spec in parameters(cls)],
        "metrics": [dataclasses.asdict(metric) for metric in cls.metrics],
    }


def _columns(header: tuple[str, ...], lines: list[tuple[str, ...]], indent: str = "  ") -> str:
    """Left-aligned columns, the last one left ragged."""
    widths = [max(len(cells[i]) for cells in [header, *lines]) for i in range(len(header) - 1)]
    return "\n".join(
        indent
        + "  ".join(cell.ljust(width) for cell, width in zip(cells, widths, strict=False))
        + "  "
        + cells[-1]
        for cells in [header, *lines]
    )


def format_planner(facts: dict[str, Any]) -> str:
    """The text of `antbench planners NAME`."""
    origin = (
        f"{facts['distribution']} {facts['version']}" if facts["distribution"] else "no package"
    )
    out = [f"{facts['name']}  {facts['class']}  ({origin})"]
    if facts["description"]:
        out.append(facts["description"])
    out.append("")
    out.append(f"capabilities:   {describe_capabilities(facts['capabilities'])}")
    if facts["family"]:
        out.append(f"family:         {facts['family']}")
    out.append(f"one iteration:  {facts['iteration'] or 'not declared'}")
    out.append(f"counted in:     {facts['iteration_unit']}")
    out.append("")
    params = facts["parameters"]
    if params:
        out.append("parameters:")
        header = ("NAME", "TYPE", "DEFAULT", "ALLOWED", "MEANING")
        lines = [
            (p["name"], p["type"], _default_text(p), p["allowed"], p["meaning"]) for p in params
        ]
        out.append(_columns(header, lines))
    else:
        out.append("parameters: none")
    out.append("")
    metrics = facts["metrics"]
    if metrics:
        out.append("metrics:")
        header = ("NAME", "UNIT", "BETTER", "ROLE", "LABEL")
        lines = [(m["name"], m["unit"], m["better"], m["role"], m["label"]) for m in metrics]
        out.append(_columns(header, lines))
    else:
        out.append("metrics: none declared")
    return "\n".join(out)


def run(args: argparse.Namespace) -> int:
    from antbench.benchmarks.cli.output import planner_output_to_stderr

    if args.name is not None:
        with planner_output_to_stderr():  # a plugin may print when it is imported
            facts = planner_facts(args.name)
        print(json.dumps(facts, indent=2, default=repr) if args.json else format_planner(facts))
        return 0
    with planner_output_to_stderr():  # a plugin may print when it is imported (--strict)
        table = rows(imported=args.strict)
    if args.json:
        print(json.dumps(table, indent=2))
    elif table:
        print(format_table(table))
        if not args.strict:
            print(
                "(from the packages' metadata, nothing imported: `antbench planners NAME` shows "
                "one in full, --strict imports each to check it)"
            )
    else:
        print("no planners installed (none declares the 'antbench.planners' entry-point group)")
    failed = any(row["error"] for row in table)
    return 1 if args.strict and failed else 0


def _default_text(row: dict[str, Any]) -> str:
    return "required" if row["required"] else shown_default(row["default"])
