"""GridMap and its motion model: moves, edges, costs, read-only-ness, identity."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from antbench.maps.errors import MapError
from antbench.maps.grid import SQRT2, GridMap, MotionModel
from antbench.maps.shortest import optimal_cost


def test_blocked_array_is_read_only_and_copied() -> None:
    source = np.zeros((3, 4), dtype=bool)
    grid = GridMap(source, name="m")
    source[0, 0] = True
    assert not grid.blocked[0, 0]
    with pytest.raises(ValueError):
        grid.blocked[0, 0] = True
    assert grid.shape == (3, 4) and grid.free_count == 12


def test_bad_motion_models_are_refused() -> None:
    with pytest.raises(MapError, match="connectivity"):
        MotionModel(connectivity=6)  # type: ignore[arg-type]
    with pytest.raises(MapError, match="2-D"):
        GridMap(np.zeros(5, dtype=bool))


def test_neighbours_follow_connectivity_and_corner_rule() -> None:
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[0, 1] = True
    no_cut = GridMap(blocked)
    cut = no_cut.with_motion(MotionModel(8, corner_cutting=True))
    four = no_cut.with_motion(MotionModel(4))
    assert {cell for cell, _ in no_cut.neighbours((0, 0))} == {(1, 0)}
    assert {cell for cell, _ in cut.neighbours((0, 0))} == {(1, 0), (1, 1)}
    assert dict(cut.neighbours((0, 0)))[(1, 1)] == pytest.approx(SQRT2)
    assert {cell for cell, _ in four.neighbours((1, 1))} == {(1, 0), (1, 2), (2, 1)}


@pytest.mark.parametrize("motion", [MotionModel(4), MotionModel(8), MotionModel(8, True)])
def test_vectorised_edges_equal_neighbour_enumeration(motion: MotionModel) -> None:
    rng = np.random.default_rng(0)
    grid = GridMap(rng.random((15, 13)) < 0.3, motion=motion)
    s, t, w = grid.edges()
    from_edges = {(int(a), int(b), float(c)) for a, b, c in zip(s, t, w, strict=True)}
    from_neighbours = set()
    for r in range(grid.height):
        for c in range(grid.width):
            if grid.is_free((r, c)):
                for (r2, c2), cost in grid.neighbours((r, c)):
                    from_neighbours.add((r * grid.width + c, r2 * grid.width + c2, cost))
    assert from_edges == from_neighbours


def test_path_cost_counts_steps_and_refuses_illegal_moves() -> None:
    grid = GridMap(np.zeros((4, 4), dtype=bool))
    assert grid.path_cost([(0, 0), (1, 1), (1, 2)]) == pytest.approx(SQRT2 + 1)
    with pytest.raises(MapError, match="not a legal move"):
        grid.path_cost([(0, 0), (2, 2)])


def test_literature_style_optimum_depends_on_corner_rule() -> None:
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[0, 1] = blocked[1, 0] = True
    assert optimal_cost(GridMap(blocked), (0, 0), (1, 1)) is None
    assert optimal_cost(
        GridMap(blocked, motion=MotionModel(8, True)), (0, 0), (1, 1)
    ) == pytest.approx(SQRT2)


def test_equal_content_means_equal_key_and_pickle_round_trip() -> None:
    a = GridMap(np.eye(5, dtype=bool), name="a")
    b = GridMap(np.eye(5, dtype=bool), name="b")
    assert a == b and hash(a) == hash(b)
    assert a != a.with_motion(MotionModel(4))
    c = pickle.loads(pickle.dumps(a))
    assert c == a and c.name == "a" and not c.blocked.flags.writeable


def test_the_cells_cannot_be_made_writable_again() -> None:
    """A holder of a GridMap (a planner) cannot switch its arrays back to writable (issue 10)."""
    source = np.zeros((3, 4), dtype=bool)
    grid = GridMap(source)
    source[0, 0] = True  # the map keeps its own copy
    assert not grid.blocked[0, 0]
    for array in (grid.blocked, grid.move_mask, grid.blocked.view(), grid.blocked[1:]):
        assert not array.flags.writeable
        with pytest.raises(ValueError, match="WRITEABLE"):
            array.setflags(write=True)
    restored = pickle.loads(pickle.dumps(grid))
    with pytest.raises(ValueError, match="WRITEABLE"):
        restored.blocked.setflags(write=True)
