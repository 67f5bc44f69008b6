"""The small error hierarchy of the planner side (after Gymnasium's): callers catch one base."""

from __future__ import annotations


class PlannerError(Exception):
    """Base of every planner-side error that a user should see as one clear line."""


class InvalidProblemError(PlannerError, ValueError):
    """A Problem or Budget that cannot be built: the message says which field and why."""


class InvalidParameterError(PlannerError, ValueError):
    """A planner hyperparameter has a bad value: the message names the field and the value."""


class UnknownPlannerError(PlannerError, LookupError):
    """No installed planner has this name; the message suggests the nearest and lists them all."""


class PluginImportError(PlannerError, ImportError):
    """A plugin's entry point failed to import; the message names its package and version."""


class DuplicatePlannerError(PlannerError):
    """Two installed packages register the same planner name; the message names both."""
