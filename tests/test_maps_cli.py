"""`antbench maps list|show|generate` as a user runs it: outputs, files written, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from antbench.benchmarks.cli import main
from antbench.benchmarks.cli.maps_cmd import MAP_OUTPUTS
from antbench.maps import presets
from antbench.maps.generators import GENERATORS, generate
from antbench.maps.loading import load
from antbench.maps.shortest import optimal_cost


def run_ok(capsys, *argv: str) -> str:
    code = main(list(argv))
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return captured.out


def run_error(capsys, *argv: str) -> str:
    code = main(list(argv))
    captured = capsys.readouterr()
    assert code == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("antbench: error: "), captured.err
    return lines[0]


def test_list_names_every_preset_and_generator(capsys):
    out = run_ok(capsys, "maps", "list")
    for name in presets.names():
        line = next(line for line in out.splitlines() if line.split()[:1] == [name])
        loaded = load(name)
        assert f"{loaded.map.height}x{loaded.map.width}" in line and loaded.family in line
    for name in GENERATORS:
        assert f"  {name}: " in out
    assert "paper-20a -> paper-style-20a" in out and "paper-20b -> paper-style-20b" in out


def test_show_draws_a_preset_and_a_scenario_of_a_file(capsys, tmp_path):
    out = run_ok(capsys, "maps", "show", "paper-style-20a", "-o", str(tmp_path / "a.png"))
    assert "start (0, 0), goal (19, 19)" in out
    with Image.open(tmp_path / "a.png") as image:
        assert image.format == "PNG" and min(image.size) > 200
    run_ok(capsys, "maps", "generate", "rooms", "--height", "30", "--width", "30", "--seed", "1",
           "-o", str(tmp_path / "r.map"))  # fmt: skip
    out = run_ok(capsys, "maps", "show", str(tmp_path / "r.map"), "--scenario", "0",
                 "-o", str(tmp_path / "r.svg"))  # fmt: skip
    assert "start (0, 0), goal (29, 29)" in out
    assert (tmp_path / "r.svg").read_text().lstrip().startswith("<?xml")


def test_generate_writes_a_map_and_its_scen_with_the_exact_optimum(capsys, tmp_path):
    out_path = tmp_path / "t.map"
    out = run_ok(capsys, "maps", "generate", "concave-traps", "--height", "40", "--width", "50",
                 "--seed", "4", "--set", "shape=C", "--set", "count=2",
                 "-o", str(out_path))  # fmt: skip
    assert "t.map.scen" in out
    made = generate("concave-traps", height=40, width=50, seed=4, shape="C", count=2)
    loaded = load(out_path)
    assert np.array_equal(loaded.map.blocked, made.map.blocked)
    (scenario,) = loaded.scenarios
    assert (scenario.start, scenario.goal) == (made.default_start, made.default_goal)
    exact = optimal_cost(loaded.map, scenario.start, scenario.goal)
    assert abs(scenario.optimal_cost - exact) < 1e-6
    assert f"{exact:.4f}" in out


@pytest.mark.parametrize("suffix", [".txt", ".png"])
def test_generate_to_text_or_image(capsys, tmp_path, suffix):
    path = tmp_path / f"m{suffix}"
    run_ok(capsys, "maps", "generate", "random", "--height", "12", "--width", "15", "--seed", "2",
           "--set", "density=0.2", "--set", "ensure_connected=false", "-o", str(path))  # fmt: skip
    made = generate("random", height=12, width=15, seed=2, density=0.2, ensure_connected=False)
    loaded = load(path)
    assert np.array_equal(loaded.map.blocked, made.map.blocked)
    if suffix == ".txt":
        assert (loaded.default_start, loaded.default_goal) == ((0, 0), (11, 14))


@pytest.mark.parametrize("suffix", MAP_OUTPUTS)
@pytest.mark.parametrize("generator", list(GENERATORS))
def test_every_generated_file_reads_back_with_its_default_query(
    capsys, tmp_path, generator, suffix
):
    """What `maps generate` writes, `plan` and `maps show` read back without extra flags."""
    path = tmp_path / f"gen{suffix}"
    size = ["--height", "40", "--width", "44", "--seed", "7"]
    run_ok(capsys, "maps", "generate", generator, *size, "-o", str(path))
    made = generate(generator, height=40, width=44, seed=7)
    query = (made.default_start, made.default_goal)
    loaded = load(path)
    assert np.array_equal(loaded.map.blocked, made.map.blocked)
    assert (loaded.default_start, loaded.default_goal) == query
    assert loaded.scenario(0).optimal_cost == pytest.approx(made.scenario(0).optimal_cost, abs=1e-7)

    planned = json.loads(run_ok(capsys, "plan", str(path), "--planner", "astar", "--json"))
    assert (tuple(planned["start"]), tuple(planned["goal"])) == query
    assert planned["success"] and planned["metrics"]["gap"] == pytest.approx(0.0, abs=1e-9)
    assert planned["optimal_length"] == pytest.approx(made.scenario(0).optimal_cost, abs=1e-7)

    shown = run_ok(capsys, "maps", "show", str(path), "-o", str(tmp_path / "shown.png"))
    assert f"start {query[0]}, goal {query[1]}" in shown


def unreachable_random(path) -> list[str]:
    """`maps generate` of a map whose goal is walled off from its start (seed checked below)."""
    return ["maps", "generate", "random", "--height", "12", "--width", "12", "--seed", "1",
            "--set", "density=0.6", "--set", "ensure_connected=false", "-o", str(path)]  # fmt: skip


def test_an_unreachable_default_query_is_kept_by_text_and_refused_elsewhere(capsys, tmp_path):
    made = generate("random", height=12, width=12, seed=1, density=0.6, ensure_connected=False)
    assert optimal_cost(made.map, made.default_start, made.default_goal) is None
    text = tmp_path / "u.txt"
    (tmp_path / "u.txt.scen").write_text("version 1\n")  # an older file's .scen goes
    run_ok(capsys, *unreachable_random(text))
    assert not (tmp_path / "u.txt.scen").exists()
    loaded = load(text)
    assert (loaded.default_start, loaded.default_goal) == (made.default_start, made.default_goal)
    planned = json.loads(run_ok(capsys, "plan", str(text), "--planner", "astar", "--json"))
    assert planned["status"] == "infeasible" and planned["optimal_length"] is None
    for suffix in (".map", ".png"):
        error = run_error(capsys, *unreachable_random(tmp_path / f"u{suffix}"))
        assert "unreachable" in error and ".txt" in error
        assert not (tmp_path / f"u{suffix}").exists()


GEN = ["maps", "generate", "random", "--height", "9", "--width", "9", "--seed", "0"]


@pytest.mark.parametrize(
    ("argv", "phrase"),
    [
        (["maps", "show", "paper-2Oa", "-o", "x.png"], "did you mean 'paper-style-20a'"),
        (["maps", "show", "missing.map", "-o", "x.png"], "no such map file: missing.map"),
        (["maps", "show", "paper-style-20a", "-o", "x.gif"], "must be .png, .svg or .pdf"),
        (["maps", "show", "paper-style-20a", "--scenario", "5", "-o", "x.png"], "scenarios 0..0"),
        ([*GEN[:2], "roms", *GEN[3:], "-o", "x.map"], "did you mean 'rooms'"),
        ([*GEN, "--set", "density", "-o", "x.map"], "--set expects KEY=VALUE"),
        (
            [*GEN, "--set", "density=2", "-o", "x.map"],
            "--set density = 2: must be a number in [0, 1)",
        ),
        ([*GEN[:3], "--height", "1", *GEN[5:], "-o", "x.map"], "--height = 1: must be a whole"),
        ([*GEN, "--set", "seed=3", "-o", "x.map"], "give seed as --seed"),
        ([*GEN, "-o", "x.bmp"], "cannot write maps as '.bmp'"),
        (
            [*GEN[:3], "--height", "1000000", "--width", "1000000", *GEN[7:], "-o", "x.map"],
            "is 1000000000000 cells, more than a generator makes (67108864",
        ),
    ],
)
def test_user_errors_are_one_line_with_exit_2(capsys, tmp_path, monkeypatch, argv, phrase):
    monkeypatch.chdir(tmp_path)
    assert phrase in run_error(capsys, *argv)
    assert not any(tmp_path.iterdir())  # nothing half-written


def test_console_entry_point_in_a_subprocess(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "antbench.benchmarks.cli", "maps", "list"],
                        capture_output=True, text=True, timeout=120)  # fmt: skip
    assert ok.returncode == 0 and "maze-256" in ok.stdout
    bad = subprocess.run([sys.executable, "-m", "antbench.benchmarks.cli", "maps", "show",
                          str(tmp_path / "nothing.txt"), "-o", str(tmp_path / "x.png")],
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert bad.returncode == 2
    assert "Traceback" not in bad.stderr and "no such map file" in bad.stderr


def test_an_image_over_pillows_bomb_limit_is_one_line(capsys, tmp_path, monkeypatch):
    """Above Pillow's decompression-bomb limit (warning) and twice it (error): one line, exit 2."""
    image = tmp_path / "big.png"
    Image.fromarray(np.full((60, 50), 255, dtype=np.uint8)).save(image)
    for limit in (2000, 1000):  # 3000 pixels: over the limit, then over twice the limit
        monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", limit)
        line = run_error(capsys, "maps", "show", str(image), "-o", str(tmp_path / "x.png"))
        assert "big.png" in line and "too large to read safely" in line and str(limit) in line
    assert not (tmp_path / "x.png").exists()
