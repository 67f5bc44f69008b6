"""A greedy walker for trap tests: a trap facing the start must stop it, one facing away not."""

from __future__ import annotations

import math

from antbench.maps.grid import Cell, GridMap


def greedy_end(grid: GridMap, start: Cell, goal: Cell) -> Cell:
    """Where a walker stops that steps to the neighbour nearest the goal while that gets nearer."""
    cell = start
    while cell != goal:
        here = math.dist(cell, goal)
        best = min((math.dist(n, goal), n) for n, _ in grid.neighbours(cell))
        if best[0] >= here:
            return cell
        cell = best[1]
    return cell
