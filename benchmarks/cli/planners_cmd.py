"""`antbench planners`: the installed planners, where each comes from and what it promises.

Names come from entry-point metadata; each planner is then imported to read its capabilities.
A planner that fails to import (or a name two packages claim) is shown with its error on its row;
the exit status stays 0 unless `--strict`.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from typing import Any

from antbench.benchmarks.cli.options import describe_exit_status
from antbench.planners import registry
from antbench.planners.errors import PlannerError

EXIT_STATUS = {
    0: "the list is printed (rows with an error included, unless --strict)",
    1: "--strict, and a planner failed to import or a name is claimed by two packages",
    2: "bad input (one line on stderr)",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print a JSON list instead of a table")
    parser.add_argument(
        "--strict",
        action="store_true",
        help="exit with status 1 when a planner fails to import or a name is claimed twice",
    )
    describe_exit_status(parser, EXIT_STATUS)


def rows() -> list[dict[str, Any]]:
    """One row per declaration: name, class, distribution, version, capabilities, error."""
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
    header = ("NAME", "CLASS", "FROM", "CAPABILITIES")
    lines = [
        (
            row["name"],
            row["class"],
            f"{row['distribution']} {row['version']}" if row["distribution"] else "-",
            f"ERROR: {row['error']}"
            if row["error"]
            else describe_capabilities(row["capabilities"]),
        )
        for row in table
    ]
    widths = [max(len(cells[i]) for cells in [header, *lines]) for i in range(3)]
    return "\n".join(
        "  ".join(cell.ljust(width) for cell, width in zip(cells[:3], widths, strict=True))
        + "  "
        + cells[3]
        for cells in [header, *lines]
    )


def run(args: argparse.Namespace) -> int:
    from antbench.benchmarks.cli.output import planner_output_to_stderr

    with planner_output_to_stderr():  # a plugin may print when it is imported
        table = rows()
    if args.json:
        print(json.dumps(table, indent=2))
    elif table:
        print(format_table(table))
    else:
        print("no planners installed (none declares the 'antbench.planners' entry-point group)")
    failed = any(row["error"] for row in table)
    return 1 if args.strict and failed else 0
