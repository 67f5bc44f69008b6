"""`antbench compare`: exit 1 when the candidate is clearly worse, 0 when equal, 2 on bad input."""

from __future__ import annotations

from pathlib import Path

import pytest
from report_fixtures import FixtureTrial, open_map, paired_trials, wall_map, write_store

from antbench.benchmarks.cli import main
from antbench.report.compare import (
    compare_labels,
    parse_metrics,
    parse_thresholds,
    parse_tolerances,
)
from antbench.report.errors import ReportError
from antbench.report.stats import wilcoxon_signed_rank
from antbench.results.reader import load_results

REPO = Path(__file__).resolve().parents[1]
MAPS = (wall_map(), open_map())
# Enough problems for the pooled test (the problem is its unit): with 12, a shift on every
# problem reaches the exact Wilcoxon minimum p = 2 / 2**12.
MANY = tuple(wall_map(f"wall-{i}") for i in range(6)) + tuple(
    open_map(f"open-{i}") for i in range(6)
)


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    folder = tmp_path_factory.mktemp("compare")
    return {
        "worse": write_store(
            folder / "worse.db",
            paired_trials(MAPS, range(20), length_shift=1.5, turns_shift=2,
                          candidate_fails=range(0, 20, 4)),
        ),
        "equal": write_store(folder / "equal.db", paired_trials(MAPS, range(20))),
        "fails": write_store(
            folder / "fails.db", paired_trials(MAPS, range(20), candidate_fails=range(0, 20, 2))
        ),
        "v1": write_store(folder / "v1.db", paired_trials(MAPS, range(3)), schema_version="1"),
        "other-suite": write_store(
            folder / "other.db", paired_trials(MAPS, range(20), suite_name="another")
        ),
        "other-seeds": write_store(folder / "seeds.db", paired_trials(MAPS, range(20, 25))),
        "worse-many": write_store(
            folder / "worse-many.db",
            paired_trials(MANY, range(20), length_shift=1.5, turns_shift=2,
                          candidate_fails=range(0, 20, 4)),
        ),
        "slower": write_store(folder / "slower.db", paired_trials(MANY, range(20), work_ratio=1.5)),
        "slowest": write_store(folder / "slowest.db", paired_trials(MANY, range(20), work_ratio=3)),
    }  # fmt: skip


def run(capsys, *args) -> tuple[int, str, str]:
    code = main(["compare", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def test_clearly_worse_candidate_exits_1(stores, capsys):
    code, out, _ = run(capsys, stores["worse-many"], "--baseline", "aco-classic", "--candidate",
                       "aco-modified", "--metric", "turns,length,success")  # fmt: skip
    assert code == 1
    assert "result: candidate significantly worse on turns, length, success" in out
    assert "WORSE" in out and "(all maps, 12 problems)" in out
    # two maps are too few problems for a pooled verdict: only the per-map tests can decide,
    # and 5 failures in 20 pairs per map are not significant there
    code, out, _ = run(capsys, stores["worse"], "--metric", "turns,length,success")
    assert code == 1 and "result: candidate significantly worse on turns, length" in out


def test_equal_candidate_exits_0(stores, capsys):
    code, out, _ = run(capsys, stores["equal"], "--metric", "turns,length,success")
    assert code == 0
    assert "not significantly worse" in out


def test_only_the_chosen_metrics_decide(stores, capsys):
    # the candidate fails half the seeds but its successful paths are as long as the baseline's
    assert run(capsys, stores["fails"], "--metric", "length,turns")[0] == 0
    assert run(capsys, stores["fails"], "--metric", "success")[0] == 1


def test_threshold_larger_than_the_shift_passes(stores, capsys):
    assert run(capsys, stores["worse"], "--metric", "length", "--threshold", "length=2")[0] == 0
    assert run(capsys, stores["worse"], "--metric", "length", "--threshold", "1")[0] == 1
    # a success-rate threshold of 0.5: a quarter of the seeds failing is tolerated
    assert run(capsys, stores["worse-many"], "--metric", "success")[0] == 1
    assert run(capsys, stores["worse-many"], "--metric", "success", "--threshold", "0.5")[0] == 0


def test_alpha_changes_the_decision(stores, capsys):
    # 5 of 20 failures on each of 12 maps: the pooled test over the 12 per-problem rate
    # differences has the exact p = 2 / 2**12, Holm x 13 = 0.0063
    assert run(capsys, stores["worse-many"], "--metric", "success", "--alpha", "0.05")[0] == 1
    assert run(capsys, stores["worse-many"], "--metric", "success", "--alpha", "0.005")[0] == 0


def test_against_compares_the_same_labels_of_two_stores(stores, capsys):
    code, out, _ = run(capsys, stores["equal"], "--against", stores["equal"])
    assert code == 0
    assert "aco-classic (old)" in out and "aco-modified (old)" in out
    code, out, _ = run(capsys, stores["worse"], "--against", stores["equal"], "--metric", "length")
    assert code == 1
    assert "'aco-modified (new)'" in out
    assert (
        run(capsys, stores["worse"], "--against", stores["equal"], "--label", "aco-classic")[0] == 0
    )


def test_csv_output(stores, capsys, tmp_path):
    target = tmp_path / "cmp.csv"
    assert run(capsys, stores["worse"], "--metric", "length", "--csv", target)[0] == 1
    header = target.read_text().splitlines()[0].split(",")
    assert header[:4] == ["baseline_label", "candidate_label", "metric", "map"]
    assert "p_holm" in header and "verdict" in header
    assert len(target.read_text().splitlines()) == 1 + 3  # two maps and all maps pooled


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["missing.db"], "no such results file"),
        (["{v1}"], "results schema version 1; this antbench reads versions 2, 3, 4, 5, 6 and 7"),
        (["{equal}", "--baseline", "astar"], "--baseline: unknown planner label 'astar'"),
        (["{equal}", "--candidate", "aco-classic"], "same label"),
        (["{equal}", "--metric", "lenght"], "unknown metric 'lenght'"),
        (["{equal}", "--threshold", "length=abc"], "is not a number"),
        (["{equal}", "--threshold", "runtime=1"], "not one of the chosen metrics"),
        (["{equal}", "--threshold", "-1"], ">= 0"),
        (["{equal}", "--alpha", "1.5"], "alpha must be between 0 and 1"),
        (["{equal}", "--against", "{other-suite}"], "hold different suites"),
        (["{equal}", "--against", "{other-seeds}"], "no paired trials"),
        (["{equal}", "--against", "{equal}", "--baseline", "aco-classic"], "drop --baseline"),
        (["{equal}", "--label", "aco-classic"], "--label goes with --against"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(stores, capsys, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *(a.format(**stores) for a in args))
    assert code == 2
    assert message in err
    assert err.count("\n") == 1 and err.startswith("antbench: error:")
    assert "Traceback" not in err + out


def test_not_a_database(tmp_path, capsys):
    junk = tmp_path / "junk.db"
    junk.write_text("this is not sqlite\n" * 50)
    code, _, err = run(capsys, junk)
    assert code == 2 and "not an SQLite results file" in err


def test_holm_runs_over_the_maps_and_the_pooled_test(stores):
    results = load_results(stores["worse-many"])
    comparison = compare_labels(results, "aco-classic", "aco-modified", parse_metrics("success"))
    rows = comparison.rows
    assert [r.map for r in rows[:2]] == ["open-0", "open-1"] and rows[-1].map == "(all maps)"
    per_map, pooled = rows[:-1], rows[-1]
    # per map: b = 5 (seeds 0, 4, ..., 16), c = 0 -> exact McNemar p = 2 / 2**5
    assert all(r.pvalue == pytest.approx(2 / 2**5) for r in per_map)
    # pooled: one rate difference per problem (-5/20 on each of 12), Wilcoxon: p = 2 / 2**12
    assert pooled.pvalue == pytest.approx(2 / 2**12)
    assert pooled.difference == pytest.approx(-5 / 20) and pooled.effect == -1.0
    assert (pooled.n_pairs, pooled.detail) == (12 * 20, "12 problems")
    # Holm over the 13 tests: the smallest x 13, the next x 12 (and never below the previous)
    assert pooled.p_holm == pytest.approx(13 * 2 / 2**12)
    assert all(r.p_holm == pytest.approx(12 * 2 / 2**5) for r in per_map)
    # no single map is significant after the correction; all maps pooled are
    assert [r.worse for r in rows] == [False] * 12 + [True]
    assert per_map[0].difference == pytest.approx(-5 / 20)
    assert per_map[0].detail == "b=5 c=0" and per_map[0].effect == -1.0


def test_numeric_rows_pair_only_trials_where_both_succeeded(stores):
    results = load_results(stores["worse"])
    comparison = compare_labels(results, "aco-classic", "aco-modified", parse_metrics("length"))
    per_map = comparison.rows[0]
    assert per_map.n_pairs == 20 - 5
    assert per_map.difference == pytest.approx(1.5)
    assert per_map.effect == 1.0 and per_map.worse and not per_map.better
    assert (per_map.ci_low, per_map.ci_high) == (pytest.approx(1.5), pytest.approx(1.5))


def test_better_candidate_is_marked_better_not_worse(tmp_path):
    db = write_store(tmp_path / "b.db", paired_trials(MANY, range(20), length_shift=-1.0))
    comparison = compare_labels(load_results(db), "aco-classic", "aco-modified",
                                parse_metrics("length"))  # fmt: skip
    assert all(r.better and not r.worse for r in comparison.rows)
    assert comparison.worse_metrics == []


def test_a_ratio_tolerance_lets_the_candidate_be_that_many_times_worse(stores, capsys):
    """The candidate needs 1.5x (slower) or 3x (slowest) the baseline's iterations and steps."""
    work = ("--metric", "iter_best,ant_steps")
    assert run(capsys, stores["slower"], *work)[0] == 1  # no tolerance: 1.5x is worse
    code, out, _ = run(capsys, stores["slower"], *work, "--tolerance", "iter_best=2,ant_steps=2")
    assert code == 0 and "cand / 2 - base: tolerance 2x" in out
    assert "better" not in out.split("result:")[0]  # beating a tolerance is no improvement
    code, out, _ = run(capsys, stores["slowest"], *work, "--tolerance", "iter_best=2,ant_steps=2")
    assert code == 1 and "worse on iter_best, ant_steps" in out
    # the medians are shown as measured; the difference is after the tolerance
    slowest = load_results(stores["slowest"])  # ant_steps: the colonies' declared counter
    rows = compare_labels(
        slowest, "aco-classic", "aco-modified",
        parse_metrics("ant_steps", slowest.metrics), tolerances={"ant_steps": 2.0},
    ).rows  # fmt: skip
    assert rows[0].candidate == pytest.approx(3 * rows[0].baseline, rel=0.01)
    assert rows[0].difference == pytest.approx(0.5 * rows[0].baseline, rel=0.05)
    assert rows[-1].candidate == pytest.approx(3 * rows[-1].baseline, rel=0.01)


def test_parse_tolerances():
    metrics = parse_metrics("length,runtime,success")
    assert parse_tolerances(None, metrics) == {}
    assert parse_tolerances("runtime=4,length=1.1", metrics) == {"runtime_s": 4.0, "length": 1.1}
    for bad, words in [
        ("runtime", "METRIC=RATIO"),
        ("runtime=0", "> 0"),
        ("runtime=x", "not a number"),
        ("turns=2", "not one of the chosen metrics"),
        ("success=2", "use --threshold"),
    ]:
        with pytest.raises(ReportError, match=words):
            parse_tolerances(bad, metrics)


def test_parse_thresholds():
    metrics = parse_metrics("length,success")
    assert parse_thresholds(None, metrics) == {"length": 0.0, "success": 0.0}
    assert parse_thresholds("0.5", metrics) == {"length": 0.5, "success": 0.5}
    assert parse_thresholds("0.5,success=0.1", metrics) == {"length": 0.5, "success": 0.1}
    with pytest.raises(ReportError):
        parse_thresholds("inf", metrics)


def test_the_shipped_regression_suite_is_small_and_pairs_the_two_colonies():
    from antbench.benchmarks.suite import load_suite

    suite = load_suite(REPO / "benchmarks" / "suites" / "regression.toml")
    assert suite.name == "regression"
    assert [(p.label, p.planner) for p in suite.planners] == [
        ("aco-classic", "aco-classic"), ("aco-modified", "aco-modified"),
    ]  # fmt: skip
    assert all(p.params == {} for p in suite.planners)  # the paper's defaults
    assert len(suite.seeds) >= 20
    assert {m.name for m in suite.maps} >= {"paper-style-20a", "paper-style-20b", "trap-20"}
    # small: 20x20 maps, and one 50x50 comb map where the classic colony often fails
    shapes = [m.grid.shape for m in suite.maps]
    assert shapes.count((20, 20)) == len(shapes) - 1 and shapes.count((50, 50)) == 1
    assert all(p.optimal_cost is not None for m in suite.maps for p in m.problems)


def test_path_metrics_of_a_failed_trial_never_pair(tmp_path):
    """The harness measures turns even on an invalid path; a failed trial still must not count."""
    import sqlite3

    db = write_store(tmp_path / "f.db", paired_trials(MAPS, range(20), candidate_fails=[0, 1]))
    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE trials SET valid = 0 WHERE success = 0")
        conn.execute(
            "INSERT OR REPLACE INTO trial_metrics SELECT trial_key, 'turns', 99 FROM trials "
            "WHERE success = 0"
        )
    results = load_results(db)
    turns = compare_labels(results, "aco-classic", "aco-modified", parse_metrics("turns,runtime"))
    rows = {(r.metric, r.map): r for r in turns.rows}
    assert rows[("turns", "open-10")].n_pairs == 18
    assert rows[("turns", "open-10")].difference == 0.0
    assert rows[("runtime_s", "open-10")].n_pairs == 20  # time counts for every trial


def test_identical_deterministic_pairs_no_longer_shrink_the_p_value(tmp_path):
    """Two deterministic planners on 7 problems run once per problem each, that one run standing
    for every seed of the suite. However many seeds there are, the evidence is 7 pairs: the
    pooled p-value stays the exact Wilcoxon minimum for n = 7 instead of shrinking with the
    seeds (counted per seed, 7 x 10 identical pairs gave p < 1e-10)."""
    maps = tuple(wall_map(f"wall-{i}") for i in range(7))
    pooled = {}
    for seeds in (1, 3, 10):
        stands_for = list(range(seeds))
        trials = [
            FixtureTrial(map=m, label=label, seed=0, seeds=stands_for, length=m.optimal_cost + d)
            for m in maps
            for label, d in (("astar", 0.0), ("other", 1.0))
        ]
        trials += [
            FixtureTrial(map=m, label="sampler", seed=s, length=m.optimal_cost + 0.5 + 0.01 * s)
            for m in maps
            for s in stands_for
        ]
        results = load_results(write_store(tmp_path / f"s{seeds}.db", trials))
        both = compare_labels(results, "astar", "other", parse_metrics("length"))
        assert both.n_pairs == 7
        assert all(r.n_pairs == 1 and r.pvalue == 1.0 for r in both.rows[:-1])
        pooled[seeds] = both.rows[-1].pvalue
        # a deterministic run pairs with each seed of a stochastic planner on its problem
        mixed = compare_labels(results, "astar", "sampler", parse_metrics("length"))
        assert all(r.n_pairs == seeds for r in mixed.rows[:-1])
        assert mixed.rows[-1].pvalue == pytest.approx(2 / 2**7)
    assert pooled[1] == pooled[3] == pooled[10] == pytest.approx(2 / 2**7)
    assert wilcoxon_signed_rank([1.0] * 70).pvalue < 1e-10
