"""Shipped presets: all load, default queries free and connected, stored data reproducible."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest
from scipy import ndimage
from test_generators import assert_pocket

from antbench.maps import presets
from antbench.maps.errors import MapError
from antbench.maps.formats.textgrid import read_text_grid
from antbench.maps.generators import generate
from antbench.maps.grid import MotionModel
from antbench.maps.loaded import FAMILIES
from antbench.maps.loading import load
from antbench.maps.shortest import optimal_cost

REQUIRED = ["paper-style-20a", "paper-style-20b", "trap-20", "random-50", "trap-50", "random-100",
            "maze-100", "rooms-100", "random-256", "maze-256"]  # fmt: skip


def test_required_presets_exist_in_size_order():
    names = presets.names()
    assert set(REQUIRED) <= set(names)
    sizes = [int(re.search(r"-(\d+)", name).group(1)) for name in names]
    assert sizes == sorted(sizes)


@pytest.mark.parametrize("name", presets.names())
def test_preset_loads_with_a_free_connected_default_query(name):
    loaded = load(name)
    size = int(re.search(r"-(\d+)", name).group(1))
    assert loaded.map.shape == (size, size)
    assert loaded.map.name == name
    assert loaded.family in FAMILIES and name.startswith(loaded.family[:4])
    assert loaded.source == f"preset:{name}"
    start, goal = loaded.default_start, loaded.default_goal
    assert loaded.map.is_free(start) and loaded.map.is_free(goal)
    for motion in (MotionModel(4), MotionModel(8, False), MotionModel(8, True)):
        assert optimal_cost(loaded.map.with_motion(motion), start, goal) is not None
    scenario = loaded.scenario(0)
    assert (scenario.start, scenario.goal) == (start, goal)
    assert abs(scenario.optimal_cost - optimal_cost(loaded.map, start, goal)) < 1e-6
    assert presets.describe(name)


@pytest.mark.parametrize("name", ["paper-style-20a", "paper-style-20b"])
def test_paper_style_maps_are_rectangular_blocks_corner_to_corner(name):
    loaded = load(name)
    assert (loaded.default_start, loaded.default_goal) == ((0, 0), (19, 19))
    blocked = loaded.map.blocked
    assert 0.2 < blocked.mean() < 0.4
    labels, count = ndimage.label(blocked)
    rectangles = sum(bool(blocked[box].all()) for box in ndimage.find_objects(labels))
    assert count >= 8 and rectangles >= 0.75 * count
    # the straight diagonal is blocked: the planner must go round
    assert blocked[np.arange(20), np.arange(20)].any()


def test_trap_presets_are_pockets_facing_the_start():
    end, _ = assert_pocket(load("trap-20"))
    inner_pocket = (slice(6, 11), slice(5, 10))  # the inner L's corner of the hand-drawn map
    assert inner_pocket[0].start <= end[0] < inner_pocket[0].stop
    assert inner_pocket[1].start <= end[1] < inner_pocket[1].stop
    assert_pocket(load("trap-50"))
    assert_pocket(load("trap-100"), walls=3)


def test_presets_are_not_the_literature_map(shared):
    literature = read_text_grid(shared / "maps" / "literature" / "classic_matlab_20.txt").blocked
    for name in presets.names():
        blocked = load(name).map.blocked
        assert blocked.shape != literature.shape or (blocked != literature).sum() > 40


@pytest.mark.parametrize(
    "name", [n for n in presets.names() if presets.PRESETS[n].generator is not None]
)
def test_generated_presets_are_what_their_recipe_generates(name):
    preset = presets.PRESETS[name]
    made = generate(preset.generator, **preset.params)
    stored = load(name)
    assert np.array_equal(made.map.blocked, stored.map.blocked)
    assert (made.default_start, made.default_goal) == (stored.default_start, stored.default_goal)
    assert stored.family == made.family


def test_rebuild_writes_the_shipped_files(tmp_path):
    shipped = presets._data("")
    for text in shipped.glob("*.txt"):
        shutil.copy(text, tmp_path / text.name)
    written = presets.rebuild(tmp_path)
    assert len(written) == len(presets.names()) + sum(
        p.generator is not None for p in presets.PRESETS.values()
    )
    for path in written:
        assert path.read_bytes() == (shipped / path.name).read_bytes(), path.name


def test_unknown_preset_suggests_a_name():
    with pytest.raises(MapError, match="did you mean 'maze-100'"):
        presets.load("maze100")
    with pytest.raises(MapError, match=r"\(presets: paper-style-20a"):
        presets.describe("nothing-like-it")


@pytest.mark.parametrize(
    ("old", "new"), [("paper-20a", "paper-style-20a"), ("paper-20b", "paper-style-20b")]
)
def test_old_paper_names_still_load_as_the_paper_style_presets(old, new):
    from antbench.maps import loading, presets

    assert old not in presets.names() and new in presets.names()
    for loaded in (presets.load(old), loading.load(old)):
        assert loaded.map.name == new and loaded.source == f"preset:{new}"
        assert np.array_equal(loaded.map.blocked, presets.load(new).map.blocked)
        assert loaded.scenarios == presets.load(new).scenarios
