"""The graded trap families: connected for every seed, geometry that follows the parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest
from greedy_walker import greedy_end
from scipy import ndimage

from antbench.maps.errors import MapError
from antbench.maps.generators import generate
from antbench.maps.generators.comb_trap import comb_mask
from antbench.maps.generators.spiral_trap import spiral_mask
from antbench.maps.generators.u_trap import u_mask
from antbench.maps.grid import MotionModel
from antbench.maps.shortest import distances_from, optimal_cost

FAMILIES = ("u-trap", "comb-trap", "spiral-trap")
GRADED = {"u-trap": "depth", "comb-trap": "teeth", "spiral-trap": "turns"}


def worst_detour(loaded) -> float:
    """The largest extra cost, over free cells, of the way to the goal beyond the straight line.

    The deepest dead end of the map: where an ant that walked in has the longest way back out.
    """
    grid, goal = loaded.map, loaded.default_goal
    cost = distances_from(grid, goal)
    rows, cols = np.nonzero(np.isfinite(cost))
    straight = np.hypot(rows - goal[0], cols - goal[1])
    return float((cost[rows, cols] - straight).max())


def inside(blocked, cell) -> bool:
    """`cell` lies strictly within the box around the blocked cells: the walker is in the trap."""
    rows, cols = np.nonzero(blocked)
    return bool(rows.min() < cell[0] < rows.max() and cols.min() < cell[1] < cols.max())


@pytest.mark.parametrize("name", FAMILIES)
@pytest.mark.parametrize("size", [20, 30, 50])
def test_connected_for_many_seeds_and_difficulties(name, size):
    key = GRADED[name]
    levels = (1, 2) if (name, size) == ("spiral-trap", 20) else (1, 2, 3)  # 3 turns need 21 columns
    for level in levels:
        for seed in range(15):
            loaded = generate(name, height=size, width=size, seed=seed, **{key: level})
            start, goal = loaded.default_start, loaded.default_goal
            for motion in (MotionModel(4), MotionModel(8, False), MotionModel(8, True)):
                assert optimal_cost(loaded.map.with_motion(motion), start, goal) is not None
            assert loaded.family == "trap"
            assert f"{key}={level}" in loaded.source


@pytest.mark.parametrize("name", FAMILIES)
def test_same_seed_same_map(name):
    first = generate(name, height=30, width=30, seed=4)
    again = generate(name, height=30, width=30, seed=4)
    assert np.array_equal(first.map.blocked, again.map.blocked)
    others = {generate(name, height=30, width=30, seed=s).map.key for s in range(5, 12)}
    assert len(others) > 1


@pytest.mark.parametrize("name", FAMILIES)
@pytest.mark.parametrize("seed", range(4))
def test_facing_the_start_catches_a_greedy_walker_facing_the_goal_does_not(name, seed):
    facing = generate(name, height=30, width=30, seed=seed, jitter=0)
    end = greedy_end(facing.map, facing.default_start, facing.default_goal)
    assert end != facing.default_goal and inside(facing.map.blocked, end)
    # the walker is inside: getting out costs a real detour
    assert distances_from(facing.map, end)[facing.default_goal] > 1.3 * math.dist(
        end, facing.default_goal
    )
    away = generate(name, height=30, width=30, seed=seed, orientation="goal", jitter=0)
    end = greedy_end(away.map, away.default_start, away.default_goal)
    assert end == away.default_goal or not inside(away.map.blocked, end)


@pytest.mark.parametrize("name", FAMILIES)
def test_the_difficulty_parameter_deepens_the_dead_end(name):
    key = GRADED[name]
    for seed in range(3):
        detours = [
            worst_detour(generate(name, height=30, width=30, seed=seed, **{key: v}))
            for v in (1, 2, 3)
        ]
        assert detours[0] < detours[1] < detours[2]


def test_u_trap_geometry_follows_depth_breadth_and_mouth():
    plain = u_mask(depth=5, breadth=4, mouth=4, wall=1)
    assert plain.shape == (6, 6)
    assert not plain[1:5, :5].any() and plain[:, 5].all()  # 5 free columns deep, open west
    bug = u_mask(depth=5, breadth=6, mouth=2, wall=1)
    assert bug.shape == (8, 7)
    assert list(np.flatnonzero(~bug[:, 0])) == [3, 4]  # lips leave a 2-row mouth in the middle
    loaded = generate("u-trap", height=30, width=30, seed=0, depth=5, breadth=4, count=2, wall=2)
    assert loaded.map.blocked.sum() == 2 * u_mask(5, 4, 4, 2).sum()


def test_comb_corridors_are_dead_ends_of_the_asked_width_and_depth():
    comb = comb_mask(teeth=3, depth=4, corridor=1, wall=1)
    assert comb.shape == (7, 5)
    for row in (1, 3, 5):
        assert not comb[row, :4].any() and comb[row, 4]  # open west, closed east
        assert comb[row - 1, :].all() and comb[row + 1, :].all()  # one cell wide
    wide = comb_mask(teeth=2, depth=3, corridor=2, wall=1)
    assert wide.shape == (7, 4) and not wide[1:3, :3].any()
    loaded = generate("comb-trap", height=30, width=30, seed=0, teeth=5, depth=6)
    blocked = loaded.map.blocked
    free = ~np.pad(blocked, 1, constant_values=True)
    exits = free[:-2, 1:-1].astype(int) + free[2:, 1:-1] + free[1:-1, :-2] + free[1:-1, 2:]
    tips = (~blocked) & (exits == 1)
    assert tips.sum() == 5  # the far end of each corridor has one open side


def test_spiral_corridor_lengthens_with_turns():
    inner = []
    for turns in (1, 2, 3, 4):
        mask, mouth = spiral_mask(turns, corridor=1, wall=1)
        padded = np.pad(~mask, 1, constant_values=True)
        _labels, count = ndimage.label(padded)
        assert count == 1  # one corridor, and it reaches the outside
        assert not mask[mouth, 0] and mask[0, :].all() and mask[-1, :].all() and mask[:, -1].all()
        inner.append(int((~mask).sum()))
        loaded = generate("spiral-trap", height=40, width=40, seed=0, turns=turns)
        assert greedy_end(loaded.map, loaded.default_start, loaded.default_goal) != (
            loaded.default_goal
        )
    assert inner == sorted(inner) and len(set(inner)) == 4
    two = spiral_mask(2, corridor=2, wall=1)[0]
    assert two.shape[0] > spiral_mask(2, corridor=1, wall=1)[0].shape[0]


@pytest.mark.parametrize(
    ("name", "params", "phrase"),
    [
        ("u-trap", {"depth": 0}, "depth = 0: must be a whole number >= 1"),
        (
            "u-trap",
            {"breadth": 4, "mouth": 6},
            "mouth = 6: must be at most the pocket's breadth (4)",
        ),
        ("u-trap", {"orientation": "up"}, "orientation = 'up'"),
        ("u-trap", {"breadth": 19}, "a 20-row map leaves no way around it"),
        ("u-trap", {"depth": 9, "count": 2}, "2 trap(s) 10 columns long do not fit"),
        ("comb-trap", {"corridor": 0}, "corridor = 0: must be a whole number >= 1"),
        ("comb-trap", {"teeth": 12}, "leaves no way around it"),
        ("spiral-trap", {"turns": 5}, "leaves no way around it"),
        ("spiral-trap", {"turns": "two"}, "turns = 'two'"),
    ],
)
def test_bad_parameters_are_one_line_errors(name, params, phrase):
    with pytest.raises(MapError) as caught:
        generate(name, height=20, width=20, seed=0, **params)
    assert phrase in str(caught.value) and "\n" not in str(caught.value)
