"""Generators: reproducible, connected where promised, the asked density, traps that are pockets."""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest
from greedy_walker import greedy_end
from scipy import ndimage

from antbench.maps.errors import MapError
from antbench.maps.generators import GENERATORS, generate, parameters
from antbench.maps.generators.traps import c_trap, u_trap
from antbench.maps.grid import MotionModel
from antbench.maps.loaded import FAMILIES
from antbench.maps.shortest import distances_from, optimal_cost

SIZES = {"random": (30, 40), "concave-traps": (40, 60), "nested-traps": (50, 70),
         "dead-end-maze": (31, 41), "rooms": (45, 56)}  # fmt: skip


def make(name: str, seed: int, **params):
    height, width = SIZES.get(name, (40, 60))
    return generate(name, height=height, width=width, seed=seed, **params)


def walls_crossed(blocked: np.ndarray, cell, step) -> int:
    """How many separate runs of blocked cells a ray from `cell` meets before leaving the map."""
    r, c = cell
    runs, inside = 0, False
    while 0 <= r < blocked.shape[0] and 0 <= c < blocked.shape[1]:
        runs += bool(blocked[r, c]) and not inside
        inside = bool(blocked[r, c])
        r, c = r + step[0], c + step[1]
    return runs


def assert_pocket(loaded, walls: int = 1):
    """A greedy walker from the start stops short of the goal, in a pocket facing the start.

    Walled ahead and on both sides when the goal lies along one axis; walled in both goal-ward
    axis directions (a corner) when it lies diagonally.

    Returns the greedy walker's end cell and the detour factor of the way out.
    """
    grid, start, goal = loaded.map, loaded.default_start, loaded.default_goal
    end = greedy_end(grid, start, goal)
    assert end != goal
    d = np.subtract(goal, start)
    sr, sc = (int(v) for v in np.sign(d))
    if min(abs(d)) < 0.5 * max(abs(d)):
        ahead = (sr, 0) if abs(d[0]) > abs(d[1]) else (0, sc)
        steps = [ahead, (ahead[1], ahead[0]), (-ahead[1], -ahead[0])]
    else:
        steps = [(sr, 0), (0, sc)]
    for step in steps:
        assert walls_crossed(grid.blocked, end, step) >= walls, f"open toward {step} from {end}"
    # a real dead end: getting out costs a real detour
    detour = distances_from(grid, end)[goal] / math.dist(end, goal)
    assert detour > 1.3
    return end, detour


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_same_seed_same_map_other_seed_other_map(name):
    first, again = make(name, 1), make(name, 1)
    assert np.array_equal(first.map.blocked, again.map.blocked)
    assert (first.default_start, first.default_goal) == (again.default_start, again.default_goal)
    others = {make(name, seed).map.key for seed in range(2, 6)}
    assert first.map.key not in others and len(others) == 4


@pytest.mark.parametrize("name", sorted(GENERATORS))
@pytest.mark.parametrize("seed", range(6))
def test_default_query_free_connected_and_scenario_zero(name, seed):
    loaded = make(name, seed)
    start, goal = loaded.default_start, loaded.default_goal
    assert loaded.map.is_free(start) and loaded.map.is_free(goal) and start != goal
    for motion in (MotionModel(4), MotionModel(8, False), MotionModel(8, True)):
        assert optimal_cost(loaded.map.with_motion(motion), start, goal) is not None
    assert loaded.family in FAMILIES
    assert loaded.source.startswith(f"generator:{name} ")
    (scenario,) = loaded.scenarios
    assert (scenario.start, scenario.goal) == (start, goal)
    assert scenario.optimal_cost == pytest.approx(optimal_cost(loaded.map, start, goal))


def test_families():
    expected = {"random": "random", "concave-traps": "trap", "nested-traps": "trap",
                "dead-end-maze": "maze", "rooms": "rooms", "u-trap": "trap", "comb-trap": "trap",
                "spiral-trap": "trap"}  # fmt: skip
    assert {name: make(name, 0).family for name in GENERATORS} == expected


# -- random ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("density", [0.0, 0.1, 0.25, 0.35])
def test_random_density_is_exact(density):
    for seed in range(5):
        loaded = generate("random", height=30, width=40, seed=seed, density=density)
        assert loaded.map.blocked.sum() == round(density * (30 * 40 - 2))


def test_random_reconnects_by_redrawing_and_says_when_it_cannot():
    # at 33% obstacles most 25x25 draws cut the corners apart; the generator keeps drawing
    unconnected = 0
    for seed in range(8):
        loose = generate("random", height=25, width=25, seed=seed, density=0.33,
                         ensure_connected=False)  # fmt: skip
        unconnected += optimal_cost(loose.map.with_motion(MotionModel(4)), (0, 0), (24, 24)) is None
        kept = generate("random", height=25, width=25, seed=seed, density=0.33)
        assert optimal_cost(kept.map.with_motion(MotionModel(4)), (0, 0), (24, 24)) is not None
    assert unconnected > 0
    with pytest.raises(MapError, match="lower the density"):
        generate("random", height=20, width=20, seed=0, density=0.9, max_draws=5)


def test_random_start_and_goal_parameters():
    loaded = generate("random", height=20, width=30, seed=2, start="5,3", goal=[19, 0])
    assert (loaded.default_start, loaded.default_goal) == ((5, 3), (19, 0))
    with pytest.raises(
        MapError, match=re.escape("start = (20, 0): must be a cell inside the 20x30 map")
    ):
        generate("random", height=20, width=30, seed=2, start=(20, 0))


# -- traps -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("side", ["north", "east", "south", "west"])
def test_u_trap_is_open_on_one_side_only(side):
    mask = u_trap(9, 1, 1, 1, side)
    edges = {"north": mask[0, 1:-1], "south": mask[-1, 1:-1], "west": mask[1:-1, 0],
             "east": mask[1:-1, -1]}  # fmt: skip
    assert not edges[side].any()
    assert all(edge.all() for name, edge in edges.items() if name != side)
    assert not mask[1:-1, 1:-1].any()


@pytest.mark.parametrize("shape", ["U", "C", "mixed"])
@pytest.mark.parametrize("seed", range(8))
def test_concave_traps_catch_a_greedy_walker(shape, seed):
    assert_pocket(make("concave-traps", seed, shape=shape, count=1 + seed % 3))


@pytest.mark.parametrize(("shape", "opening"), [("U", "east"), ("U", "north"), ("C", "east")])
def test_a_trap_opening_away_from_the_start_is_no_pocket_for_the_walker(shape, opening):
    with pytest.raises(AssertionError, match="open toward"):
        assert_pocket(make("concave-traps", 1, shape=shape, opening=opening))


@pytest.mark.parametrize("shape", ["U", "C"])
@pytest.mark.parametrize("seed", range(5))
def test_nested_traps_are_pockets_inside_pockets(shape, seed):
    common = {"shape": shape, "trap_size": 30, "gap": 2, "jitter": 0}
    for nesting in (1, 2, 3):
        loaded = make("nested-traps", seed, nesting=nesting, **common)
        end, _ = assert_pocket(loaded, walls=nesting)  # `nesting` walls ahead and either side
        assert walls_crossed(loaded.map.blocked, end, (0, 1)) == nesting
    deep = loaded
    # the straight line from start to goal crosses one back wall per nesting level
    row = deep.default_start[0]
    line = deep.map.blocked[row, deep.default_start[1] : deep.default_goal[1] + 1]
    walls = np.count_nonzero(np.diff(line.astype(np.int8)) == 1)
    assert walls == 3


def test_c_trap_walls_hold_under_corner_cutting():
    loaded = make("concave-traps", 3, shape="C", trap_size=25, jitter=0)
    cutting = loaded.with_motion(MotionModel(8, corner_cutting=True))
    end = greedy_end(cutting.map, cutting.default_start, cutting.default_goal)
    assert end != cutting.default_goal
    assert distances_from(cutting.map, end)[cutting.default_goal] > 1.3 * math.dist(
        end, cutting.default_goal
    )
    ring = c_trap(25, 1, 1, 1, mouth=10.0, toward=math.pi)
    a, b, c, d = ring[:-1, :-1], ring[:-1, 1:], ring[1:, :-1], ring[1:, 1:]
    touching_only_at_corners = (a & d & ~b & ~c) | (b & c & ~a & ~d)
    assert touching_only_at_corners.sum() <= 2  # at most at the two ends of the mouth


def test_trap_opening_sides_and_clutter():
    for side in ("north", "south"):
        loaded = make("concave-traps", 0, opening=side, trap_size=15, jitter=0)
        assert loaded.source.split("opening=")[1].startswith(side)
    plain = make("concave-traps", 0, trap_size=15, jitter=0)
    cluttered = make("concave-traps", 0, trap_size=15, jitter=0, clutter=0.1)
    extra = cluttered.map.blocked & ~plain.map.blocked
    assert 0.05 < extra.mean() < 0.12


@pytest.mark.parametrize(
    ("params", "phrase"),
    [
        ({"count": 9, "trap_size": 12}, "do not fit on the"),
        ({"trap_size": 7, "nesting": 3}, "leaves no room inside 3 nested walls"),
        ({"shape": "V"}, "shape = 'V': must be one of 'U', 'C', 'mixed'"),
        ({"opening": "up"}, "opening = 'up': must be one of 'start'"),
        ({"count": 0}, "count = 0: must be a whole number >= 1"),
        ({"trap_size": "big"}, "trap_size = 'big': must be a whole number >= 3"),
        ({"trap_size": 39}, "needs a map of at least 41x41"),
    ],
)
def test_trap_parameter_errors(params, phrase):
    with pytest.raises(MapError, match=phrase):
        make("concave-traps", 0, **params)


# -- maze and rooms --------------------------------------------------------------------------------
def free_edges_and_cells(blocked: np.ndarray) -> tuple[int, int]:
    free = ~blocked
    edges = np.count_nonzero(free[1:, :] & free[:-1, :]) + np.count_nonzero(
        free[:, 1:] & free[:, :-1]
    )
    return int(edges), int(free.sum())


@pytest.mark.parametrize("seed", range(4))
def test_dead_end_maze_is_a_perfect_maze(seed):
    loaded = make("dead-end-maze", seed)
    edges, cells = free_edges_and_cells(loaded.map.blocked)
    assert edges == cells - 1  # a tree: one way between any two cells
    assert ndimage.label(~loaded.map.blocked)[1] == 1
    free = ~loaded.map.blocked
    padded = np.pad(free, 1)
    degree = sum(
        np.roll(np.roll(padded, dr, 0), dc, 1) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
    )
    dead_ends = np.count_nonzero(free & (degree[1:-1, 1:-1] == 1))
    assert dead_ends > 0.04 * cells  # about one lattice cell in ten ends blind
    braided = make("dead-end-maze", seed, braid=1.0)
    assert free_edges_and_cells(braided.map.blocked)[0] > cells - 1


def test_dead_end_maze_corridor_width():
    loaded = generate("dead-end-maze", height=41, width=41, seed=0, corridor=3, wall=2)
    free = ~loaded.map.blocked
    assert free[2:5, 2:5].all()  # the first corridor cell is 3x3 behind a wall of 2
    assert not free[:2, :].any() and not free[:, :2].any()
    with pytest.raises(MapError, match="at least"):
        generate("dead-end-maze", height=6, width=6, seed=0, corridor=3)


@pytest.mark.parametrize("seed", range(4))
def test_rooms_are_all_reachable_through_doors(seed):
    loaded = make("rooms", seed, extra_doors=0.0)
    assert ndimage.label(~loaded.map.blocked)[1] == 1
    blocked = loaded.map.blocked
    wall_rows = [r for r in range(blocked.shape[0]) if blocked[r].mean() > 0.7]
    assert len(wall_rows) >= 2  # (45 + 1) // 11 = 4 rows of rooms, 3 walls with doors
    cluttered = make("rooms", seed, clutter=0.1)
    assert cluttered.map.blocked.sum() > blocked.sum()


# -- generate(): names and parameters --------------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "params", "phrase"),
    [
        ("randm", {}, "did you mean 'random'"),
        ("random", {"densty": 0.2}, "densty = 0.2: unknown parameter; did you mean 'density'"),
        ("random", {"density": 1.0}, r"density = 1.0: must be a number in \[0, 1\)"),
        ("random", {"density": "high"}, "density = 'high': must be a number"),
        ("random", {"ensure_connected": "yes"}, "ensure_connected = 'yes': must be true or false"),
        ("rooms", {"room_size": 2.5}, "room_size = 2.5: must be a whole number"),
    ],
)
def test_generate_names_unknown_generators_and_bad_parameters(name, params, phrase):
    with pytest.raises(MapError, match=phrase):
        generate(name, height=30, width=30, seed=0, **params)


def test_generate_requires_size_and_seed_and_lists_parameters():
    with pytest.raises(MapError, match="needs seed"):
        generate("random", height=10, width=10)
    with pytest.raises(MapError, match="height = 1: must be a whole number >= 2"):
        generate("random", height=1, width=10, seed=0)
    with pytest.raises(MapError, match="seed = -1: must be a whole number >= 0"):
        generate("random", height=10, width=10, seed=-1)
    assert parameters("random")["density"] == 0.3


def test_generators_and_presets_do_not_import_the_loader():
    """They make LoadedMaps (antbench.maps.loaded); the loader imports them, never the reverse."""
    script = (
        "import sys\n"
        "import antbench.maps.generators as g, antbench.maps.presets as p\n"
        "assert 'antbench.maps.loaded' in sys.modules\n"
        "print('after import:', 'antbench.maps.loading' in sys.modules)\n"
        "p.load('paper-style-20a'); p.load('maze-100')\n"
        "g.generate('rooms', height=30, width=30, seed=1)\n"
        "print('after use:', 'antbench.maps.loading' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["after", "import:", "False", "after", "use:", "False"]
