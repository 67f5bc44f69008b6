"""Errors of the report and compare commands: bad input, reported as one line by the CLI."""

from __future__ import annotations

from collections.abc import Sequence

from antbench.maps.checks import unknown_name


class ReportError(Exception):
    """A results file or a request that cannot be reported on: the message names what and why."""


def unknown_label(where: str, label: str, labels: Sequence[str], listed: str = "") -> ReportError:
    """A planner label the store does not hold, in the one wording of an unknown name:
    "WHERE: unknown planner label 'x'; did you mean 'y'? (planner labels: a, b)"."""
    return ReportError(f"{where}: {unknown_name('planner label', label, labels, listed or None)}")
