"""Map and scenario files: round trips, every terrain letter, strict errors, the MovingAI data."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from antbench.maps.errors import MapError, MapFormatError
from antbench.maps.formats.image import read_image, write_image
from antbench.maps.formats.movingai import read_map, read_scen, write_map, write_scen
from antbench.maps.formats.textgrid import read_text_grid, write_text_grid
from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.loading import load
from antbench.maps.scenario import Scenario
from antbench.maps.shortest import distances_from


def random_grid(seed: int, shape=(7, 11), density=0.3) -> GridMap:
    return GridMap(np.random.default_rng(seed).random(shape) < density, name="g")


def write(tmp_path, name: str, text: str):
    path = tmp_path / name
    path.write_text(text)
    return path


HEADER = "type octile\nheight 2\nwidth 3\nmap\n"


def expect_error(path, reader, line, phrase):
    with pytest.raises(MapFormatError) as caught:
        reader(path)
    error = caught.value
    assert error.path == str(path)
    assert error.line == line
    assert phrase in str(error)
    where = f"{path}:{line}" if line is not None else str(path)
    assert str(error).startswith(where)


# -- MovingAI .map ---------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(5))
def test_map_round_trip(tmp_path, seed):
    grid = random_grid(seed, shape=(5 + seed, 9 - seed))
    path = write_map(tmp_path / "x.map", grid)
    back = read_map(path)
    assert np.array_equal(back.blocked, grid.blocked)
    assert back.name == "x"
    lines = path.read_text().splitlines()
    assert lines[:4] == ["type octile", f"height {grid.height}", f"width {grid.width}", "map"]
    assert set("".join(lines[4:])) <= {".", "@"}


def test_every_terrain_letter(tmp_path):
    path = write(tmp_path, "t.map", "type octile\nheight 2\nwidth 7\nmap\n.GS@OTW\nWTO@SG.\n")
    grid = read_map(path)
    assert grid.blocked.tolist() == [
        [False, False, False, True, True, True, True],
        [True, True, True, True, False, False, False],
    ]


def test_map_tolerates_crlf_trailing_spaces_and_final_blank_lines(tmp_path):
    path = tmp_path / "crlf.map"
    path.write_bytes(b"type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n.@.  \r\n@..\r\n\r\n\n")
    assert read_map(path).blocked.tolist() == [[False, True, False], [True, False, False]]


def test_map_width_before_height_is_read(tmp_path):
    path = write(tmp_path, "swap.map", "type octile\nwidth 3\nheight 2\nmap\n...\n.@.\n")
    assert read_map(path).shape == (2, 3)


@pytest.mark.parametrize(
    ("text", "line", "phrase"),
    [
        ("type tile\nheight 2\nwidth 3\nmap\n...\n...\n", 1, "expected 'type octile'"),
        ("type octile\nheigth 2\nwidth 3\nmap\n...\n...\n", 2, "expected 'height N'"),
        ("type octile\nheight two\nwidth 3\nmap\n...\n...\n", 2, "expected 'height N'"),
        ("type octile\nheight 2\nheight 3\nmap\n...\n...\n", 3, "expected 'width N'"),
        ("type octile\nheight 2\nwidth 0\nmap\n...\n...\n", 3, "N >= 1"),
        ("type octile\nheight 2\nwidth 3\nmaps\n...\n...\n", 4, "expected 'map'"),
        (HEADER + "...\n..\n", 6, "map row 1 has 2 cells, expected width 3"),
        (HEADER + "....\n...\n", 5, "map row 0 has 4 cells, expected width 3"),
        (HEADER + "...\n.x.\n", 6, "unknown terrain letter 'x' at column 2"),
        (HEADER + "...\n. .\n", 6, "unknown terrain letter ' ' at column 2"),
        (HEADER + "...\n", 6, "too few rows: expected 2 map rows, found 1"),
        (HEADER + "...\n...\n...\n", 7, "too many rows"),
        ("", 1, "expected 'type octile'"),
    ],
)
def test_bad_map_files_name_file_line_and_problem(tmp_path, text, line, phrase):
    expect_error(write(tmp_path, "bad.map", text), read_map, line, phrase)


def test_missing_map_file(tmp_path):
    expect_error(tmp_path / "absent.map", read_map, None, "no such file")


# -- MovingAI .scen --------------------------------------------------------------------------------
def test_scen_round_trip_keeps_index_bucket_cells_and_optimum(tmp_path):
    grid = GridMap(np.zeros((4, 6), dtype=bool))
    scenarios = [
        Scenario(0, 0, (0, 1), (3, 5), 6.24264069),
        Scenario(1, 2, (2, 2), (1, 0), 2.41421356),
    ]
    path = write_scen(tmp_path / "x.map.scen", scenarios, map_file="x.map", width=6, height=4)
    assert path.read_text().splitlines()[1].split("\t") == [
        "0", "x.map", "6", "4", "1", "0", "5", "3", "6.24264069",
    ]  # fmt: skip
    assert read_scen(path, grid=grid) == tuple(scenarios)


@pytest.mark.parametrize("version", ["version 1", "version 1.0", "version  1.0  "])
@pytest.mark.parametrize("sep", ["\t", " ", "   "])
def test_scen_versions_and_separators(tmp_path, version, sep):
    rows = [
        ["3", "m.map", "6", "4", "5", "0", "0", "3", "6.5"],
        ["1", "m.map", "6", "4"] + ["1"] * 4 + ["0"],
    ]
    text = version + "\n" + "\n".join(sep.join(r) for r in rows) + "\n\n"
    scenarios = read_scen(write(tmp_path, "m.scen", text))
    assert scenarios == (
        Scenario(0, 3, (0, 5), (3, 0), 6.5),
        Scenario(1, 1, (1, 1), (1, 1), 0.0),
    )


GOOD = "0\tm.map\t6\t4\t1\t0\t5\t3\t6.2"


@pytest.mark.parametrize(
    ("text", "line", "phrase"),
    [
        ("version 2\n" + GOOD + "\n", 1, "expected 'version 1' or 'version 1.0'"),
        (GOOD + "\n", 1, "expected 'version 1'"),
        ("version 1\n" + GOOD + "\n0\tm.map\t6\t4\t1\t0\t5\t3\n", 3, "expected 9 columns"),
        ("version 1\n" + GOOD.replace("\t1\t0", "\tone\t0") + "\n", 2, "column 5 (start x)"),
        ("version 1\n" + GOOD.replace("\t1\t0", "\t-1\t0") + "\n", 2, "integer >= 0"),
        ("version 1\n" + GOOD.replace("6.2", "abc") + "\n", 2, "column 9 (optimal length)"),
        ("version 1\n" + GOOD.replace("6.2", "-1") + "\n", 2, "column 9 (optimal length)"),
        ("version 1\n" + GOOD.replace("\t5\t3", "\t6\t3") + "\n", 2, "goal (x=6, y=3) is outside"),
        ("version 1\n\n" + GOOD + "\n" + GOOD.replace("0\tm", "x\tm") + "\n", 4, "(bucket)"),
    ],
)
def test_bad_scen_files_name_file_line_and_problem(tmp_path, text, line, phrase):
    expect_error(write(tmp_path, "bad.scen", text), read_scen, line, phrase)


@pytest.mark.parametrize("value", ["+2", "-0", "1_0", "٣", "²"])
@pytest.mark.parametrize("column", [1, 5, 6])
def test_one_number_rule_for_scen_columns_and_map_headers(tmp_path, column, value):
    """`+2`, `-0` and `2.8_28` were accepted in a .scen while `1_0` was refused (issue 25,
    case 14): whole numbers are ASCII digits, the optimal length digits with a decimal point and
    exponent; every other spelling is refused naming the line and column (and in a .map header,
    the line), on both the fast path and the line-by-line one."""
    fields = GOOD.split("\t")
    fields[column - 1] = value
    for extra in ("", GOOD.replace("6.2", "x") + "\n"):  # alone, or beside a line that is bad
        text = "version 1\n" + "\t".join(fields) + "\n" + extra
        expect_error(write(tmp_path, "bad.scen", text), read_scen, 2, f"column {column} (")
    header = HEADER.replace("height 2", f"height {value}")
    expect_error(write(tmp_path, "bad.map", header + "...\n...\n"), read_map, 2, "height N")


@pytest.mark.parametrize("value", ["2.8_28", "+1", "-0", "1e", "٣", "inf", "0x1p3"])
def test_one_number_rule_for_the_optimal_length(tmp_path, value):
    text = "version 1\n" + GOOD.replace("6.2", value) + "\n"
    expect_error(write(tmp_path, "bad.scen", text), read_scen, 2, "column 9 (optimal length)")
    for good in ("6", "6.", ".5", "6.25", "1e2", "1.5E-3"):
        text = "version 1\n" + GOOD.replace("6.2", good) + "\n"
        assert read_scen(write(tmp_path, "ok.scen", text))[0].optimal_cost == float(good)


def test_a_byte_order_mark_at_the_start_of_a_map_file_is_ignored(tmp_path):
    """A BOM gave `cell 1 is '\\ufeff#'` (issue 25, case 14); every text format ignores it."""
    bom = "\ufeff"
    grid = read_text_grid(write(tmp_path, "g.txt", bom + "# start: 0, 0\n0 1\n0 0\n"))
    assert grid.blocked.tolist() == [[False, True], [False, False]] and grid.start == (0, 0)
    compact = read_text_grid(write(tmp_path, "c.txt", bom + "01\n00\n"))
    assert compact.blocked.tolist() == [[False, True], [False, False]]
    movingai = read_map(write(tmp_path, "m.map", bom + HEADER + "..@\n...\n"))
    assert movingai.blocked.tolist() == [[False, False, True], [False, False, False]]
    scen = read_scen(write(tmp_path, "m.scen", bom + "version 1\n" + GOOD + "\n"))
    assert scen[0].optimal_cost == 6.2


def test_scen_checked_against_its_map(tmp_path):
    path = write(tmp_path, "m.scen", "version 1\n" + GOOD + "\n")
    wrong_size = GridMap(np.zeros((4, 7), dtype=bool), name="m")
    expect_error(path, lambda p: read_scen(p, grid=wrong_size), 2, "does not match map 'm'")
    blocked = np.zeros((4, 6), dtype=bool)
    blocked[3, 5] = True
    walled = GridMap(blocked, name="m")
    expect_error(path, lambda p: read_scen(p, grid=walled), 2, "goal (x=5, y=3) is a blocked cell")


def test_write_scen_refuses_unknown_optimum(tmp_path):
    with pytest.raises(MapFormatError, match="no optimal cost"):
        write_scen(tmp_path / "x.scen", [Scenario(0, 0, (0, 0), (1, 1), None)], map_file="x.map",
                   width=2, height=2)  # fmt: skip


# -- text grids ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "body",
    ["0 1 0\n1 0 0\n", "010\n100\n", "0,1,0\n1,0,0\n", "\n\n0\t1\t0\n1 0 0  \n\n", "[0 1 0]\n"],
)
def test_text_grid_spaced_compact_or_commas(tmp_path, body):
    path = write(tmp_path, "g.txt", body)
    if body.startswith("["):
        expect_error(path, read_text_grid, 1, "expected 0 (free) or 1 (blocked)")
        return
    assert read_text_grid(path).blocked.tolist() == [[False, True, False], [True, False, False]]


@pytest.mark.parametrize("spaced", [True, False])
def test_text_grid_round_trip_with_metadata(tmp_path, spaced):
    grid = random_grid(3)
    path = write_text_grid(
        tmp_path / "g.txt", grid, start=(0, 1), goal=(6, 10), description="a test", spaced=spaced
    )
    text = read_text_grid(path)
    assert np.array_equal(text.blocked, grid.blocked)
    assert (text.start, text.goal, text.description) == ((0, 1), (6, 10), "a test")


@pytest.mark.parametrize(
    ("text", "line", "phrase"),
    [
        ("0 0 0\n0 2 0\n", 2, "cell 2 is '2'"),
        ("0 0 0\n0 0\n", 2, "row has 2 cells, expected width 3"),
        ("000\n0000\n", 2, "row has 4 cells, expected width 3"),
        ("0 0\n\n0 0\n", 2, "blank line inside the grid"),
        ("# only a comment\n\n", None, "no grid rows found"),
        ("# start: zero\n0 0\n", 1, "expects a cell 'ROW, COL'"),
        ("# start: 0, 5\n# goal: 0, 0\n0 0\n", 1, "start (0, 5) is outside the 1x2 grid"),
    ],
)
def test_bad_text_grids_name_file_line_and_problem(tmp_path, text, line, phrase):
    expect_error(write(tmp_path, "bad.txt", text), read_text_grid, line, phrase)


# -- images ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".png", ".pgm"])
def test_image_round_trip(tmp_path, suffix):
    grid = random_grid(4, shape=(9, 13))
    path = write_image(tmp_path / f"m{suffix}", grid)
    assert np.array_equal(read_image(path).blocked, grid.blocked)
    assert Image.open(path).size == (13, 9)  # (width, height)


def test_image_threshold_and_alpha(tmp_path):
    grey = np.array([[0, 60, 120], [180, 240, 255]], dtype=np.uint8)
    path = tmp_path / "grey.png"
    Image.fromarray(grey).save(path)
    assert read_image(path).blocked.tolist() == [[True, True, True], [False, False, False]]
    assert read_image(path, threshold=0.3).blocked.tolist() == [
        [True, True, False], [False, False, False],
    ]  # fmt: skip
    rgba = np.zeros((1, 2, 4), dtype=np.uint8)
    rgba[0, 1, 3] = 255  # opaque black; the first pixel is transparent black
    Image.fromarray(rgba).save(tmp_path / "alpha.png")
    assert read_image(tmp_path / "alpha.png").blocked.tolist() == [[False, True]]
    with pytest.raises(MapError, match="threshold"):
        read_image(path, threshold=0)


def test_not_an_image(tmp_path):
    path = write(tmp_path, "fake.png", "not a png")
    expect_error(path, read_image, None, "not a readable PNG/PGM image")


# -- load(): files by extension --------------------------------------------------------------------
def test_load_map_with_scen_beside_in_both_namings(tmp_path):
    grid = random_grid(5, shape=(6, 8), density=0.0)
    scen = [Scenario(0, 0, (0, 0), (5, 7), 8.0)]
    for scen_name in ("a.map.scen", "a.scen"):
        folder = tmp_path / scen_name.replace(".", "_")
        folder.mkdir()
        write_map(folder / "a.map", grid)
        write_scen(folder / scen_name, scen, map_file="a.map", width=8, height=6)
        loaded = load(folder / "a.map")
        assert loaded.family == "movingai"
        assert loaded.scenarios == tuple(scen)
        assert loaded.scenario(0).goal == (5, 7)
        with pytest.raises(MapError, match=r"scenarios 0\.\.0"):
            loaded.scenario(1)
        assert loaded.source == str(folder / "a.map")
        assert (loaded.default_start, loaded.default_goal) == ((0, 0), (5, 7))  # scenario 0


def test_load_with_another_motion_drops_stored_optima(tmp_path):
    grid = random_grid(5, shape=(6, 8), density=0.0)
    write_map(tmp_path / "a.map", grid)
    write_scen(tmp_path / "a.map.scen", [Scenario(0, 0, (0, 0), (5, 7), 8.0)], map_file="a.map",
               width=8, height=6)  # fmt: skip
    cutting = load(tmp_path / "a.map", motion=MotionModel(8, corner_cutting=True))
    assert cutting.map.motion.corner_cutting
    assert cutting.scenarios[0].optimal_cost is None
    assert load(tmp_path / "a.map", motion=MotionModel()).scenarios[0].optimal_cost == 8.0


def test_load_text_and_image_files(tmp_path):
    grid = random_grid(6, density=0.0)
    path = write_text_grid(tmp_path / "t.grid", grid, start=(0, 0), goal=(6, 10))
    loaded = load(path)
    assert (loaded.default_start, loaded.default_goal, loaded.family) == ((0, 0), (6, 10), "file")
    assert loaded.map.name == "t"
    assert load(write_image(tmp_path / "i.png", grid)).map == grid
    blocked_start = write(tmp_path, "s.txt", "# start: 0, 0\n# goal: 0, 1\n1 0\n")
    with pytest.raises(MapFormatError, match="is a blocked cell"):
        load(blocked_start)


@pytest.mark.parametrize(
    ("name", "phrase"),
    [
        ("absent.map", "no such map file"),
        ("x.bmp", "unknown map file type '.bmp'; supported: .map"),
        ("x.map.scen", "is a scenario file"),
        ("paper20a", "did you mean 'paper-style-20a'"),
    ],
)
def test_load_errors_name_the_path_and_list_the_presets(tmp_path, monkeypatch, name, phrase):
    monkeypatch.chdir(tmp_path)
    if name != "absent.map" and "." in name:
        (tmp_path / name).write_text("x")
    with pytest.raises(MapError) as caught:
        load(name)
    assert phrase in str(caught.value)
    if name in ("absent.map", "paper20a"):
        assert "(presets: paper-style-20a" in str(caught.value)


# -- the data in ../shared -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "shape", "count"), [("arena2", (209, 281), 910), ("maze512-1-0", (512, 512), 12120)]
)
def test_shared_movingai_maps_load_with_their_scenarios(shared, name, shape, count):
    loaded = load(shared / "maps" / "movingai" / f"{name}.map")
    assert loaded.map.shape == shape
    assert len(loaded.scenarios) == count
    assert [s.index for s in loaded.scenarios[:3]] == [0, 1, 2]
    # x is the column: the stored optima agree with an exact search from the same start
    for scenario in loaded.scenarios[:: count // 4][:4]:
        dist = distances_from(loaded.map, scenario.start)
        assert abs(dist[scenario.goal] - scenario.optimal_cost) < 1e-6


def test_shared_literature_text_grid(shared):
    loaded = load(shared / "maps" / "literature" / "classic_matlab_20.txt")
    assert loaded.map.shape == (20, 20)
    from antbench.maps.shortest import optimal_cost

    assert optimal_cost(loaded.map, (0, 0), (19, 19)) == pytest.approx(37.8995, abs=1e-4)
    cutting = loaded.with_motion(MotionModel(8, corner_cutting=True)).map
    assert optimal_cost(cutting, (0, 0), (19, 19)) == pytest.approx(34.3848, abs=1e-4)


def test_sixteen_bit_images_are_not_clipped(tmp_path):
    levels = np.array([[0, 30000, 40000, 65535]], dtype=np.uint16)  # 46% and 61% grey
    Image.fromarray(levels).save(tmp_path / "deep.png")
    (tmp_path / "deep.pgm").write_bytes(b"P5\n4 1\n65535\n" + levels.astype(">u2").tobytes())
    for name in ("deep.png", "deep.pgm"):
        assert read_image(tmp_path / name).blocked.tolist() == [[True, True, False, False]]
