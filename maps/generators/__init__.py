"""Seeded, reproducible map generators, called by name: `generate("random", height=..., ...)`.

Every generator is `fn(*, height, width, seed, **params) -> LoadedMap` with the default start and
goal set (free and connected) and the family set; the same arguments give the same map.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

from antbench.maps.checks import Checker, unknown_name
from antbench.maps.errors import MapError
from antbench.maps.generators.comb_trap import comb_trap
from antbench.maps.generators.maze import dead_end_maze
from antbench.maps.generators.random_obstacles import random_obstacles
from antbench.maps.generators.rooms import rooms
from antbench.maps.generators.spiral_trap import spiral_trap
from antbench.maps.generators.traps import concave_traps, nested_traps
from antbench.maps.generators.u_trap import u_trap
from antbench.maps.loaded import LoadedMap

Generator = Callable[..., LoadedMap]

GENERATORS: dict[str, Generator] = {
    "random": random_obstacles,
    "concave-traps": concave_traps,
    "nested-traps": nested_traps,
    "u-trap": u_trap,
    "comb-trap": comb_trap,
    "spiral-trap": spiral_trap,
    "dead-end-maze": dead_end_maze,
    "rooms": rooms,
}

REQUIRED = ("height", "width", "seed")


def parameters(name: str) -> dict[str, Any]:
    """The generator's optional parameters and their defaults (height, width, seed not included)."""
    signature = inspect.signature(_generator(name))
    return {
        key: param.default
        for key, param in signature.parameters.items()
        if key not in REQUIRED and param.default is not inspect.Parameter.empty
    }


def describe(name: str) -> str:
    """The first line of the generator's docstring and its parameters with defaults."""
    fn = _generator(name)
    summary = (inspect.getdoc(fn) or "").splitlines()[0]
    params = ", ".join(f"{key}={value!r}" for key, value in parameters(name).items())
    return f"{summary} Parameters: {params}" if params else summary


def _generator(name: str) -> Generator:
    try:
        return GENERATORS[name]
    except KeyError:
        raise MapError(
            unknown_name("map generator", name, list(GENERATORS), "generators")
        ) from None


def generate(name: str, **params: Any) -> LoadedMap:
    """Run generator `name`; an unknown generator or parameter is named with what exists."""
    fn = _generator(name)
    missing = [key for key in REQUIRED if key not in params]
    if missing:
        raise MapError(f"generator {name!r} needs {', '.join(missing)}")
    known = [*REQUIRED, *parameters(name)]
    Checker(f"generator {name!r}", MapError).known_keys(params, known, what="parameter")
    return fn(**params)


__all__ = [
    "GENERATORS",
    "comb_trap",
    "concave_traps",
    "dead_end_maze",
    "describe",
    "generate",
    "nested_traps",
    "parameters",
    "random_obstacles",
    "rooms",
    "spiral_trap",
    "u_trap",
]
