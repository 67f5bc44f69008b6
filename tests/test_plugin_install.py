"""A third-party planner, installed as a real package, is found, listed and run.

The example plugin (tests/plugins/antbench_example_plugin) is pip-installed into a throwaway venv
that sees this environment's packages (antbench included) through a .pth file, so nothing is
downloaded. Then that venv's Python runs `antbench planners`, `antbench plan` and the plugin's own
conformance tests.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import site
import sqlite3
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


PLUGIN_SUITE = """
name = "plugin-metrics"
seeds = 2

[[maps]]
grid = ["........", ".######.", "........", "........"]
name = "bar"
family = "inline"
start = [0, 0]
goal = [3, 7]

[[maps]]
grid = ["......", "..##..", "..##..", "......"]
name = "block"
family = "inline"
start = [0, 0]
goal = [3, 5]

[[planners]]
planner = "astar"

[[planners]]
planner = "example-bfs"

[[planners]]
planner = "example-bfs"
label = "bfs-diagonal"
params = { prefer_diagonals = true }

[[planners]]
planner = "aco-classic"
params = { ants = 5, iterations = 5 }
"""


def _cli(python: Path | str, work: Path, *args: str, timeout: float = 60) -> str:
    return _run([str(python), "-m", "antbench.benchmarks.cli", *args], work, timeout).stdout


def _table_header(text: str, title: str) -> str:
    """The header row of the Markdown table under `### title`."""
    lines = text.split(f"### {title}\n", 1)[1].splitlines()
    return next(line for line in lines if line.startswith("|"))


@pytest.mark.timeout(240)
def test_a_metric_the_plugin_declares_reaches_the_store_the_report_and_the_export(plugin_env):
    """example-bfs declares `frontier_peak` (a summarised, paired work counter) and
    `cells_seen_again` (a mechanism diagnostic) on its class, and nothing else: antbench stores
    them, its report's tables and its CSV export show them, `compare` tests them, and a reader
    without the plugin installed shows them too (the store holds their declarations)."""
    python, work = plugin_env
    suite = work / "plugin-metrics.toml"
    suite.write_text(PLUGIN_SUITE)
    db = work / "plugin.db"
    _cli(python, work, "run", str(suite), "-o", str(db), "--workers", "1", timeout=180)

    with sqlite3.connect(db) as conn:
        declared = {n: json.loads(d) for n, d in conn.execute("SELECT * FROM metrics")}
        wide = conn.execute(
            "SELECT planner_label, frontier_peak, cells_seen_again, stats_json FROM trials_wide"
        ).fetchall()
        family = dict(conn.execute("SELECT planner_label, family FROM run_labels"))
    assert declared["frontier_peak"]["source"] == "planner"
    assert declared["frontier_peak"]["role"] == "work" and declared["frontier_peak"]["summarised"]
    assert declared["cells_seen_again"]["role"] == "diagnostic"
    assert family["example-bfs"] == family["astar"] == "graph search"
    for label, peak, again, stats in wide:
        if label in ("example-bfs", "bfs-diagonal"):  # the planner's own numbers, as reported
            reported = json.loads(stats)
            assert (peak, again) == (reported["frontier_peak"], reported["cells_seen_again"])
            assert peak >= 1
        else:
            assert peak is None and again is None

    exported = work / "plugin.csv"
    _cli(python, work, "export", str(db), "-o", str(exported))
    with open(exported, newline="") as handle:
        rows = list(csv.DictReader(handle))
    bfs = [r for r in rows if r["planner_label"] == "example-bfs"]
    assert len(bfs) == 2 and all(int(float(r["frontier_peak"])) >= 1 for r in bfs)
    assert all(r["cells_seen_again"] != "" for r in bfs)
    assert all(r["frontier_peak"] == "" for r in rows if r["planner_label"] == "astar")

    compared = _cli(
        python, work, "compare", str(db), "--baseline", "example-bfs", "--candidate",
        "bfs-diagonal", "--metric", "frontier_peak",
    )  # fmt: skip
    assert "frontier_peak: the most cells waiting" in compared

    without = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    for who, runner in (("with the plugin", python), ("without it", sys.executable)):
        out = work / f"report-{who.split()[0]}"
        done = subprocess.run(
            [str(runner), "-m", "antbench.benchmarks.cli", "report", str(db), "-o", str(out)],
            cwd=work, env=without, capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr[-3000:]
        text = (out / "report.md").read_text()
        page = (out / "index.html").read_text()
        assert "Peak frontier, cells" in _table_header(text, "Per map family and planner"), who
        assert "Peak frontier, cells" in _table_header(text, "Per map and planner"), who
        assert "Cells seen again" in _table_header(text, "Mechanisms: graph search"), who
        assert "Ants died" in _table_header(text, "Mechanisms: ant colony"), who
        assert "Peak frontier, cells" in page and "Cells seen again" in page, who
        with open(out / "tables" / "by_family.csv", newline="") as handle:
            family_rows = {r["planner_label"]: r for r in csv.DictReader(handle)}
        assert float(family_rows["example-bfs"]["frontier_peak_median"]) >= 1, who
        assert family_rows["astar"]["frontier_peak_median"] == "", who
        with open(out / "tables" / "mechanisms-graph-search.csv", newline="") as handle:
            mechanism_rows = list(csv.DictReader(handle))
        assert {r["planner_label"] for r in mechanism_rows} == {"example-bfs", "bfs-diagonal"}
