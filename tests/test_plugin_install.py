"""A third-party planner, installed as a real package, is found, listed and run.

The example plugin (tests/plugins/antbench_example_plugin) is pip-installed into a throwaway venv
that sees this environment's packages (antbench included) through a .pth file, so nothing is
downloaded. Then that venv's Python runs `antbench planners`, `antbench plan` and the plugin's own
conformance tests.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from antbench.maps.grid import GridMap
from antbench.maps.validation import invalid_reason

PLUGIN_SOURCE = Path(__file__).parent / "plugins" / "antbench_example_plugin"
PLUGIN_VERSION = "0.3.0"  # as in the plugin's pyproject.toml

# A 10x10 MovingAI map: a wall down column 5 with a gap in rows 7-8.
MAP_ROWS = ["....." + "@" + "...."] * 7 + ["." * 10] * 2 + ["....." + "@" + "...."]


def _run(args: list[str], cwd: Path, timeout: float = 30) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    done = subprocess.run(
        args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert done.returncode == 0, (
        f"{' '.join(map(str, args))} exited {done.returncode}\n"
        f"stdout:\n{done.stdout[-3000:]}\nstderr:\n{done.stderr[-3000:]}"
    )
    return done


def _wheel_build_problem() -> str | None:
    """Why this environment cannot build the plugin's wheel without build isolation, or None."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        found = version("setuptools")
    except PackageNotFoundError:
        return "setuptools is not installed"
    if tuple(int(part) for part in found.split(".")[:2]) >= (70, 1):
        return None  # bdist_wheel is built in from 70.1
    try:
        version("wheel")
    except PackageNotFoundError:
        return f"setuptools {found} cannot build wheels without the `wheel` package"
    return None


@pytest.fixture(scope="module")
def plugin_env(tmp_path_factory) -> tuple[Path, Path]:
    """(python of a fresh venv with the example plugin installed, a work directory)."""
    problem = _wheel_build_problem()
    assert problem is None, f"{problem}: pip install 'setuptools>=70.1' (the [test] extra has it)"
    root = tmp_path_factory.mktemp("plugin-env")
    venv = root / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], cwd=root)
    python = venv / "bin" / "python"
    purelib = _run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], cwd=root
    ).stdout.strip()
    # addsitedir (not a bare path) so that this environment's own .pth files, such as antbench's
    # editable-install finder, are processed too.
    outer = [p for p in site.getsitepackages() if Path(p).is_dir()]
    (Path(purelib) / "_outer_environment.pth").write_text(
        "".join(f"import site; site.addsitedir({p!r})\n" for p in outer)
    )
    source = root / "antbench_example_plugin"  # build from a copy: pip writes build files there
    shutil.copytree(PLUGIN_SOURCE, source, ignore=shutil.ignore_patterns("__pycache__", "build"))
    _run(
        [
            str(python),
            "-m",
            "pip",
            "install",
            "--no-deps",
            "--no-build-isolation",
            "--no-index",
            "--disable-pip-version-check",
            "--quiet",
            str(source),
        ],
        cwd=root,
        timeout=60,
    )
    work = root / "work"
    work.mkdir()
    return python, work


@pytest.mark.timeout(60)
def test_plugin_is_listed_with_its_distribution(plugin_env):
    python, work = plugin_env
    listing = ["planners", "--json"]  # from the metadata: nothing imported
    table = json.loads(_run([str(python), "-m", "antbench.benchmarks.cli", *listing], work).stdout)
    rows = {row["name"]: row for row in table}
    assert rows["example-bfs"]["capabilities"] is None
    checked = ["planners", "--strict", "--json"]  # imported, to check each
    table = json.loads(_run([str(python), "-m", "antbench.benchmarks.cli", *checked], work).stdout)
    rows = {row["name"]: row for row in table}
    assert rows["example-bfs"] == {
        "name": "example-bfs",
        "class": "antbench_example_plugin.bfs:BreadthFirst",
        "distribution": "antbench-example-plugin",
        "version": PLUGIN_VERSION,
        "capabilities": {
            "complete": True,
            "optimal": False,
            "continuous": False,
            "stochastic": False,
        },
        "error": None,
    }
    assert rows["astar"]["distribution"] == "antbench"  # the built-ins are still there
    text = _run([str(python), "-m", "antbench.benchmarks.cli", "planners"], work).stdout
    line = next(line for line in text.splitlines() if line.startswith("example-bfs "))
    assert f"antbench-example-plugin {PLUGIN_VERSION}" in line
    # its own declarations, read from the installed package
    args = ["planners", "example-bfs", "--json"]
    facts = json.loads(_run([str(python), "-m", "antbench.benchmarks.cli", *args], work).stdout)
    assert facts["distribution"] == "antbench-example-plugin"
    assert facts["iteration"] == "one node expansion"
    (declared,) = facts["parameters"]
    assert (declared["name"], declared["default"], declared["type"]) == (
        "prefer_diagonals",
        False,
        "bool",
    )
    assert declared["declared"] and declared["meaning"]


@pytest.mark.timeout(60)
def test_plugin_plans_a_valid_path(plugin_env):
    python, work = plugin_env
    map_file = work / "wall.map"
    map_file.write_text("type octile\nheight 10\nwidth 10\nmap\n" + "\n".join(MAP_ROWS) + "\n")
    args = ["plan", str(map_file), "--planner", "example-bfs", "--start", "1,1", "--goal", "1,8"]
    out = _run([str(python), "-m", "antbench.benchmarks.cli", *args, "--json"], work).stdout
    report = json.loads(out)
    assert report["planner"] == "example-bfs"
    assert report["status"] == "solved" and report["valid"] is True and report["success"] is True
    grid = GridMap(np.array([[ch == "@" for ch in row] for row in MAP_ROWS]))
    path = np.array(report["path"], dtype=float)
    assert invalid_reason(grid, path, (1, 1), (1, 8), grid_moves=True) is None
    length = report["metrics"]["length"]
    assert length == pytest.approx(float(np.sum(np.hypot(*np.diff(path, axis=0).T))))


@pytest.mark.timeout(60)
def test_plugin_passes_its_own_conformance_tests(plugin_env):
    python, work = plugin_env
    tests = plugin_env[1].parent / "antbench_example_plugin" / "tests"
    done = _run(
        [str(python), "-m", "pytest", "-q", "-p", "no:cacheprovider", str(tests)], work, timeout=55
    )
    assert " passed" in done.stdout and "failed" not in done.stdout
