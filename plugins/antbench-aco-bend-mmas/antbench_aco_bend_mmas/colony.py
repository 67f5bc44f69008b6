"""The improved grid colony of Winsleo/ant_colony_plan (`AntPlan/improved_ant.m`, 2022), written
from the script's behaviour (README.md lists every rule with its line and where it lives here).

Two of its rules need the colony engine's variant hook (`ColonyPlanner.colony_tables`): the
heuristic eta = Q2 / (d(j, goal) + Cost_bend) adds a bend cost to the distance (the engine's own
turning operator multiplies instead), and the deposit's second term Q3 / B counts the best path's
bend sum B with the same bend cost. Both read one table, `bend_table`. The rest are fields:
`pheromone_bounds="ratio"` (tau_max = 1 / ((1 - Rho) L_best), tau_min = tau_max / 100) and
`deposit_turn_q`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from antbench.planners import param
from antbench.planners.aco.configs import ColonyPlanner
from antbench.planners.aco.hooks import ColonyTables
from antbench.planners.api import Problem


def bend_table(offsets: tuple[tuple[int, int], ...], phi1: float, phi2: float) -> np.ndarray:
    """Cost_bend = phi1 * theta + phi2 * [theta > 1e-5] for every (incoming move, next move), row
    len(offsets) (the first move) 0. theta = |atan2(next) - atan2(incoming)| in the script's
    x-right, y-up frame (x = column, y = -row), not wrapped: it runs from 0 to 2 pi, as the
    script computes it (improved_ant.m 126-142)."""
    n = len(offsets)
    angle = [math.atan2(-dr, dc) for dr, dc in offsets]
    table = np.zeros((n + 1, n))
    for i in range(n):
        for j in range(n):
            theta = abs(angle[j] - angle[i])
            table[i, j] = phi1 * theta + phi2 * (theta > 1e-5)
    return table


@dataclass(frozen=True)
class BendMaxMinColony(ColonyPlanner):
    """Winsleo's improved colony: eta = 1 / (d(j, goal) + bend cost), the best path so far
    depositing Rho1 (Q1 / L + Q3 / B) on both directions of its moves, tau <- 0.7 tau + deposit
    clipped to [tau_max / 100, tau_max] with tau_max = 1 / (0.7 L_best); 20 ants x 50 iterations,
    alpha 1, beta 7; stuck ants die. One rule is fixed, not reproduced: a straight move into the
    goal (eta = Inf in the script, whose NaN probabilities then take the lowest-numbered
    candidate) is taken (the goal counts `goal_distance` away; README.md, "Adapted")."""

    name: ClassVar[str] = "aco-bend-mmas"

    ants: int = 20  # improved_ant.m 46 (M)
    iterations: int = 50  # 45 (K)
    beta: float = 7.0  # 57 (Alpha = 1, line 56, is the engine's default)
    rho: float = 0.3  # 58: Tau = (1 - Rho) Tau + Rho1 Delta_Tau (235)
    rho_form: str = "evaporation"
    # 59, 60, 62: Rho1 (Q1 / L + Q3 / B) = 0.3 * 1.2 / L + 0.3 * 1.2 / B
    q: float = 0.36
    deposit_turn_q: float = 0.36
    deposit: str = "global_best"  # minkl, mink, minl are never reset: the best so far (223-232)
    pheromone: str = "symmetric"  # 230-231: Delta_Tau(x, y) and Delta_Tau(y, x)
    pheromone_bounds: str = "ratio"  # 233-237
    tau_min_ratio: float = 100.0  # 234: Tau_min = Tau_max / 100
    goal_distance: float = 1e-6  # the goal's d(j, goal) = 0: taken (README.md, "Adapted")

    phi1: float = param(10 / math.pi, "bend cost per radian of the turn (Phi1)", minimum=0)
    phi2: float = param(2.0, "bend cost of any turn (Phi2)", minimum=0)

    def colony_tables(self, problem: Problem, iterations: int) -> ColonyTables:
        """d(j, goal) per (cell, move) with the goal `goal_distance` away, and the bend table as
        the heuristic's additive term and the path's turn cost (B)."""
        grid, goal = problem.map, problem.goal
        h, w = grid.shape
        rows, cols = np.indices((h, w))
        to_goal = np.hypot(rows - goal[0], cols - goal[1])
        to_goal[goal] = self.goal_distance
        padded = np.pad(to_goal, 1, constant_values=np.inf)
        offsets = grid.motion.offsets
        per_move = np.stack(
            [padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] for dr, dc in offsets], axis=-1
        )
        legal = np.moveaxis(grid.move_mask, 0, -1)
        bend = bend_table(offsets, self.phi1, self.phi2)
        return ColonyTables(
            distance=np.where(legal, per_move, 1.0).reshape(-1), turn_add=bend, turn_cost=bend
        )
