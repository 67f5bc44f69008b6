"""Suite files: expansion into trials, stable keys, optima, errors naming file, key, value."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import (
    OPEN_MAP,
    WALL_MAP,
    load_trusted,
    parse_trusted,
    use_plugins,
    write_suite,
)

from antbench.benchmarks.errors import SuiteError
from antbench.benchmarks.suite import ReadOptions, load_suite, packaged_suites, parse_suite
from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.shortest import optimal_cost

use_plugins()

GOOD = '\n[[planners]]\nplanner = "misbehaving:Good"\nlabel = "good"\n'
SEEDED = '\n[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "seeded"\n'


def test_expansion_counts_labels_and_same_seeds(tmp_path):
    text = (
        "seeds = [3, 5, 8]\n"
        + WALL_MAP
        + OPEN_MAP
        + SEEDED
        + '[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "slow"\n'
        "grid = { delay = [0.0, 0.5] }\n"
    )
    suite = load_trusted(write_suite(tmp_path, text))
    labels = [p.label for p in suite.planners]
    assert labels == ["seeded", "slow[delay=0]", "slow[delay=0.5]"]
    assert [p.params for p in suite.planners] == [{}, {"delay": 0.0}, {"delay": 0.5}]
    trials = suite.trials()
    assert len(trials) == 2 * 3 * 3
    for label in labels:
        for problem in ("wall", "open"):
            seeds = sorted(
                t.seed for t in trials if t.planner_label == label and t.problem_name == problem
            )
            assert seeds == [3, 5, 8]
    assert len({t.key for t in trials}) == len(trials)
    assert all(t.seeds == (t.seed,) and not t.deterministic for t in trials)


def test_a_deterministic_planner_has_one_trial_per_problem_for_every_seed(tmp_path):
    text = "seeds = [3, 5, 8]\n" + WALL_MAP + OPEN_MAP + GOOD + SEEDED
    trials = load_trusted(write_suite(tmp_path, text)).trials()
    good = [t for t in trials if t.planner_label == "good"]
    assert [t.problem_name for t in good] == ["wall", "open"]
    assert all(t.deterministic and t.seed == 3 and t.seeds == (3, 5, 8) for t in good)
    assert len(trials) == 2 + 2 * 3
    # the key has no seed: other seeds, the same runs (a resume only adds the new seeds' rows)
    others = parse_trusted('name = "t"\nseeds = [0, 9]\n' + WALL_MAP + OPEN_MAP + GOOD).trials()
    assert [t.key for t in others] == [t.key for t in good]


def test_seed_count_means_zero_to_n_minus_one(tmp_path):
    suite = load_trusted(write_suite(tmp_path, "seeds = 4\n" + WALL_MAP + GOOD))
    assert tuple(suite.seeds) == (0, 1, 2, 3)


def test_trial_keys_are_stable_and_change_with_what_they_name(tmp_path):
    text = "seeds = 2\n" + WALL_MAP + SEEDED
    a = [t.key for t in load_trusted(write_suite(tmp_path, text)).trials()]
    b = [t.key for t in load_trusted(write_suite(tmp_path, text)).trials()]
    assert a == b
    other_seeds = [
        t.key for t in parse_trusted('name = "t"\nseeds = [1, 2]\n' + WALL_MAP + SEEDED).trials()
    ]
    assert a[1] == other_seeds[0] and a[0] not in other_seeds
    renamed = [t.key for t in parse_trusted('name = "u"\nseeds = 2\n' + WALL_MAP + SEEDED).trials()]
    assert not set(a) & set(renamed)
    params = parse_trusted(
        'name = "t"\nseeds = 2\n' + WALL_MAP + SEEDED + "params = { delay = 0.1 }\n"
    ).trials()
    assert not set(a) & {t.key for t in params}


def test_budgets_per_suite_and_per_planner(tmp_path):
    text = (
        "seeds = 1\ntimeout = 7\n[budget]\niterations = 50\nseconds = 2.5\n"
        + WALL_MAP
        + GOOD
        + '[[planners]]\nplanner = "misbehaving:Good"\nlabel = "own"\ntimeout = 3\n'
        "budget = { iterations = 9 }\n"
        '[[planners]]\nplanner = "misbehaving:Good"\nlabel = "free"\n'
        "budget = { iterations = false, seconds = false }\n"
    )
    by_label = {t.planner_label: t for t in load_trusted(write_suite(tmp_path, text)).trials()}
    assert (by_label["good"].budget_iterations, by_label["good"].budget_seconds) == (50, 2.5)
    assert by_label["good"].timeout_s == 7
    assert (by_label["own"].budget_iterations, by_label["own"].budget_seconds) == (9, 2.5)
    assert by_label["own"].timeout_s == 3
    assert (by_label["free"].budget_iterations, by_label["free"].budget_seconds) == (None, None)


def test_a_budget_sweep_gives_each_label_one_trial_per_budget(tmp_path):
    text = (
        "seeds = 2\n[budget]\nseconds = [0.5, 0.1, 2]\niterations = 40\n"
        + WALL_MAP
        + SEEDED
        + GOOD
        + '[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "fixed"\n'
        "budget = { seconds = 1 }\n"
    )
    trials = load_trusted(write_suite(tmp_path, text)).trials()
    by_label: dict[str, list] = {}
    for t in trials:
        by_label.setdefault(t.planner_label, []).append((t.budget_iterations, t.budget_seconds))
    # smallest budget first; the deterministic label runs once per budget, not per seed
    assert by_label["seeded"] == [(40, 0.1)] * 2 + [(40, 0.5)] * 2 + [(40, 2.0)] * 2
    assert by_label["good"] == [(40, 0.1), (40, 0.5), (40, 2.0)]
    assert by_label["fixed"] == [(40, 1.0)] * 2  # its own budget is not swept
    assert len({t.key for t in trials}) == len(trials)


def test_budget_seconds_overrides_every_label(tmp_path):
    text = (
        "seeds = 1\n[budget]\nseconds = [0.5, 2]\niterations = 40\n"
        + WALL_MAP
        + SEEDED
        + '[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "own"\n'
        "budget = { iterations = 9 }\ntimeout = 3\n"
    )
    suite = load_trusted(write_suite(tmp_path, text))
    equal = suite.with_budget(1.5)
    assert {(t.budget_iterations, t.budget_seconds) for t in equal.trials()} == {(None, 1.5)}
    assert len(equal.trials()) == 2 and len(suite.trials()) == 4  # the original is untouched
    with pytest.raises(SuiteError) as info:
        suite.with_budget(3.0)
    assert "timeout" in str(info.value) and "3 s" in str(info.value)


def test_none_sets_parameters_to_none(tmp_path):
    text = (
        "seeds = 1\n" + WALL_MAP + '[[planners]]\nplanner = "aco-modified"\n'
        'none = ["turning_operator"]\nparams = { ants = 5 }\n'
    )
    entry = load_trusted(write_suite(tmp_path, text)).planners[0]
    assert entry.params == {"ants": 5, "turning_operator": None}


def test_motion_model_applies_and_optimum_is_exact(tmp_path):
    rows = ["....", ".#..", "..#.", "...."]
    grid_toml = f'[[maps]]\ngrid = {rows!r}\nname = "diag"\nstart = [0, 0]\ngoal = [3, 3]\n'
    blocked = np.array([[c == "#" for c in r] for r in rows])
    for cutting in (False, True):
        text = f"seeds = 1\n[motion]\ncorner_cutting = {str(cutting).lower()}\n" + grid_toml + GOOD
        suite = load_trusted(write_suite(tmp_path, text))
        suite_map = suite.maps[0]
        assert suite_map.grid.motion == MotionModel(8, cutting)
        expected = optimal_cost(GridMap(blocked, motion=MotionModel(8, cutting)), (0, 0), (3, 3))
        assert suite_map.problems[0].optimal_cost == pytest.approx(expected, abs=1e-12)
        assert suite_map.problems[0].optimal_source == "dijkstra"
        assert suite.trials()[0].optimal_cost == suite_map.problems[0].optimal_cost


def test_presets_and_generators_expand(tmp_path):
    text = (
        'seeds = 1\n[[maps]]\npreset = "paper-style-20a"\n'
        '[[maps]]\ngenerator = "random"\nheight = 12\nwidth = 15\nseeds = [1, 2]\n'
        "params = { density = [0.1, 0.25] }\n" + GOOD
    )
    suite = load_trusted(write_suite(tmp_path, text))
    names = [m.name for m in suite.maps]
    assert names[0] == "paper-style-20a"
    assert names[1:] == [
        "random-12x15[density=0.1]-s1",
        "random-12x15[density=0.1]-s2",
        "random-12x15[density=0.25]-s1",
        "random-12x15[density=0.25]-s2",
    ]
    generated = suite.maps[1:]
    assert all(m.grid.shape == (12, 15) for m in generated)
    assert len({m.grid.key for m in generated}) == 4  # other seed or density, other map
    dense = [m for m in generated if "0.25" in m.name]
    assert all(abs(m.grid.blocked.mean() - 0.25) < 0.03 for m in dense)
    assert generated[0].spec == {
        "generator": "random",
        "params": {"height": 12, "width": 15, "density": 0.1},
        "seed": 1,
    }


def test_files_and_globs_are_relative_to_the_suite(tmp_path):
    suite_dir = tmp_path / "suites"
    folder = suite_dir / "maps"
    folder.mkdir(parents=True)
    for i in range(3):
        rows = ["0 0 0", "0 0 0", "0 0 0"]
        if i:
            rows[i] = "0 1 0"  # three different maps
        (folder / f"m{i}.txt").write_text("\n".join(rows) + "\n")
    text = 'seeds = 1\n[[maps]]\nfile = "maps/m*.txt"\nstart = [0, 0]\ngoal = [2, 2]\n' + GOOD
    suite = load_trusted(write_suite(suite_dir, text))
    assert [m.name for m in suite.maps] == ["m0.txt", "m1.txt", "m2.txt"]
    assert suite.maps[1].grid.blocked[1, 1] and suite.maps[2].grid.blocked[2, 1]


def _write_scen_map(folder: Path) -> Path:
    from antbench.maps.formats.movingai import write_map, write_scen
    from antbench.maps.scenario import Scenario

    blocked = np.zeros((6, 6), dtype=bool)
    blocked[2, 1:5] = True
    grid = GridMap(blocked, name="small")
    map_path = write_map(folder / "small.map", grid)
    cells = [
        ((0, 0), (5, 5)),
        ((0, 5), (5, 0)),
        ((1, 1), (4, 4)),
        ((0, 2), (5, 3)),
        ((3, 0), (5, 5)),
        ((0, 0), (1, 5)),
    ]
    scenarios = [
        Scenario(i, i // 2, s, g, optimal_cost(grid, s, g)) for i, (s, g) in enumerate(cells)
    ]
    write_scen(folder / "small.map.scen", scenarios, map_file="small.map", width=6, height=6)
    return map_path


def test_scenarios_with_bucket_index_and_sample_selection(tmp_path):
    _write_scen_map(tmp_path)
    base = 'seeds = 1\n[[maps]]\nscenario = "small.map.scen"\n'

    def pick(extra: str) -> list[str]:
        suite = load_trusted(write_suite(tmp_path, base + extra + GOOD))
        return [p.name for p in suite.maps[0].problems]

    assert pick("") == [f"small.map#{i}" for i in range(6)]
    assert pick("buckets = [1, 2]\n") == [
        "small.map#2",
        "small.map#3",
        "small.map#4",
        "small.map#5",
    ]
    assert pick("buckets = 0\n") == ["small.map#0", "small.map#1"]
    assert pick("indices = [4, 1]\n") == ["small.map#4", "small.map#1"]
    sampled = pick("sample = 3\nsample_seed = 7\n")
    assert len(sampled) == 3 and sampled == pick("sample = 3\nsample_seed = 7\n")
    assert any(pick(f"sample = 3\nsample_seed = {s}\n") != sampled for s in range(8, 20))
    problems = load_trusted(write_suite(tmp_path, base + GOOD)).maps[0].problems
    assert {p.optimal_source for p in problems} == {"scen"}
    # under another motion model the .scen optimum does not hold: recomputed exactly
    cut_text = base.replace("seeds = 1\n", "seeds = 1\n[motion]\ncorner_cutting = true\n")
    cut = load_trusted(write_suite(tmp_path, cut_text + GOOD))
    assert {p.optimal_source for p in cut.maps[0].problems} == {"dijkstra"}


def test_movingai_scenarios_from_shared(shared, tmp_path):
    scen = shared / "maps" / "movingai" / "arena2.map.scen"
    text = f'seeds = 1\n[[maps]]\nscenario = "{scen}"\nsample = 4\nsample_seed = 1\n' + GOOD
    options = ReadOptions(allow_module_targets=True, map_roots=(shared,))
    suite_map = load_suite(write_suite(tmp_path, text), options).maps[0]
    assert suite_map.grid.shape == (209, 281)  # rows x cols (the README says 281x209, W x H)
    assert suite_map.family == "movingai"
    assert len(suite_map.problems) == 4
    for problem in suite_map.problems:
        exact = optimal_cost(suite_map.grid, problem.start, problem.goal)
        assert problem.optimal_source == "scen"
        assert problem.optimal_cost == pytest.approx(exact, abs=1e-3)


def _error(tmp_path: Path, text: str) -> SuiteError:
    path = write_suite(tmp_path, text, name="bad")
    with pytest.raises(SuiteError) as info:
        load_trusted(path)
    assert str(path) in str(info.value)
    return info.value


@pytest.mark.parametrize(
    ("text", "key", "value", "words"),
    [
        (
            "timeout = 5\n[budget]\nseconds = [1, 5]\n" + WALL_MAP + GOOD,
            "timeout",
            "5",
            "longer than the budget of 5 s",
        ),
        ("[budget]\nseconds = [1, 1]\n" + WALL_MAP + GOOD, "budget.seconds", "[1, 1]", "twice"),
        (
            WALL_MAP + GOOD + "budget = { seconds = [1, 2] }\n",
            "planners[0].budget.seconds",
            "[1, 2]",
            "number",
        ),
        ("seedz = 3\n" + WALL_MAP + GOOD, "seedz", "3", "did you mean 'seeds'"),
        ('seeds = "ten"\n' + WALL_MAP + GOOD, "seeds", "'ten'", "whole number"),
        ("timeout = -1\n" + WALL_MAP + GOOD, "timeout", "-1", "> 0"),
        ("trace_rows = 1\n" + WALL_MAP + GOOD, "trace_rows", "1", "0 (every row) or at least 2"),
        ("trace_rows = -5\n" + WALL_MAP + GOOD, "trace_rows", "-5", "whole number >= 0"),
        ('trace_rows = "all"\n' + WALL_MAP + GOOD, "trace_rows", "'all'", "whole number"),
        ("trace_rows = 2.5\n" + WALL_MAP + GOOD, "trace_rows", "2.5", "whole number"),
        ("[motion]\nconnectivity = 6\n" + WALL_MAP + GOOD, "motion.connectivity", "6", "4 or 8"),
        (WALL_MAP + '[[planners]]\nplanner = "astr"\n', "planners[0].planner", "'astr'", "astar"),
        (WALL_MAP + GOOD + "params = { dleay = 1 }\n", "planners[0].params.dleay", "1", "delay"),
        (WALL_MAP + GOOD + "colour = 1\n", "planners[0].colour", "1", "unknown key"),
        (
            WALL_MAP + '[[planners]]\nplanner = "aco-classic"\nparams = { ants = 0 }\n',
            "planners[0].params.ants",
            "0",
            "must be a whole number >= 1",
        ),
        (
            WALL_MAP + '[[planners]]\nplanner = "aco-classic"\ngrid = { rho = [0.5, 1.5] }\n',
            "planners[0].grid.rho",
            "1.5",
            "must be a number in (0, 1)",
        ),
        (
            '[[maps]]\ngenerator = "random"\nheight = 9\nwidth = 9\nparams = { density = 2 }\n'
            + GOOD,
            "maps[0].params.density",
            "2",
            "must be a number in [0, 1)",
        ),
        (
            '[[maps]]\ngenerator = "random"\nheight = 1\nwidth = 9\n' + GOOD,
            "maps[0].height",
            "1",
            "must be a whole number >= 2",
        ),
        (
            '[[maps]]\npreset = "paper-20z"\n' + GOOD,
            "maps[0].preset",
            "'paper-20z'",
            "paper-style-20a",
        ),
        (
            '[[maps]]\ngenerator = "randum"\nheight = 9\nwidth = 9\n' + GOOD,
            "maps[0].generator",
            "randum",
            "random",
        ),
        (
            '[[maps]]\nfile = "nowhere.map"\n' + GOOD,
            "maps[0].file",
            "'nowhere.map'",
            "no such file",
        ),
        ('[[maps]]\nfile = "none*.map"\n' + GOOD, "maps[0].file", "'none*.map'", "no file"),
        (
            '[[maps]]\npreset = "paper-style-20a"\nstart = [0, 1.5]\n' + GOOD,
            "maps[0].start",
            "[0, 1.5]",
            "[row, col]",
        ),
        (
            '[[maps]]\npreset = "paper-style-20a"\nfile = "x.map"\n' + GOOD,
            "maps[0]",
            "",
            "exactly one",
        ),
        (WALL_MAP.replace("[0, 0]", "[1, 1]") + GOOD, "maps[0].start", "[1, 1]", "blocked"),
        (WALL_MAP + GOOD + GOOD, "planners", "'good'", "twice"),
        (WALL_MAP, "planners", "None", "[[planners]]"),
    ],
)
def test_errors_name_file_key_and_value(tmp_path, text, key, value, words):
    error = _error(tmp_path, text)
    message = str(error)
    assert error.key == key
    assert value in message
    assert words in message


def test_not_toml_and_missing_suite(tmp_path):
    assert "not valid TOML" in str(_error(tmp_path, "seeds = [1,\n"))
    with pytest.raises(SuiteError, match="no such file"):
        load_trusted(tmp_path / "absent.toml")


# the literature suite needs the shared map folder and the plugins: tests/test_literature.py;
# movingai-scale needs MovingAI's maps from outside the repository: tests/test_movingai_scale.py
@pytest.mark.parametrize("name", sorted(set(packaged_suites()) - {"literature", "movingai-scale"}))
def test_shipped_suites_parse(name):
    suite = load_trusted(packaged_suites()[name])
    trials = suite.trials()
    assert trials and len({t.key for t in trials}) == len(trials)
    for suite_map in suite.maps:
        for problem in suite_map.problems:
            assert problem.optimal_cost is None or math.isfinite(problem.optimal_cost)


def test_default_suite_has_the_card(tmp_path):
    suite = load_trusted(packaged_suites()["default"])
    assert {p.planner for p in suite.planners} == {
        "astar",
        "aco-classic",
        "aco-modified",
        "rrtstar",
    }
    assert len(suite.seeds) >= 10
    families = {m.family for m in suite.maps}
    assert {"paper", "random", "trap"} <= families
    generated = [m for m in suite.maps if m.family == "random" and "params" in m.spec]
    densities = {m.spec["params"]["density"] for m in generated}
    assert len(densities) >= 3
    # every planner at one equal wall-time budget, none with an iteration budget of its own
    budgets = {b for p in suite.planners for b in p.budgets()}
    assert len(budgets) == 1 and next(iter(budgets))[0] is None
    # each planner of the card with its own defaults; the other labels are those the suite's
    # [report.attribution] declares (one mechanism added to Ant System each)
    declared = {row["label"] for row in suite.report.stored()["attribution"]["labels"]}
    assert all(p.params == {} for p in suite.planners if p.label not in declared)
    assert declared <= {p.label for p in suite.planners if p.planner == "aco-classic" and p.params}


def test_the_budget_sweep_suite_has_the_default_maps_and_every_planner():
    from antbench.planners import registry

    sweep = load_suite(packaged_suites()["budget-sweep"])
    default = load_suite(packaged_suites()["default"])
    # every default map but the graded traps (added to the default suite later; the sweep keeps
    # its size: docs/suites.md)
    graded = ("u-trap", "comb-trap", "spiral-trap")
    kept = [m for m in default.maps if not m.name.startswith(graded)]
    assert len(kept) == len(default.maps) - 5
    assert [m.grid.key for m in sweep.maps] == [m.grid.key for m in kept]
    built_in = {i.name for i in registry.discover() if i.distribution == "antbench"}
    assert {p.planner for p in sweep.planners} == built_in
    assert all(p.budget_sweep == (0.05, 0.2, 1.0, 5.0) for p in sweep.planners)
    assert all(p.budget_iterations is None for p in sweep.planners)
    trials = sweep.trials()
    problems = sum(len(m.problems) for m in sweep.maps)
    stochastic = sum(not p.deterministic for p in sweep.planners)
    assert len(trials) == problems * 4 * (stochastic * len(sweep.seeds) + 1)


def test_each_optimum_is_computed_once(tmp_path, monkeypatch):
    import antbench.maps.shortest

    calls = []
    real = antbench.maps.shortest.optimal_cost

    def counting(grid, start, goal):
        calls.append((grid.key, start, goal))
        return real(grid, start, goal)

    monkeypatch.setattr(antbench.maps.shortest, "optimal_cost", counting)
    text = (
        "seeds = 5\n"
        + '[[maps]]\npreset = "paper-style-20a"\n'
        + SEEDED
        + '[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "other"\n'
    )
    suite = load_trusted(write_suite(tmp_path, text))
    assert len(suite.trials()) == 5 * 2
    assert len(calls) == 1


def test_the_same_query_twice_is_refused(tmp_path):
    one = '[[maps]]\npreset = "paper-style-20a"\n'
    text = one + one + 'name = "again"\n'
    error = _error(tmp_path, text + GOOD)
    assert error.key == "maps" and "same map and query as 'paper-style-20a'" in str(error)


# -- what a suite may make antbench do (issue 10) ------------------------------------------------
def test_a_module_target_needs_the_flag_and_is_not_imported_without_it(tmp_path):
    text = WALL_MAP + '[[planners]]\nplanner = "hostile_exit_at_import:Planner"\n'
    path = write_suite(tmp_path, text)
    with pytest.raises(SuiteError) as info:
        load_suite(path)
    assert info.value.key == "planners[0].planner"
    assert "--allow-module-targets" in str(info.value) and "run its code" in str(info.value)
    assert "hostile_exit_at_import" not in sys.modules  # refused before any import
    with pytest.raises(SuiteError, match="SystemExit"):  # with the flag it is imported, and fails
        load_trusted(path)


def _outside_file(tmp_path: Path) -> tuple[Path, Path]:
    """(the suite's folder, a map file beside it but outside it)."""
    suite_dir = tmp_path / "suite"
    suite_dir.mkdir()
    outside = tmp_path / "secret.txt"
    outside.write_text("0 0 0\n0 0 0\n")
    return suite_dir, outside


@pytest.mark.parametrize("kind", ["dotdot", "absolute", "symlink", "glob", "scenario-map"])
def test_files_outside_the_suites_folder_are_refused_before_reading(tmp_path, monkeypatch, kind):
    suite_dir, outside = _outside_file(tmp_path)
    entry = {
        "dotdot": 'file = "../../../../../../../../etc/passwd"',
        "absolute": f'file = "{outside}"',
        "symlink": 'file = "link.txt"',
        "glob": 'file = "*.txt"',
        "scenario-map": 'scenario = "s.map.scen"\nmap = "../secret.map"',
    }[kind]
    (suite_dir / "link.txt").symlink_to(outside)
    (suite_dir / "s.map.scen").write_text("version 1\n")
    (tmp_path / "secret.map").write_text("type octile\n")
    read = []
    import antbench.maps.loading

    real_load = antbench.maps.loading.load
    monkeypatch.setattr(
        antbench.maps.loading, "load", lambda p, **k: read.append(p) or real_load(p)
    )
    text = f"seeds = 1\n[[maps]]\n{entry}\nstart = [0, 0]\ngoal = [1, 2]\n" + GOOD
    if kind == "scenario-map":
        text = text.replace("start = [0, 0]\ngoal = [1, 2]\n", "")
    with pytest.raises(SuiteError) as info:
        load_trusted(write_suite(suite_dir, text))
    message = str(info.value)
    assert "outside the suite's folder" in message and "--map-root" in message
    assert read == []  # nothing was read
    assert ("passwd" if kind == "dotdot" else "secret") in message


@pytest.mark.parametrize(
    "beside", ["m.scen", "m.txt.scen", "scenario-entry-map"], ids=["X.scen", "X.txt.scen", "entry"]
)
def test_no_file_the_loader_opens_lies_outside_the_suites_folder(tmp_path, beside):
    """A `m.scen` symlink beside a `.txt` map, pointing outside, was opened and its first line
    printed (issue 25, case 7): every file the loader opens is held to the suite's folder, the
    `.scen` beside any map included, and nothing of it is read."""
    suite_dir, _ = _outside_file(tmp_path)
    secret = tmp_path / "hostname"
    secret.write_text("the-secret-first-line\n")
    (suite_dir / "m.txt").write_text("0 0 0\n0 0 0\n")
    if beside == "scenario-entry-map":  # the map a scenario entry names has its own .scen
        (suite_dir / "m.map").write_text("type octile\nheight 2\nwidth 3\nmap\n...\n...\n")
        (suite_dir / "m.map.scen").symlink_to(secret)
        (suite_dir / "q.scen").write_text("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\t2.41421356\n")
        entry = 'scenario = "q.scen"\nmap = "m.map"\n'
    else:
        (suite_dir / beside).symlink_to(secret)
        entry = 'file = "m.txt"\n'
    text = f"seeds = 1\n[[maps]]\n{entry}" + GOOD
    if beside == "scenario-entry-map":
        assert load_trusted(write_suite(suite_dir, text)).maps[0].grid.shape == (2, 3)
        return  # its own .scen is not opened: the entry names the scenarios
    with pytest.raises(SuiteError) as info:
        load_trusted(write_suite(suite_dir, text))
    message = str(info.value)
    assert f"{beside} (-> {secret}) is outside the suite's folder" in message, message
    assert "the-secret-first-line" not in message
    # with the query in the entry, the .scen is not needed and not opened
    given = text.replace('file = "m.txt"\n', 'file = "m.txt"\nstart = [0, 0]\ngoal = [1, 2]\n')
    assert load_trusted(write_suite(suite_dir, given)).maps[0].grid.shape == (2, 3)


def test_a_suite_in_a_folder_whose_name_is_a_glob_reads_its_own_maps(tmp_path, monkeypatch):
    """A suite in `s[1]/` did not find its own map, and with `--map-root .` silently read
    `s1/m.txt` (issue 25, case 8): only the suite's own text is a pattern, and an exact name
    comes first."""
    own, decoy = tmp_path / "s[1]", tmp_path / "s1"
    own.mkdir()
    decoy.mkdir()
    (own / "m.txt").write_text("0 0 0\n0 1 0\n")
    (decoy / "m.txt").write_text("0 0 0\n0 0 0\n")
    (own / "odd[2].txt").write_text("0 0\n0 0\n")  # an exact name with brackets
    monkeypatch.chdir(tmp_path)
    options = ReadOptions(allow_module_targets=True, map_roots=(Path("."),))
    for entry, cells in (
        ('file = "m.txt"', [[False, False, False], [False, True, False]]),
        ('file = "*.txt"\nstart = [0, 0]\ngoal = [0, 1]', None),
        ('file = "odd[2].txt"', [[False, False], [False, False]]),
    ):
        goal = "" if "goal" in entry else "\nstart = [0, 0]\ngoal = [0, 1]"
        text = f"seeds = 1\n[[maps]]\n{entry}{goal}\n" + GOOD
        for read in (load_trusted, lambda path: load_suite(path, options)):
            suite = read(write_suite(own, text))
            if cells is None:  # the glob: the suite's own two files, none of the decoy's
                assert sorted(m.spec["file"] for m in suite.maps) == sorted(
                    str(own / name) for name in ("m.txt", "odd[2].txt")
                )
            else:
                assert suite.maps[0].grid.blocked.tolist() == cells


def test_a_map_root_allows_a_folder_and_shipped_suites_read_shipped_maps(tmp_path):
    suite_dir, outside = _outside_file(tmp_path)
    text = f'seeds = 1\n[[maps]]\nfile = "{outside}"\nstart = [0, 0]\ngoal = [1, 2]\n' + GOOD
    options = ReadOptions(allow_module_targets=True, map_roots=(tmp_path,))
    assert load_suite(write_suite(suite_dir, text), options).maps[0].grid.shape == (2, 3)
    shipped = load_suite(packaged_suites()["map-sources"])  # reads ../../maps/presets/...
    assert {m.family for m in shipped.maps} >= {"movingai"}


def test_a_suite_that_is_not_utf8_is_one_error(tmp_path):
    path = tmp_path / "latin.toml"
    path.write_bytes(b'name = "caf\xe9"\n')
    with pytest.raises(SuiteError) as info:
        load_suite(path)
    assert "not UTF-8 text (byte 0xe9 at offset 11, line 1)" in str(info.value)


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("seeds = 100000000\n" + WALL_MAP + GOOD, "seeds"),
        (
            "seeds = 10\n" + WALL_MAP + GOOD + "grid = { delay = " + str([0.0] * 20000) + " }\n",
            "planners[0].grid",
        ),
        (
            "seeds = 1\n"
            + '[[maps]]\ngenerator = "random"\nheight = 9\nwidth = 9\nseeds = 1000000\n'
            + GOOD,
            "maps[0].seeds",
        ),
    ],
)
def test_a_suite_above_the_trial_limit_is_refused_before_it_is_expanded(text, key, monkeypatch):
    import antbench.maps.generators

    monkeypatch.setattr(antbench.maps.generators, "generate", None)  # never reached
    with pytest.raises(SuiteError) as info:
        parse_suite(text, options=ReadOptions(allow_module_targets=True, max_trials=100_000))
    assert info.value.key == key
    assert "above the limit of 100000" in str(info.value) and "--max-trials" in str(info.value)


def test_the_trial_count_is_known_without_expanding(tmp_path):
    suite = parse_trusted(
        "seeds = 3000\n" + WALL_MAP + OPEN_MAP + SEEDED + SEEDED.replace("seeded", "b")
    )
    assert suite.trial_count == 2 * 3000 * 2 and "_trials" not in vars(suite)
    assert suite.describe_count() == "12000 trials (2 problems x 3000 seeds x 2 labels)"
    assert len(suite.trials()) == suite.trial_count


@pytest.mark.parametrize("seeds", ["[-1]", "[4294967295]", "4294967296"])
def test_one_seed_rule(seeds):
    with pytest.raises(SuiteError, match=r"\[0, 4294967294\]|\[1, 4294967295\]"):
        parse_trusted(f"seeds = {seeds}\n" + WALL_MAP + GOOD)
    assert parse_trusted("seeds = [0, 4294967294]\n" + WALL_MAP + GOOD).seeds == (0, 4294967294)


def test_a_wrong_scen_optimum_is_said_once_per_file(tmp_path, capsys):
    from antbench.maps.formats.movingai import write_scen
    from antbench.maps.scenario import Scenario

    _write_scen_map(tmp_path)
    cells = [((0, 0), (5, 5)), ((0, 5), (5, 0)), ((1, 1), (4, 4))]
    wrong = [Scenario(i, 0, s, g, 99.0 + i) for i, (s, g) in enumerate(cells)]
    write_scen(tmp_path / "small.map.scen", wrong, map_file="small.map", width=6, height=6)
    entry = '[[maps]]\nscenario = "small.map.scen"\n'
    text = "seeds = 1\n" + entry + entry + 'indices = [0]\nfamily = "again"\n' + GOOD
    with pytest.raises(SuiteError):  # the same queries twice; the warning came first, once
        load_trusted(write_suite(tmp_path, text))
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "small.map.scen: 3 of 3 selected scenarios state an optimum that is not" in line
    suite = load_trusted(write_suite(tmp_path, "seeds = 1\n" + entry + GOOD))
    for problem in suite.maps[0].problems:
        assert problem.optimal_source == "dijkstra"
        assert problem.optimal_cost == pytest.approx(
            optimal_cost(suite.maps[0].grid, problem.start, problem.goal)
        )


def test_planner_values_are_held_in_their_declared_types(tmp_path):
    """`alpha = 1` is the float 1.0 the planner holds, in the recorded params and the key; the
    label keeps the values as written."""
    entry = '[[planners]]\nplanner = "aco-modified"\nlabel = "m"\n'
    as_ints = parse_trusted(
        WALL_MAP
        + entry
        + "params = { alpha = 1, stage_bounds = [0, 1] }\ngrid = { beta = [2, 4] }\n"
    )
    assert [p.label for p in as_ints.planners] == ["m[beta=2]", "m[beta=4]"]
    first = as_ints.planners[0]
    assert first.params == {"alpha": 1.0, "stage_bounds": (0.0, 1.0), "beta": 2.0}
    assert all(isinstance(first.params[k], float) for k in ("alpha", "beta"))
    assert first.instance.params()["alpha"] == 1.0
    as_floats = parse_trusted(
        WALL_MAP
        + entry
        + "params = { alpha = 1.0, stage_bounds = [0.0, 1.0] }\ngrid = { beta = [2.0, 4.0] }\n"
    )
    assert [t.key for t in as_ints.trials()] == [t.key for t in as_floats.trials()]
