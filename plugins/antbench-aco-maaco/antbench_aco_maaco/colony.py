"""MAACO (modified adaptive ant colony optimisation) as the public code of
dvnam1605/MAACO-path-planing runs it (`MAACO.py`, 2025), written from its behaviour (README.md
lists every rule with its line and where it lives here).

Most of it goes through the colony engine's variant hook, `ColonyPlanner.colony_tables`, as
per-query tables: the adaptive heuristic's base g(j) d(S, j) + h(j) d(j, T) and its additive turn
term a c, the initial pheromone C0 d(S, T) / (d(S, j) + d(j, T)), the three orientation tiers, the
adaptive q0 per iteration, the code's move order and tau_min = tau_max / (2 max(rows, cols)). The
rest are fields: pheromone on cells, `pheromone_bounds="ratio"`, ties broken by fewer turns, and
the code's two absolute thresholds (1e-9), which make its choices what they are (README.md,
"The code and the formulas"). Set `uniform_below = 0` and `greedy_tolerance = 0` for the formulas.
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

# MAACO.py 97-98: the order in which the code meets the moves (it matters for its greedy ties).
CODE_MOVE_ORDER = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))


def q0_schedule(iterations: int, q0_initial: float, k0_fraction: float) -> np.ndarray:
    """The adaptive q0 of iterations k = 1..K (MAACO.py 212-226): falling linearly from q0_initial
    until k0 = k0_fraction K, then rising by half of what it lost; clamped to [0.01, 0.99]."""
    big_k = float(iterations)
    k0 = k0_fraction * big_k
    k = np.arange(1, iterations + 1, dtype=np.float64)
    if abs(big_k - k0) < 1e-6:
        falling = np.full_like(k, q0_initial)
    else:
        falling = (big_k - k) / big_k * q0_initial
    at_k0 = (big_k - k0) / big_k * q0_initial
    rising = at_k0 + (k - k0) / (big_k - k0 + 1e-9) * (q0_initial * (1 - (big_k - k0) / big_k) / 2)
    return np.clip(np.where(k < k0, falling, rising), 0.01, 0.99)


def _points_against(step: np.ndarray, toward: np.ndarray) -> np.ndarray:
    """Whether a move's row or column step points against the sign of `toward` (MAACO.py 146-159:
    a zero component of `toward` allows both)."""
    return ((toward > 0) & (step < 0)) | ((toward < 0) & (step > 0))


@dataclass(frozen=True)
class MaacoColony(ColonyPlanner):
    """MAACO as its public code runs it: pheromone on cells, an adaptive heuristic with a turn
    penalty, orientation tiers, an adaptive q0, every successful ant depositing Q / L on its cells,
    tau clipped to [tau_max / (2 max(rows, cols)), tau_max] with tau_max = 1 / (0.9 L_best), the
    best path shortest then fewest turns; 50 ants x 100 iterations, alpha 1, beta 7, rho 0.1,
    Q 2.5. The code's absolute thresholds (1e-9) are on by default (its behaviour)."""

    name: ClassVar[str] = "aco-maaco"

    ants: int = 50  # main.py 34-43 (maaco_params_fig7)
    iterations: int = 100
    beta: float = 7.0  # alpha = 1 is the engine's default
    rho: float = 0.1  # MAACO.py 305: pheromone *= (1 - rho)
    rho_form: str = "evaporation"
    q: float = 2.5  # 308: Q / L on every cell of the path
    pheromone: str = "cell"  # 234-239: tau of the target cell; 309-311: deposits on cells
    pheromone_bounds: str = "ratio"  # 312-332
    best_ties: str = "fewer_turns"  # 340-358
    uniform_below: float = 1e-9  # 253-254: uniform when the summed attractiveness is < 1e-9
    greedy_tolerance: float = 1e-9  # 243-249: within 1e-9 of the running maximum ties

    turn_coefficient: float = param(
        1.0, "a: the heuristic's turn penalty a c (c = 1 on a turn)", minimum=0
    )
    wh_max: float = param(0.9, "h(j) near the start: the weight of d(j, T)", minimum=0, maximum=1)
    wh_min: float = param(0.2, "h(j) at the target", minimum=0, maximum=1)
    k_adaptive: float = param(
        0.9, "k in h(j) = wh_max - (wh_max - wh_min) exp(-k d(j,T) / d(S,T))", minimum=0
    )
    q0_initial: float = param(
        0.5, "the adaptive q0's value at the first iteration", minimum=0, below=1
    )
    k0_fraction: float = param(
        0.7, "k0 / K: where q0 stops falling and starts rising", above=0, maximum=1
    )
    c0: float = param(0.1, "C0: the initial pheromone's scale", above=0)

    def colony_tables(self, problem: Problem, iterations: int) -> ColonyTables:
        grid, (sr, sc), (tr, tc) = problem.map, problem.start, problem.goal
        h, w = grid.shape
        offsets = grid.motion.offsets
        n = len(offsets)
        rows, cols = np.indices((h, w), dtype=np.float64)
        d_s = np.hypot(rows - sr, cols - sc)
        d_t = np.hypot(rows - tr, cols - tc)
        d_st = max(math.hypot(tr - sr, tc - sc), 1e-9)
        # MAACO.py 197-210: eta' = 1 / (g d(S, j) + h d(j, T) + a c), g = 1 - h, floored at 1e-9
        h_adaptive = self.wh_max - (self.wh_max - self.wh_min) * np.exp(
            -self.k_adaptive * d_t / d_st
        )
        base = np.maximum((1.0 - h_adaptive) * d_s + h_adaptive * d_t, 1e-9)
        # 58-84: C0 d(S, T) / (d(S, j) + d(j, T)) on every cell (start and target: C0)
        sums = d_s + d_t
        tau_cell = np.where(sums < 1e-9, 1.0, d_st / np.maximum(sums, 1e-9)) * self.c0
        tau_cell = np.maximum(tau_cell, 1e-9)
        # a move's target cell's values, per (cell, move)
        legal = np.moveaxis(grid.move_mask, 0, -1)

        def at_target(values: np.ndarray) -> np.ndarray:
            padded = np.pad(values, 1, constant_values=1.0)
            shifted = [padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] for dr, dc in offsets]
            return np.where(legal, np.stack(shifted, axis=-1), 1.0).reshape(-1)

        # 122-181: tier 1 = not against (T - S); 2 = not against (T - current); 3 = the rest
        step = np.array(offsets, dtype=np.int64)
        against_st = _points_against(step[:, 0], np.sign(tr - sr)) | _points_against(
            step[:, 1], np.sign(tc - sc)
        )
        against_ct = _points_against(step[None, None, :, 0], (tr - rows)[..., None]) | (
            _points_against(step[None, None, :, 1], (tc - cols)[..., None])
        )
        tier = np.where(~against_st[None, None, :], 1, np.where(~against_ct, 2, 3))
        # 184-195: c = 1 when the move differs from the previous one (0 on the first move)
        turn = self.turn_coefficient * (1.0 - np.eye(n + 1, n))
        turn[n, :] = 0.0
        order = [offsets.index(move) for move in CODE_MOVE_ORDER if move in offsets]
        return ColonyTables(
            distance=at_target(base),
            turn_add=turn,
            tau_init=at_target(tau_cell),
            tier=tier.astype(np.uint8).reshape(-1),
            q0=q0_schedule(self.iterations, self.q0_initial, self.k0_fraction)[:iterations],
            order=np.array(order, dtype=np.int64),
            tau_min_ratio=2.0 * max(h, w, 1),
        )
