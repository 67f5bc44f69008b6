"""OMPL's process-wide knobs in one place: the lazy import, the console log and the seed.

Imported by `antbench.planners.ompl_planners` at module level, so nothing here imports `ompl` at
import time: a platform without the wheel still loads every other planner.
"""

from __future__ import annotations

import os
from types import ModuleType

from antbench.maps.checks import Checker
from antbench.planners.errors import InvalidParameterError

INSTALL_HINT = "pip install ompl"
LOG_ENV = "ANTBENCH_OMPL_LOG"
_LOG_LEVELS = {
    "none": "LOG_NONE",
    "error": "LOG_ERROR",
    "warn": "LOG_WARN",
    "info": "LOG_INFO",
    "debug": "LOG_DEBUG",
}
_SEED_MODULUS = 2**32 - 1  # OMPL takes a nonzero 32-bit seed


class OMPLUnavailableError(ImportError):
    """The `ompl` wheel cannot be imported here; the message says what to install."""


def load_ompl() -> tuple[ModuleType, ModuleType, ModuleType]:
    """(ompl.base, ompl.geometric, ompl.util), imported on first use, with the log set up."""
    try:
        from ompl import base, geometric, util
    except Exception as error:  # ImportError, or a broken native library (OSError)
        raise OMPLUnavailableError(
            f"the OMPL planners need the `ompl` package ({INSTALL_HINT}); importing it failed: "
            f"{type(error).__name__}: {error}"
        ) from error
    configure_log(util)
    return base, geometric, util


def log_level_name() -> str:
    """The OMPL log level asked for through $ANTBENCH_OMPL_LOG (default: none)."""
    wanted = os.environ.get(LOG_ENV, "none").strip().lower() or "none"
    return Checker("environment", InvalidParameterError).choice(
        f"${LOG_ENV}", wanted, tuple(_LOG_LEVELS)
    )


def configure_log(util: ModuleType) -> None:
    """Silence OMPL's console (it logs at DEBUG by default) unless $ANTBENCH_OMPL_LOG asks."""
    util.setLogLevel(getattr(util, _LOG_LEVELS[log_level_name()]))


def ompl_seed(seed: int) -> int:
    """Our integer seed mapped onto OMPL's nonzero 32-bit seed: seed + 1, one to one over the
    seed rule's range 0..SEED_MAX (antbench.maps.checks), which the adapter checks first."""
    return int(seed) % _SEED_MODULUS + 1


def seed_ompl(util: ModuleType, seed: int) -> None:
    """Reseed OMPL's process-wide generator; everything built after this draws from it."""
    util.RNG.setSeed(ompl_seed(seed))
