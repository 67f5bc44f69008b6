"""Start-up stays light: `antbench --help` and `antbench planners [NAME]` import no numerical
library, and each verb's `--help` imports only what building its parser needs (checked in a
subprocess, on `sys.modules`; how long start-up takes is the speed suite's business,
benchmarks/speed)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

HEAVY = ("numpy", "scipy", "numba", "ompl", "matplotlib", "networkx", "PIL")

PROBE = """
import contextlib, io, json, sys
from antbench.benchmarks.cli import main
out = io.StringIO()
with contextlib.redirect_stdout(out):
    try:
        status = main(sys.argv[1:])
    except SystemExit as stop:
        status = stop.code
heavy = sorted({name.split(".")[0] for name in sys.modules} & set(json.loads(HEAVY)))
print(json.dumps({"status": status, "heavy": heavy, "printed": len(out.getvalue())}))
"""


def imported_by(*argv: str) -> dict:
    probe = PROBE.replace("json.loads(HEAVY)", repr(list(HEAVY)))
    done = subprocess.run(
        [sys.executable, "-c", probe, *argv], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize(
    "argv",
    [
        ("--help",),
        (),
        ("planners",),
        ("planners", "--json"),
        ("planners", "aco-modified"),
        ("planners", "rrtstar", "--json"),
        ("plan", "--help"),
        ("maps", "--help"),
        ("report", "--help"),
        ("compare", "--help"),
        ("run", "--help"),
        ("export", "--help"),
        ("show", "--help"),
    ],
    ids=lambda argv: " ".join(argv) or "(no verb)",
)
def test_listing_and_help_import_no_numerical_library(argv):
    found = imported_by(*argv)
    assert found["printed"] > 0  # it did print its help or its table
    assert found["heavy"] == []


def test_planners_lists_every_builtin_without_importing_its_dependencies():
    found = imported_by("planners")
    assert found["status"] == 0 and found["heavy"] == []
    done = subprocess.run(
        [sys.executable, "-m", "antbench.benchmarks.cli", "planners", "--strict", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    rows = {row["name"]: row for row in json.loads(done.stdout)}
    for name in ("astar", "aco-classic", "aco-modified", "rrtstar"):
        assert rows[name]["capabilities"] is not None, rows[name]["error"]


def test_the_list_imports_no_planner_module_with_plugins_installed(tmp_path):
    """`antbench planners` imported every plugin's module (and a third-party plugin its numpy),
    so installing any plugin broke the start-up checks (issue 25, case 16): the list is read from
    the entry-point metadata, and only NAME (and --strict) import a planner."""
    package = tmp_path / "heavy_probe_plugin"
    package.mkdir()
    (package / "__init__.py").write_text(
        "import numpy  # heavy, and a mark that the module ran\n"
        "open(__file__ + '.imported', 'w').close()\n"
        "from antbench.planners.api import Planner\n"
    )
    info = tmp_path / "heavy_probe_plugin-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: heavy-probe-plugin\nVersion: 1.0\n"
    )
    (info / "entry_points.txt").write_text(
        "[antbench.planners]\nheavy-probe = heavy_probe_plugin:Nothing\n"
    )
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]),
    }
    probe = PROBE.replace("json.loads(HEAVY)", repr(list(HEAVY)))
    for argv in (["planners"], ["planners", "--json"], ["planners", "astar"]):
        done = subprocess.run(
            [sys.executable, "-c", probe, *argv],
            capture_output=True,
            text=True,
            timeout=120,
            env=env,
        )
        assert done.returncode == 0, done.stderr
        found = json.loads(done.stdout.strip().splitlines()[-1])
        assert found["heavy"] == [] and found["printed"] > 0, (argv, found)
        assert not (package / "__init__.py.imported").exists(), argv
    listed = subprocess.run(
        [sys.executable, "-m", "antbench.benchmarks.cli", "planners", "--json"],
        capture_output=True, text=True, timeout=120, env=env,
    )  # fmt: skip
    rows = {row["name"]: row for row in json.loads(listed.stdout)}
    assert rows["heavy-probe"] == {
        "name": "heavy-probe",
        "class": "heavy_probe_plugin:Nothing",
        "distribution": "heavy-probe-plugin",
        "version": "1.0",
        "capabilities": None,
        "error": None,
    }
    strict = subprocess.run(
        [sys.executable, "-m", "antbench.benchmarks.cli", "planners", "--strict"],
        capture_output=True, text=True, timeout=120, env=env,
    )  # fmt: skip
    assert strict.returncode == 1  # it is imported now, and has no class Nothing
    line = next(line for line in strict.stdout.splitlines() if line.startswith("heavy-probe "))
    assert "ERROR" in line and "Nothing" in line
    assert (package / "__init__.py.imported").exists()


def test_maps_list_needs_numpy_but_not_scipy_or_numba():
    found = imported_by("maps", "list")
    assert found["status"] == 0
    assert found["heavy"] == ["numpy"]


def test_a_usage_error_imports_nothing_heavy_either():
    found = imported_by("plan")  # MAP and --planner missing: argparse's one-line error
    assert found["status"] == 2 and found["heavy"] == []
