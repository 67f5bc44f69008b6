"""Errors of the report and compare commands: bad input, reported as one line by the CLI."""

from __future__ import annotations


class ReportError(Exception):
    """A results file or a request that cannot be reported on: the message names what and why."""
