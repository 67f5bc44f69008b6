"""The one value checker and "did you mean" helper: one wording, the parts kept, nothing heavy."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys

import numpy as np
import pytest

from antbench.benchmarks.errors import SuiteError
from antbench.maps.checks import BadValue, Checker, did_you_mean, unknown_name
from antbench.maps.errors import MapError
from antbench.planners.aco import ModifiedACO
from antbench.planners.api import Budget
from antbench.planners.errors import InvalidParameterError, InvalidProblemError
from antbench.planners.ompl_planners import RRTStar

CHECK = Checker("origin", MapError)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: CHECK.integer("n", 2.5), "origin: n = 2.5: must be a whole number"),
        (
            lambda: CHECK.integer("n", True, minimum=0),
            "origin: n = True: must be a whole number >= 0",
        ),
        (
            lambda: CHECK.integer("n", 11, minimum=1, maximum=10),
            "n = 11: must be a whole number in [1, 10]",
        ),
        (lambda: CHECK.number("x", 0, above=0), "origin: x = 0: must be a finite number > 0"),
        (lambda: CHECK.number("x", float("nan")), "x = nan: must be a finite number"),
        (lambda: CHECK.number("x", 1.0, minimum=0, below=1), "x = 1.0: must be a number in [0, 1)"),
        (lambda: CHECK.number("x", "1"), "x = '1': must be a finite number"),
        (lambda: CHECK.numbers("v", [1, 2], 3), "v = [1, 2]: must be 3 finite numbers"),
        (lambda: CHECK.numbers("v", "ab", 2), "v = 'ab': must be 2 finite numbers"),
        (lambda: CHECK.numbers("v", (0, 1), 2, above=0, maximum=1), "must be 2 numbers in (0, 1]"),
        (lambda: CHECK.flag("f", 1), "origin: f = 1: must be true or false"),
        (
            lambda: CHECK.choice("c", "stuk", ("stuck", "dead_end")),
            "c = 'stuk': must be 'stuck' or 'dead_end'; did you mean 'stuck'?",
        ),
        (lambda: CHECK.choice("c", True, (1, 4)), "c = True: must be 1 or 4"),
        (lambda: CHECK.choice("c", "x", ("a", "b", "c")), "c = 'x': must be one of 'a', 'b', 'c'"),
        (lambda: CHECK.text("t", ""), "origin: t = '': must be a non-empty string"),
        (
            lambda: CHECK.known_keys({"seedz": 3}, ("seeds", "name"), "top."),
            "top.seedz = 3: unknown key; did you mean 'seeds'? (allowed: seeds, name)",
        ),
    ],
)
def test_one_wording_origin_key_value_problem(call, message):
    with pytest.raises(MapError) as caught:
        call()
    assert message in str(caught.value)


def test_values_that_pass_come_back_converted():
    assert CHECK.integer("n", np.int64(3), minimum=1) == 3
    assert CHECK.number("x", np.float32(0.5), minimum=0, maximum=1) == 0.5
    assert CHECK.numbers("v", np.array([1, 0.5]), 2, above=0) == (1.0, 0.5)
    assert CHECK.choice("c", 8, (4, 8)) == 8
    CHECK.known_keys({"seeds": 1}, ("seeds",))


def test_the_error_keeps_its_parts_and_pickles():
    error = Checker("planner 'x'", InvalidParameterError).fail("alpha", -1, "must be >= 0")
    assert isinstance(error, InvalidParameterError) and isinstance(error, ValueError)
    copy = pickle.loads(pickle.dumps(error))
    assert (copy.origin, copy.key, copy.value, copy.problem) == (
        "planner 'x'",
        "alpha",
        -1,
        "must be >= 0",
    )
    assert str(copy) == "planner 'x': alpha = -1: must be >= 0"
    plain = InvalidParameterError("a plugin's own words")  # still allowed, just not relocatable
    assert plain.key is None and str(plain) == "a plugin's own words"


def test_did_you_mean_has_one_wording():
    assert did_you_mean("astr", ["astar", "rrtstar", "bitstar"]) == "; did you mean 'astar'?"
    assert did_you_mean("zzz", ["astar"]) == ""
    assert unknown_name("preset", "maze100", ["maze-100", "paper-style-20a"]) == (
        "unknown preset 'maze100'; did you mean 'maze-100'? (presets: maze-100, paper-style-20a)"
    )


@pytest.mark.parametrize(
    ("make", "error", "words"),
    [
        (
            lambda: ModifiedACO(alpha=-1.0),
            InvalidParameterError,
            "'aco-modified': alpha = -1.0: must be a finite number >= 0",
        ),
        (
            lambda: ModifiedACO(mark_rule="stuk"),
            InvalidParameterError,
            "mark_rule = 'stuk': must be one of 'stuck', 'dead_end', 'pocket'; did you mean",
        ),
        (
            lambda: RRTStar(goal_bias=1.5),
            InvalidParameterError,
            "planner 'rrtstar': goal_bias = 1.5: must be a number in [0, 1]",
        ),
        (
            lambda: Budget(iterations=0),
            InvalidProblemError,
            "budget: iterations = 0: must be a whole number >= 1",
        ),
        (
            lambda: Budget(seconds=-1),
            InvalidProblemError,
            "budget: seconds = -1: must be a finite number > 0",
        ),
    ],
)
def test_every_layer_words_a_bad_value_the_same(make, error, words):
    with pytest.raises(error) as caught:
        make()
    assert words in str(caught.value)
    assert isinstance(caught.value, BadValue) and caught.value.key is not None


def test_a_suite_error_is_a_bad_value_with_its_file():
    error = SuiteError.of("s.toml", "seeds", "x", "must be a whole number")
    assert str(error) == "s.toml: seeds = 'x': must be a whole number"
    assert error.path == "s.toml" and error.key == "seeds"


def test_the_helpers_import_nothing_heavy():
    script = (
        "import sys, json\nimport antbench.planners, antbench.maps.checks, antbench.maps\n"
        "print(json.dumps(sorted(sys.modules)))"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    )
    loaded = set(json.loads(done.stdout))
    for heavy in ("numba", "scipy", "ompl", "matplotlib", "networkx"):
        assert heavy not in loaded, heavy
