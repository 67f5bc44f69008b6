"""Planner parameters declared once (`antbench.planners.parameters`): the declaration is the check,
the type, the kernel's code and the listing, for the built-in planners and a plugin's alike."""

from __future__ import annotations

import dataclasses
import pickle
from dataclasses import dataclass
from typing import ClassVar

import pytest

from antbench.maps.checks import Checker
from antbench.planners import registry
from antbench.planners.aco import (
    AntColonySystem,
    ClassicACO,
    ColonyPlanner,
    MaxMinACO,
    ModifiedACO,
    kernel,
)
from antbench.planners.api import Budget, Capabilities, Planner, Problem, Result, Status
from antbench.planners.errors import InvalidParameterError
from antbench.planners.parameters import check_names, param, parameters, targets, typed_values


@dataclass(frozen=True)
class Declared(Planner):
    """A planner with one parameter of every kind."""

    name: ClassVar[str] = "test-declared"
    capabilities: ClassVar[Capabilities] = Capabilities(stochastic=False)

    depth: int = param(3, "cells to look ahead", minimum=1, maximum=9)
    weight: float = param(1.0, "heuristic multiplier", above=0)
    order: str = param("row", "which cells go first", choices={"row": 0, "column": 1}, target="o")
    strict: bool = param(False, "refuse ties", target="s")
    limit: int | None = param(
        None, "expansions", type=int, minimum=1, none="no limit", none_code=-1
    )
    bounds: tuple[float, float] = param((0.2, 0.8), "two fractions", size=2, minimum=0, maximum=1)
    tag: str = param("x", "a label")
    plain: int = 7  # no declaration: a plugin's ordinary field

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return Result(Status.EXHAUSTED)


@dataclass(frozen=True)
class Deeper(Declared):
    """Only a new default: the declaration is inherited."""

    depth: int = 5
    order: str = "column"


def test_declared_values_are_checked_in_the_one_wording():
    cases = [
        ({"depth": 0}, "planner 'test-declared': depth = 0: must be a whole number in [1, 9]"),
        ({"depth": 2.0}, "depth = 2.0: must be a whole number in [1, 9]"),
        ({"weight": 0}, "weight = 0: must be a finite number > 0"),
        ({"order": "colum"}, "order = 'colum': must be 'row' or 'column'; did you mean 'column'?"),
        ({"strict": 1}, "strict = 1: must be true or false"),
        ({"limit": 0}, "limit = 0: must be a whole number >= 1"),
        ({"bounds": (0.5,)}, "bounds = (0.5,): must be 2 numbers in [0, 1]"),
        ({"tag": ""}, "tag = '': must be a non-empty string"),
    ]
    for given, words in cases:
        with pytest.raises(InvalidParameterError) as caught:
            Declared(**given)
        assert words in str(caught.value), (given, str(caught.value))
        key = next(iter(given))
        assert (caught.value.key, caught.value.value) == (key, given[key])


def test_values_are_stored_in_their_declared_type():
    made = Declared(depth=4, weight=2, bounds=[0, 1], limit=None)
    assert made.weight == 2.0 and isinstance(made.weight, float)
    assert made.bounds == (0.0, 1.0) and isinstance(made.bounds, tuple)
    hash(made)  # a list would not hash
    assert made.plain == 7 and Declared(plain="anything").plain == "anything"  # unchecked
    assert pickle.loads(pickle.dumps(made)) == made


def test_a_subclass_with_new_defaults_keeps_the_declarations():
    own = {p.name: p for p in parameters(Declared)}
    deeper = {p.name: p for p in parameters(Deeper)}
    assert list(deeper) == list(own)
    assert (deeper["depth"].default, deeper["order"].default) == (5, "column")
    for name in own:
        kept = dataclasses.replace(deeper[name], default=own[name].default)
        assert kept == own[name], name
    with pytest.raises(InvalidParameterError, match="depth = 10: must be a whole number in"):
        Deeper(depth=10)
    assert targets(Deeper()) == {"o": 1, "s": False}


def test_an_undeclared_field_is_listed_with_its_annotation_and_default():
    plain = {p.name: p for p in parameters(Declared)}["plain"]
    assert (plain.declared, plain.type_text, plain.default, plain.allowed) == (False, "int", 7, "")


def test_what_a_declaration_says_of_itself():
    specs = {p.name: p for p in parameters(Declared)}
    assert specs["depth"].allowed == "in [1, 9]"
    assert specs["weight"].allowed == "> 0"
    assert specs["order"].allowed == "'row' or 'column'"
    assert specs["limit"].allowed == ">= 1; None: no limit"
    assert specs["limit"].type_text == "int | None"
    assert specs["bounds"].type_text == "2 floats" and specs["bounds"].allowed == "each in [0, 1]"
    assert specs["order"].code("column") == 1 and specs["limit"].code(None) == -1
    row = specs["order"].describe()
    assert row["choices"] == ["row", "column"] and row["codes"] == {"row": 0, "column": 1}


def test_an_unknown_name_is_named_with_the_nearest_and_every_parameter():
    check_names(Declared, {"weight": 3, "plain": 1}, "planner 'x'")
    with pytest.raises(InvalidParameterError) as caught:
        check_names(Declared, {"wieght": 3}, "planner 'x'")
    message = str(caught.value)
    assert message.startswith("planner 'x': wieght = 3: unknown parameter; did you mean 'weight'?")
    assert "(allowed: depth, weight, order, strict, limit, bounds, tag, plain)" in message


def test_typed_values_are_what_the_planner_holds():
    given = {"weight": 3, "bounds": [0, 0.5], "depth": 2, "plain": [1], "other": 1}
    typed = typed_values(Declared, given)
    assert typed == {"weight": 3.0, "bounds": (0.0, 0.5), "depth": 2, "plain": [1], "other": 1}
    assert isinstance(typed["weight"], float)
    made = Declared(**{k: v for k, v in given.items() if k != "other"})
    assert {k: getattr(made, k) for k in ("weight", "bounds", "depth")} == {
        k: typed[k] for k in ("weight", "bounds", "depth")
    }
    assert typed_values(Declared, {"weight": "heavy"}) == {"weight": "heavy"}  # left to the check


def test_a_declaration_that_cannot_say_its_type_is_refused():
    with pytest.raises(TypeError, match="say the type"):
        param(None, "no type")
    with pytest.raises(TypeError, match="minimum/maximum"):
        param(1, "an int", above=0)


BUILT_IN = sorted(c.name for c in registry.discover() if c.distribution == "antbench")


@pytest.mark.parametrize("name", BUILT_IN)
def test_every_built_in_parameter_is_declared_with_a_meaning(name):
    cls = registry.load(name)
    assert cls.iteration, f"{name} says what one iteration is"
    for spec in parameters(cls):
        assert spec.declared and spec.meaning, f"{name}.{spec.name}"
        check = Checker(f"planner {name!r}", InvalidParameterError)
        assert spec.check(check, spec.default) == spec.default, f"{name}.{spec.name}"


def test_the_colonies_differ_only_in_defaults():
    base = [dataclasses.replace(p, default=None) for p in parameters(ColonyPlanner)]
    for cls in (ClassicACO, ModifiedACO, MaxMinACO, AntColonySystem):
        assert [dataclasses.replace(p, default=None) for p in parameters(cls)] == base


def test_deposit_codes_are_the_kernels():
    """The one place a choice meets the kernel's constant (kernel.py is not changed here)."""
    deposit = {p.name: p for p in parameters(ColonyPlanner)}["deposit"]
    codes = {
        "all": kernel.DEPOSIT_ALL,
        "iteration_best": kernel.DEPOSIT_ITERATION_BEST,
        "global_best": kernel.DEPOSIT_GLOBAL_BEST,
    }
    assert dict(deposit.codes) == codes and deposit.target == "deposit"


def test_the_colony_settings_fill_every_parameter_field_of_the_kernel():
    """The settings are exactly the kernel's KernelSettings; the engine builds the rest of the
    ColonyRun (the map's tables, the query, the outputs) from the map and the query."""
    settings = ModifiedACO().settings
    assert set(settings.kernel) == set(kernel.KernelSettings._fields)
    # hooks: the variants' hooks (antbench.planners.aco.hooks.build), all off for the built-ins
    assert kernel.ColonyRun._fields == ("tables", "settings", "query", "outputs", "hooks")
    # the types the compiled loop was compiled for (another type would compile it again)
    kinds = {
        bool: "backtrack mark staged stage_per_ant symmetric evaporate_all bounded "
        "tau0_nearest_neighbour use_turn gb_schedule",
        int: "ants max_backtrack mark_rule mark_lifetime deposit global_best_every reinit_after "
        "max_steps",
        float: "alpha keep q tau0 turn_weight_deposit turn_weight_best early_random late_greedy "
        "p_best q0 xi reinit_branching trail_smoothing",
    }
    typed = {name: kind for kind, names in kinds.items() for name in names.split()}
    other = ModifiedACO(alpha=2, max_steps=9, ants=3, mark_lifetime=2, turning_operator=None)
    for variant in (ClassicACO(), ModifiedACO(), MaxMinACO(), AntColonySystem(), other):
        found = {name: type(value) for name, value in variant.settings.kernel.items()}
        assert found == typed, variant
    assert (
        settings.kernel["backtrack"] is True and ClassicACO().settings.kernel["backtrack"] is False
    )


def test_the_colony_settings_are_made_once_with_the_planner():
    planner = ModifiedACO(alpha=2)
    assert planner.settings is planner.settings
    assert planner.settings.kernel["alpha"] == 2.0
    assert dataclasses.replace(planner, alpha=3).settings.kernel["alpha"] == 3.0
    copy = pickle.loads(pickle.dumps(planner))
    assert copy == planner and copy.settings == planner.settings
