"""The colonies' budget rule for maps of every size (`budget_rule="scaled"`; docs/aco.md, "Scale").

The paper's budget, 25 ants x 200 iterations with no cap on a walk, was set on 20x20 maps. On a
512x512 map a route has 25 times the decisions, a walk that steps back can run to twice the free
cells (400,000 steps), and a fixed 200 iterations is no longer the same question. The rule scales
what grows with the route and caps what grows with the area:

- ants: `ants` at every size (the paper's m; more ants per iteration cost as much as more
  iterations);
- iterations: `iterations` x max(1, n / REFERENCE_MOVES), n the start-goal distance in moves
  (`route_moves`: a route needs at least n decisions); the 20x20 presets keep their 200;
- a walk's step cap: STEPS_PER_MOVE x n moves plus steps back (unless `max_steps` is set), so
  that one wandering walk costs at most a few iterations' worth of a direct one;
- the time budget a comparison gives every planner (`time_budget`), the equal-budget default of
  the `scale` suite.

Every figure is a function of the query alone, so a scaled run is reproducible from its seed.
"""

from __future__ import annotations

REFERENCE_MOVES = 20  # a 20x20 map corner to corner: 19 moves, the paper's 200 iterations
STEPS_PER_MOVE = 64  # a walk's cap: 64 n (1,216 on the 20x20 presets: above any walk there)
SECONDS_PER_FREE_CELL = 25e-6  # the time budget: 25 us per free cell (5 s on 512x512 at 0.2)
MIN_SECONDS = 1.0  # and never less than the default suite's 1 s


def route_moves(start: tuple[int, int], goal: tuple[int, int], connectivity: int) -> int:
    """The fewest moves from start to goal on an open grid: Chebyshev (8-connected) or Manhattan
    (4-connected) distance; at least 1."""
    rows, cols = abs(goal[0] - start[0]), abs(goal[1] - start[1])
    moves = max(rows, cols) if connectivity == 8 else rows + cols
    return max(1, moves)


def iterations(base: int, moves: int) -> int:
    """The scaled iteration count: base x max(1, moves / REFERENCE_MOVES), rounded."""
    return max(base, round(base * moves / REFERENCE_MOVES))


def max_steps(moves: int) -> int:
    """The scaled cap on one walk (moves plus steps back)."""
    return STEPS_PER_MOVE * moves


def time_budget(free_cells: int) -> float:
    """Seconds per trial that a comparison at this map size gives every planner (whole seconds,
    at least MIN_SECONDS)."""
    return max(MIN_SECONDS, float(round(SECONDS_PER_FREE_CELL * free_cells)))
