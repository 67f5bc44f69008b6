"""The classic MATLAB grid colony of xuedidi/path_planning (`yiqun2.m`, `G2D.m`, 2019), written
from the script's behaviour: every default below is one of its rules (README.md lists each with
its line). Nothing else is needed: the shared colony engine already is this colony once its
numbers are the script's. Its moves cut corners (`G2D.m`); that is the map's motion model, so a
suite that wants the script's behaviour runs its maps with `corner_cutting = true`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from antbench.planners.aco.configs import ColonyPlanner


@dataclass(frozen=True)
class MatlabColony(ColonyPlanner):
    """Ant System as the widely copied MATLAB grid script writes it: 50 ants x 100 iterations,
    alpha 1, beta 7, tau0 8, eta = 1 / d(j, goal) with the goal 0.01 away, every successful ant
    depositing 1 / L on both directions of its moves, tau <- 0.7 tau + deposits, stuck ants die."""

    name: ClassVar[str] = "aco-matlab"

    ants: int = 50  # yiqun2.m 26 (M)
    iterations: int = 100  # 25 (K)
    beta: float = 7.0  # 30 (alpha = 1, line 29, is the engine's default)
    rho: float = 0.3  # 31: Tau = (1 - Rho) Tau + Delta_Tau (142)
    rho_form: str = "evaporation"
    q: float = 1.0  # 32: every ant at the goal adds Q / L_k (128-141)
    tau0: float = 8.0  # 23-24: Tau = 8 .* ones(N)
    goal_distance: float = 0.01  # 55: Eta(E) = 100, i.e. the goal counts 0.01 away
    pheromone: str = "symmetric"  # 137-138: both Delta_Tau(i, j) and Delta_Tau(j, i)
