"""Which metrics `compare` can test, without the statistics behind it: `compare --help` lists them
at start-up, before numpy or scipy is imported (tests/test_startup_imports.py).

The defaults come from the catalogue's declarations (`headline`), never from a list of names here:
the report's paired tables test success and every headline metric (length, turns, runtime), and
`antbench compare` success and the headline metrics measured on the path (length, turns), which
no machine's speed moves. A suite's `[report] metrics` replaces both for its store.
"""

from __future__ import annotations

from antbench.results.catalogue import Catalogue, Metric, catalogue

# Success is the trial's outcome, not a catalogue metric: paired by McNemar's exact test.
SUCCESS = Metric(
    "success", "Success", "", "success rate (McNemar)", better="higher", over="all", paired=True
)


def comparable(metrics: Catalogue | None = None) -> list[Metric]:
    """Success and every metric the catalogue marks `paired` (the installed one by default)."""
    return [SUCCESS, *(metrics if metrics is not None else catalogue()).where(paired=True)]


def headline_metrics(metrics: Catalogue | None = None, *, path_only: bool = False) -> list[str]:
    """Success and the metrics the catalogue marks `headline` (with `path_only`, those over
    successful trials only: the path metrics)."""
    known = metrics if metrics is not None else catalogue()
    chosen = [m for m in known.where(headline=True) if not path_only or m.successful_only]
    return [SUCCESS.name, *(m.name for m in chosen)]


def default_metrics(metrics: Catalogue | None = None) -> list[str]:
    """`antbench compare`'s metrics when neither `--metric` nor the suite names any."""
    return headline_metrics(metrics, path_only=True)
