"""The pheromone update of eqs. 2-3, by hand: residue and evaporation forms, scale folding.

The kernel keeps tau as stored * scale; these tests read the true values and compare them with
the equations worked out on paper.
"""

from __future__ import annotations

import numpy as np
import pytest

from antbench.maps.grid import GridMap, MotionModel
from antbench.planners.aco import ClassicACO, ModifiedACO, kernel
from antbench.planners.aco.engine import pheromone_after
from antbench.planners.api import Budget, Problem


def _update(tau: np.ndarray, scale: float, deposits: dict[int, float], keep: float, floor: float):
    delta = np.zeros_like(tau)
    touched = np.zeros(tau.size, dtype=np.int32)
    count = 0
    for edge, amount in deposits.items():
        if delta[edge] == 0.0:
            touched[count] = edge
            count += 1
        delta[edge] += amount
    scale, renormalised = kernel.pheromone_update(tau, scale, delta, touched, count, keep, floor)
    assert not delta.any(), "the deposit buffer must be left empty for the next iteration"
    return scale, renormalised


@pytest.mark.parametrize("floor", [1e-100, 0.5], ids=["scale-folded", "renormalised-every-time"])
def test_residue_form_by_hand(floor):
    # tau0 = 1 on three edges; residue rho = 0.2 keeps 20%; deposits Q/L = 800/40 and 800/80.
    tau = np.ones(3)
    scale, _ = _update(tau, 1.0, {0: 20.0, 2: 10.0}, keep=0.2, floor=floor)
    np.testing.assert_allclose(tau * scale, [0.2 + 20.0, 0.2, 0.2 + 10.0])
    scale, _ = _update(tau, scale, {1: 5.0}, keep=0.2, floor=floor)
    np.testing.assert_allclose(tau * scale, [0.2 * 20.2, 0.2 * 0.2 + 5.0, 0.2 * 10.2])


def test_evaporation_form_by_hand():
    # the usual reading: rho = 0.2 evaporates 20%, keeps 80%
    tau = np.ones(3)
    scale, _ = _update(tau, 1.0, {0: 20.0}, keep=0.8, floor=1e-100)
    np.testing.assert_allclose(tau * scale, [20.8, 0.8, 0.8])
    scale, _ = _update(tau, scale, {0: 20.0, 1: 1.0}, keep=0.8, floor=1e-100)
    np.testing.assert_allclose(tau * scale, [0.8 * 20.8 + 20.0, 0.64 + 1.0, 0.64])


def test_many_updates_renormalise_rarely_and_keep_true_values():
    tau = np.ones(4)
    expected = np.ones(4)
    scale = 1.0
    renormalisations = 0
    for step in range(300):
        deposits = {step % 4: 3.0}
        scale, renormalised = _update(tau, scale, deposits, keep=0.2, floor=1e-100)
        renormalisations += renormalised
        expected *= 0.2
        expected[step % 4] += 3.0
        np.testing.assert_allclose(tau * scale, expected, rtol=1e-9)
    # 0.2 ** 143 < 1e-100: a full pass about every 143 updates, not every one
    assert renormalisations == 2


def _corridor(connectivity: int) -> Problem:
    grid = GridMap(np.zeros((1, 5), dtype=bool), name="corridor", motion=MotionModel(connectivity))
    return Problem(grid, (0, 0), (0, 4))


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize(
    ("form", "after_one", "after_two"),
    [
        # one ant walks the only path, L = 4, deposit Q/L = 200 on each east move
        ("residue", (200.2, 0.2), (0.2 * 200.2 + 200.0, 0.04)),
        ("evaporation", (200.8, 0.8), (0.8 * 200.8 + 200.0, 0.64)),
    ],
)
def test_colony_pheromone_follows_eqs_2_and_3(connectivity, form, after_one, after_two):
    problem = _corridor(connectivity)
    east = problem.map.motion.offsets.index((0, 1))
    west = problem.map.motion.offsets.index((0, -1))
    planner = ClassicACO(ants=1, rho=0.2, rho_form=form, q=800.0, tau0=1.0)
    for iterations, (walked, other) in ((1, after_one), (2, after_two)):
        tau = pheromone_after(planner.settings, problem, Budget(iterations=iterations), seed=3)
        np.testing.assert_allclose(tau[0, :4, east], walked)
        np.testing.assert_allclose(tau[0, 1:, west], other)


def test_deposit_uses_the_turn_aware_cost_when_turn_weight_is_set():
    # an L-shaped corridor forces one 90-degree turn: cost = 4 + w * (1 - 0.7)
    blocked = np.ones((3, 3), dtype=bool)
    blocked[0, :] = False
    blocked[:, 2] = False
    grid = GridMap(blocked, name="ell", motion=MotionModel(4))
    problem = Problem(grid, (0, 0), (2, 2))
    planner = ModifiedACO(ants=1, staged=False, turn_weight=2.0, turn_cost_in="both")
    result = planner.solve(problem, Budget(iterations=1), seed=0)
    cost = 4.0 + 2.0 * 0.3
    assert result.trace.best_cost[-1] == pytest.approx(cost)
    assert result.trace.extra["best_length"][-1] == pytest.approx(4.0)
    tau = pheromone_after(planner.settings, problem, Budget(iterations=1), seed=0)
    east = grid.motion.offsets.index((0, 1))
    assert tau[0, 0, east] == pytest.approx(0.2 + 800.0 / cost)
