"""The colonies on maps none of issue 21's mechanisms were tuned on: the figures of docs/aco.md's
"Held-out checks" and the measurements behind the defaults (step-back readings, mark rules,
MAX-MIN, the heuristic, where the turn cost counts).

    python -m studies.aco_heldout                       # every group, 5 seeds (a few minutes)
    python -m studies.aco_heldout --group baselines     # one group
    python -m studies.aco_heldout --group mmas --maps paper-style-20a --seeds 5

Maps: fresh graded traps and random maps from generator seeds 301-305 (the issue-21 study used
101-102, the suites 1-2 and the presets theirs), one-cell comb teeth, bug traps with a one-cell
mouth, U traps, a spiral, random maps at densities 0.2-0.3; 8-connected without corner cutting;
start and goal the generators' defaults. Every planner at its defaults plus the row's settings,
25 ants x 200 iterations, no time limit; seeds 0 .. --seeds - 1. Success and length are the
harness's own judgement (`antbench.maps.metrics.measure`), gap against the exact grid optimum.
Pooled comparisons take the problem (map) as the unit (`antbench.report.stats.
pooled_over_problems`: per map the median of the seed-paired differences, success as the rate
difference; Wilcoxon signed-rank over the maps, hierarchical bootstrap 95% interval). Output:
Markdown on stdout.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import cache
from typing import Any

# name -> (family, generator, parameters): every generator seed is 301-305
MAPS: dict[str, tuple[str, str, dict[str, Any]]] = {
    "comb20-s301": ("comb", "comb-trap", {"height": 20, "width": 20, "seed": 301, "teeth": 8}),
    "comb30-s302": ("comb", "comb-trap", {"height": 30, "width": 30, "seed": 302, "teeth": 12}),
    "comb50x2-s303": (
        "comb",
        "comb-trap",
        {"height": 50, "width": 50, "seed": 303, "teeth": 23, "depth": 3, "count": 2},
    ),
    "bug30-m1-s301": (
        "bug",
        "u-trap",
        {"height": 30, "width": 30, "seed": 301, "depth": 10, "breadth": 12, "mouth": 1},
    ),
    "bug50-m1-s304": (
        "bug",
        "u-trap",
        {"height": 50, "width": 50, "seed": 304, "depth": 18, "breadth": 20, "mouth": 1},
    ),
    "u30-s303": ("u", "u-trap", {"height": 30, "width": 30, "seed": 303, "depth": 12}),
    "u50-s305": ("u", "u-trap", {"height": 50, "width": 50, "seed": 305, "depth": 20}),
    "spiral30-s304": (
        "spiral",
        "spiral-trap",
        {"height": 30, "width": 30, "seed": 304, "turns": 3},
    ),
    "rand30-d25-s305": (
        "random",
        "random",
        {"height": 30, "width": 30, "seed": 305, "density": 0.25},
    ),
    "rand50-d20-s301": (
        "random",
        "random",
        {"height": 50, "width": 50, "seed": 301, "density": 0.2},
    ),
    "rand50-d30-s302": (
        "random",
        "random",
        {"height": 50, "width": 50, "seed": 302, "density": 0.3},
    ),
}
# the paper-style preset the MAX-MIN done-when is stated on (not held out: the issue names it)
PRESETS = ("paper-style-20a",)

BACK = {"dead_end": "backtrack"}
# group -> rows (label, planner, settings) and the pooled comparisons (baseline, candidate)
GROUPS: dict[str, tuple[list[tuple[str, str, dict[str, Any]]], list[tuple[str, str]]]] = {
    "baselines": (
        [
            ("AS", "aco-classic", {}),
            ("AS stepping back", "aco-classic", BACK),
            ("ACS", "aco-acs", {}),
            ("ACS stepping back", "aco-acs", BACK),
            ("MMAS", "aco-mmas", {}),
            ("MMAS stepping back", "aco-mmas", BACK),
            ("modified", "aco-modified", {}),
        ],
        [
            ("AS", "AS stepping back"),
            ("ACS", "ACS stepping back"),
            ("MMAS", "MMAS stepping back"),
            ("AS stepping back", "modified"),
            ("ACS stepping back", "modified"),
        ],
    ),
    "readings": (
        [
            ("MOD unlimited, pocket marks (default)", "aco-modified", {}),
            ("MOD unlimited, no marks", "aco-modified", {"mark_dead_ends": False}),
            ("MOD unlimited, dead_end marks", "aco-modified", {"mark_rule": "dead_end"}),
            ("MOD literal (stuck marks)", "aco-modified", {"mark_rule": "stuck"}),
            ("MOD bounded 25, pocket marks", "aco-modified", {"max_backtrack": 25}),
            (
                "MOD bounded 25, no marks",
                "aco-modified",
                {"max_backtrack": 25, "mark_dead_ends": False},
            ),
            ("MOD dies", "aco-modified", {"dead_end": "die"}),
        ],
        [
            ("MOD unlimited, no marks", "MOD unlimited, pocket marks (default)"),
            ("MOD unlimited, no marks", "MOD literal (stuck marks)"),
            ("MOD unlimited, no marks", "MOD bounded 25, no marks"),
            ("MOD unlimited, dead_end marks", "MOD unlimited, pocket marks (default)"),
            ("MOD unlimited, no marks", "MOD dies"),
        ],
    ),
    "mmas": (
        [
            ("MMAS (default)", "aco-mmas", {}),
            (
                "MMAS before issue 21",
                "aco-mmas",
                {
                    "rho": 0.02,
                    "global_best_schedule": "fixed",
                    "global_best_every": 5,
                    "reinit_after": 50,
                    "reinit_branching": None,
                },
            ),
            ("MMAS smoothing 0.5", "aco-mmas", {"trail_smoothing": 0.5}),
            ("AS", "aco-classic", {}),
        ],
        [
            ("MMAS before issue 21", "MMAS (default)"),
            ("MMAS (default)", "MMAS smoothing 0.5"),
            ("AS", "MMAS (default)"),
        ],
    ),
    "choices": (
        [
            ("MOD (default: turn cost in best)", "aco-modified", {}),
            ("MOD turn cost in both", "aco-modified", {"turn_cost_in": "both"}),
            ("MOD heuristic step", "aco-modified", {"heuristic": "step"}),
            ("AS", "aco-classic", {}),
            ("AS heuristic step", "aco-classic", {"heuristic": "step"}),
            ("AS stepping back", "aco-classic", BACK),
            ("AS stepping back, heuristic step", "aco-classic", {**BACK, "heuristic": "step"}),
        ],
        [
            ("MOD turn cost in both", "MOD (default: turn cost in best)"),
            ("MOD (default: turn cost in best)", "MOD heuristic step"),
            ("AS", "AS heuristic step"),
            ("AS stepping back", "AS stepping back, heuristic step"),
        ],
    ),
}
METRICS = ("success", "gap", "turns", "marks", "branching_min", "iteration_of_best", "ant_steps")


@dataclass(frozen=True)
class Row:
    label: str
    map: str
    seed: int
    values: dict[str, float]


@cache
def problem(name: str):
    """(Problem, optimum) of a map of MAPS or a preset."""
    from antbench.maps.generators import generate
    from antbench.maps.presets import load
    from antbench.maps.shortest import optimal_cost
    from antbench.planners.api import Problem

    loaded = load(name) if name in PRESETS else generate(MAPS[name][1], **MAPS[name][2])
    start, goal = loaded.default_start, loaded.default_goal
    return Problem(loaded.map, start, goal, name=name), optimal_cost(loaded.map, start, goal)


def solve(job: tuple[str, str, dict[str, Any], str, int]) -> Row:
    from antbench.maps.metrics import measure
    from antbench.planners.api import Budget
    from antbench.planners.registry import make

    label, planner, settings, name, seed = job
    prob, optimum = problem(name)
    result = make(planner, **settings).solve(prob, Budget(), seed)
    nan = math.nan
    values = {"success": 0.0, "gap": nan, "turns": nan}
    if result.solved:
        m = measure(prob.map, result.path, prob.start, prob.goal, grid_moves=True,
                    optimal_cost=optimum)  # fmt: skip
        if m.valid:
            values = {"success": 1.0, "gap": 100.0 * m.gap, "turns": float(m.turns)}
    stats = result.stats
    values["marks"] = float(stats.get("marks_placed", nan))
    values["branching_min"] = float(stats.get("branching_min", nan))
    values["iteration_of_best"] = float(stats["iteration_of_best"]) if result.solved else nan
    values["ant_steps"] = float(stats.get("ant_steps", nan))
    return Row(label, name, seed, values)


def run(group: str, maps: Sequence[str], seeds: int, workers: int) -> list[Row]:
    rows, _ = GROUPS[group]
    jobs = [(label, planner, settings, name, seed) for label, planner, settings in rows
            for name in maps for seed in range(seeds)]  # fmt: skip
    with ProcessPoolExecutor(workers) as pool:
        return list(pool.map(solve, jobs, chunksize=4))


def _median(values: list[float]) -> float:
    kept = [v for v in values if not math.isnan(v)]
    return statistics.median(kept) if kept else math.nan


def _cell(rows: list[Row], metric: str) -> str:
    solved = sum(r.values["success"] for r in rows)
    if metric == "success":
        return f"{int(solved)}/{len(rows)}"
    value = _median([r.values[metric] for r in rows])
    if math.isnan(value):
        return "–"
    text = f"{value:.1f}" if metric in ("gap", "turns") else f"{value:.2f}"
    if metric in ("marks", "iteration_of_best", "ant_steps"):
        text = f"{value:,.0f}"
    return text + ("" if solved == len(rows) or metric not in ("gap", "turns") else
                   f" ({int(solved)}/{len(rows)})")  # fmt: skip


def table(found: list[Row], labels: list[str], maps: Sequence[str], metric: str) -> str:
    what = "success" if metric == "success" else f"median {metric}"
    lines = [f"{what} per map ({_seeds(found)} seeds; success in brackets when not all)",
             "", "| label | " + " | ".join(maps) + " |",
             "| --- |" + " --- |" * len(maps)]  # fmt: skip
    for label in labels:
        cells = [_cell([r for r in found if r.label == label and r.map == m], metric) for m in maps]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _seeds(found: list[Row]) -> int:
    return len({r.seed for r in found})


def pooled(found: list[Row], pairs: list[tuple[str, str]], maps: Sequence[str]) -> str:
    from antbench.report.stats import pooled_over_problems

    lines = ["pooled, candidate minus baseline, the map as the unit (median of per-map medians "
             "of seed-paired differences; success: mean rate difference, pp); 95% interval; "
             "Wilcoxon p; n maps", "",
             "| baseline | candidate | success pp | gap pp | turns | iteration of best |",
             "| --- | --- | --- | --- | --- | --- |"]  # fmt: skip
    for base, cand in pairs:
        cells = []
        for metric in ("success", "gap", "turns", "iteration_of_best"):
            b_sets, c_sets = [], []
            for m in maps:
                b = {r.seed: r.values[metric] for r in found if r.label == base and r.map == m}
                c = {r.seed: r.values[metric] for r in found if r.label == cand and r.map == m}
                seeds = sorted(b.keys() & c.keys())
                b_sets.append([b[s] for s in seeds])
                c_sets.append([c[s] for s in seeds])
            out = pooled_over_problems(b_sets, c_sets, rate=metric == "success")
            scale = 100.0 if metric == "success" else 1.0
            low, high = scale * out.ci_low, scale * out.ci_high
            cells.append(
                f"{scale * out.difference:+.1f} [{low:+.1f}, {high:+.1f}] "
                f"p={out.pvalue:.2g} n={out.n_problems}"
            )
        lines.append(f"| {base} | {cand} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m studies.aco_heldout", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--group", choices=sorted(GROUPS), action="append")
    parser.add_argument("--maps", nargs="*", help="map names (default: every held-out map)")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    maps = args.maps or list(MAPS)
    unknown = [m for m in maps if m not in MAPS and m not in PRESETS]
    if unknown:
        parser.error(f"unknown map {unknown[0]!r} (maps: {', '.join([*MAPS, *PRESETS])})")
    for group in args.group or sorted(GROUPS):
        rows, pairs = GROUPS[group]
        found = run(group, maps, args.seeds, args.workers)
        labels = [label for label, _, _ in rows]
        print(f"## {group}\n")
        for metric in METRICS:
            print(table(found, labels, maps, metric) + "\n")
        print(pooled(found, pairs, maps) + "\n")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
