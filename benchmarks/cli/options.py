"""What every verb's options share: value types for argparse and the exit-status epilog.

The types check a value where argparse reads it, so `--help`, the usage line and the error
(`antbench plan: error: argument --seed: must be a whole number >= 0, got '1.5'`) come from one
place, and `run(args)` receives numbers, never text to check again. The rules are
`antbench.maps.checks.Checker`'s, imported only when a value is read: building the parser must
stay light (`antbench VERB --help` imports no numpy).
"""

from __future__ import annotations

import argparse
import textwrap
from collections.abc import Callable, Mapping
from typing import Any

# Exit statuses that every verb can end with (`antbench.benchmarks.cli.main`).
COMMON_EXIT_STATUS: dict[int, str] = {
    130: "interrupted (Ctrl-C)",
    141: "the reader of the output went away (a closed pipe)",
}


def whole_number(minimum: int | None = None) -> Callable[[str], int]:
    """An argparse type: an integer, at least `minimum`."""

    def parse(text: str) -> int:
        return _checked(text, int, lambda check, value: check.integer("", value, minimum=minimum))

    return parse


def positive_seconds(text: str) -> float:
    """An argparse type: a finite number of seconds > 0."""
    return _checked(text, float, lambda check, value: check.number("", value, above=0))


def _checked(text: str, convert: Callable[[str], Any], rule: Callable[[Any, Any], Any]) -> Any:
    """`rule(checker, value)` on the converted text; its problem becomes argparse's error."""
    from antbench.maps.checks import BadValue, Checker

    try:
        value = convert(text)
    except ValueError:
        value = text
    try:
        return rule(Checker(None, BadValue), value)
    except BadValue as error:
        raise argparse.ArgumentTypeError(f"{error.problem}, got {text!r}") from None


def SEED(text: str) -> int:
    """An argparse type: a random seed, by the one rule of every seed (`Checker.seed`)."""
    return _checked(text, int, lambda check, value: check.seed("", value))


def exit_statuses(own: Mapping[int, str]) -> dict[int, str]:
    """A verb's exit statuses: its own, then the common ones it does not word itself."""
    return {**own, **{code: text for code, text in COMMON_EXIT_STATUS.items() if code not in own}}


def describe_exit_status(parser: argparse.ArgumentParser, own: Mapping[int, str]) -> None:
    """End the verb's `--help` with its exit statuses (docs/cli.md lists the same).

    The epilog is a table, so it is formatted raw; the description (set before this call) is
    wrapped here instead.
    """
    if parser.description:
        parser.description = textwrap.fill(parser.description, width=78)
    lines = [
        textwrap.fill(text, width=78, initial_indent=f"  {code:<4} ", subsequent_indent=" " * 7)
        for code, text in exit_statuses(own).items()
    ]
    parser.epilog = "exit status:\n" + "\n".join(lines)
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
