"""Suites that name maps relative to a map root (`--map-root`, `ANTBENCH_MAP_ROOT`): looked up in
the suite's folder, then in each root in turn; a missing map is one line naming the suite file, the
entry and every folder looked in; the containment rules hold in every root (issue 25, cases 7-8)."""

from __future__ import annotations

import os
import sys
import tomllib
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import trusted, use_plugins, write_suite

from antbench.benchmarks.errors import HarnessError, SuiteError
from antbench.benchmarks.map_sources import MAP_ROOT_ENV
from antbench.benchmarks.suite import ReadOptions, load_suite, packaged_suites

use_plugins()
GOOD = '\n[[planners]]\nplanner = "misbehaving:Good"\nlabel = "good"\n'
QUERY = "start = [0, 0]\ngoal = [0, 1]\n"


def _options(*roots: Path) -> ReadOptions:
    return ReadOptions(allow_module_targets=trusted().allow_module_targets, map_roots=roots)


def _map(folder: Path, name: str, cells: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(cells)
    return path


def _suite(folder: Path, entry: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    return write_suite(folder, f"seeds = 1\n[[maps]]\n{entry}\n{QUERY}" + GOOD)


@pytest.fixture(autouse=True)
def _no_roots_from_the_environment(monkeypatch):
    monkeypatch.delenv(MAP_ROOT_ENV, raising=False)


def test_a_relative_name_is_found_in_the_first_root_that_has_it(tmp_path, monkeypatch):
    first, second = tmp_path / "first", tmp_path / "second"
    _map(first, "m.txt", "0 0\n0 0\n")
    _map(second, "m.txt", "0 0 0\n0 1 0\n")
    _map(second, "only-here.txt", "0 0 0 0\n")
    suite = _suite(tmp_path / "suite", 'file = "m.txt"')
    assert load_suite(suite, _options(first, second)).maps[0].grid.shape == (2, 2)
    assert load_suite(suite, _options(second, first)).maps[0].grid.shape == (2, 3)
    # the environment's roots come after --map-root's, separated by os.pathsep
    monkeypatch.setenv(MAP_ROOT_ENV, f"{second}{os.pathsep}{first}")
    assert load_suite(suite, _options()).maps[0].grid.shape == (2, 3)
    assert load_suite(suite, _options(first)).maps[0].grid.shape == (2, 2)
    other = _suite(tmp_path / "other", 'file = "only-here.txt"')
    assert load_suite(other, _options()).maps[0].grid.shape == (1, 4)
    # the suite's own folder comes first
    _map(tmp_path / "suite", "m.txt", "0 0\n0 0\n0 0\n")
    assert load_suite(suite, _options(first, second)).maps[0].grid.shape == (3, 2)


def test_an_absolute_name_still_works_inside_a_root(tmp_path):
    root = tmp_path / "root"
    path = _map(root / "deep", "m.txt", "0 0\n0 0\n")
    suite = _suite(tmp_path / "suite", f'file = "{path}"')
    assert load_suite(suite, _options(root)).maps[0].grid.shape == (2, 2)
    with pytest.raises(SuiteError, match="outside the suite's folder"):
        load_suite(suite, _options())


def test_a_map_found_nowhere_names_the_suite_the_entry_and_every_folder(tmp_path, monkeypatch):
    first, second, env = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    for folder in (first, second, env):
        folder.mkdir()
    monkeypatch.setenv(MAP_ROOT_ENV, str(env))
    suite = _suite(tmp_path / "suite", 'file = "absent.txt"')
    with pytest.raises(SuiteError) as refused:
        load_suite(suite, _options(first, second))
    message = str(refused.value)
    assert "\n" not in message and message.startswith(f"{suite}: maps[0].file = 'absent.txt'")
    assert f"no such file: {suite.parent / 'absent.txt'} nor in a map root" in message
    assert f"({first}, {second}, {env})" in message
    assert "--map-root DIR" in message and MAP_ROOT_ENV in message


def test_a_root_from_the_environment_that_is_no_folder_is_one_line(tmp_path, monkeypatch):
    monkeypatch.setenv(MAP_ROOT_ENV, str(tmp_path / "nowhere"))
    suite = _suite(tmp_path / "suite", 'file = "m.txt"')
    with pytest.raises(HarnessError) as refused:
        load_suite(suite, _options())
    assert str(refused.value) == f"{MAP_ROOT_ENV}={tmp_path / 'nowhere'}: " + (
        f"{tmp_path / 'nowhere'}: no such folder"
    )


def test_a_symlink_in_a_root_that_leads_out_is_refused(tmp_path):
    root, secret = tmp_path / "root", _map(tmp_path / "private", "secret.txt", "0 0\n0 0\n")
    root.mkdir()
    (root / "m.txt").symlink_to(secret)
    (root / "m.txt.scen").symlink_to(secret)  # the scenario beside a map is checked too
    suite = _suite(tmp_path / "suite", 'file = "m.txt"')
    with pytest.raises(SuiteError, match="outside the suite's folder") as refused:
        load_suite(suite, _options(root))
    assert "secret.txt" in str(refused.value)
    # a dangling link is refused the same way, not taken for "no such file" and looked past
    (root / "gone.txt").symlink_to(tmp_path / "private" / "gone.txt")
    with pytest.raises(SuiteError, match="outside the suite's folder"):
        load_suite(_suite(tmp_path / "other", 'file = "gone.txt"'), _options(root))


def test_a_root_whose_name_is_a_glob_is_never_a_pattern(tmp_path):
    """Issue 25, case 8, in a map root: `r[1]/m.txt` is read, never `r1/m.txt`; the suite's own
    pattern matches inside the root."""
    root, decoy = tmp_path / "r[1]", tmp_path / "r1"
    _map(root, "m.txt", "0 0\n0 0\n")
    _map(root, "n.txt", "0 0\n1 0\n")
    _map(decoy, "m.txt", "0 0 0\n0 0 0\n")
    _map(decoy, "x.txt", "0 0 0\n0 0 0\n")
    suite = _suite(tmp_path / "suite", 'file = "m.txt"')
    assert load_suite(suite, _options(root)).maps[0].grid.shape == (2, 2)
    both = _suite(tmp_path / "glob", 'file = "*.txt"')
    read = load_suite(both, _options(root))
    assert sorted(m.spec["file"] for m in read.maps) == [str(root / "m.txt"), str(root / "n.txt")]


def test_the_shipped_suites_name_maps_outside_the_repository_relatively():
    for name, path in packaged_suites().items():
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        for entry in data.get("maps", []):
            for key in ("file", "scenario", "map"):
                if key in entry:
                    assert not Path(entry[key]).is_absolute(), (name, entry[key])
