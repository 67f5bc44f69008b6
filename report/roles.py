"""Who plays which part in a report, from what the store declares and what the suite asked for.

Nothing here knows a planner by name. Each label's planner family and standing come from the
planner's class (`Planner.family`, `Planner.standing`), stored when the run began
(`run_labels`, read by `antbench.results.labels`); the suite's `[report]` table (stored with the
run) may name the baseline, the pairs to compare and the metrics to test. From those:

- the **baseline**: `--baseline`, else the suite's `[report] baseline`, else the first pair of
  its `[report] compare`, else the suite's first label;
- the **pairs** of the paired tables: the suite's `[report] compare` when it names any (and no
  `--baseline` is given); else the baseline against every other label, then every "reference"
  or "standard" label that is not the baseline against each "candidate" label of its family (so
  that a candidate is measured against every standard method of its kind);
- the **claims pair** (the paper's claims, `antbench.report.paper_claims`): a "reference" label
  and a "candidate" label of one family, each the first in suite order among those that run with
  their planner's defaults, else the first;
- the **metrics** the paired tables test: the suite's `[report] metrics`, else success and the
  catalogue's headline metrics.

A store written before `run_labels` existed falls back to the installed planner classes of the
stored planner names (a planner not installed has no family and no standing).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from antbench.report.comparable import SUCCESS, headline_metrics
from antbench.report.suite_labels import SuiteLabels, suite_labels
from antbench.results.catalogue import Catalogue, Metric
from antbench.results.labels import installed_class_facts
from antbench.results.reader import Results

STANDARD = ("reference", "standard")  # the standings a candidate is measured against


@dataclass(frozen=True)
class Roles:
    """The labels of one store (or part of it) and what the report does with them."""

    labels: SuiteLabels
    family: Mapping[str, str]  # label -> planner family (the planner's name when it has none)
    standing: Mapping[str, str]  # label -> "candidate", "reference", "standard" or ""
    declared: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # label -> its metrics
    settings: Mapping[str, Any] = field(default_factory=dict)  # the suite's `[report]`

    @property
    def order(self) -> tuple[str, ...]:
        return self.labels.order

    @property
    def defaults(self) -> frozenset[str]:
        return self.labels.defaults

    def check(self, label: str, what: str) -> str:
        return self.labels.check(label, what)

    def baseline(self) -> str:
        """The suite's baseline (`[report] baseline`, else its first pair's), else its first
        label."""
        named = self.settings.get("baseline")
        if named in self.order:
            return named
        pairs = self.suite_pairs()
        return pairs[0][0] if pairs else self.labels.first

    def suite_pairs(self) -> list[tuple[str, str]]:
        """The `[report] compare` pairs whose labels this store (or selection) holds."""
        out = []
        for pair in self.settings.get("compare") or ():
            if len(pair) == 2 and all(label in self.order for label in pair):
                out.append((str(pair[0]), str(pair[1])))
        return out

    def pairs(self, baseline: str, *, given: bool = False) -> list[tuple[str, str]]:
        """(baseline, candidate) of every paired comparison of the report; `given` says the
        baseline came from the command line, which sets the suite's own pairs aside."""
        if not given and self.suite_pairs():
            return self.suite_pairs()
        labels = sorted(self.order)
        pairs = [(baseline, label) for label in labels if label != baseline]
        for base in labels:
            if base == baseline or self.standing.get(base) not in STANDARD:
                continue
            for label in labels:
                if self._candidate_of(label, base) and (base, label) not in pairs:
                    pairs.append((base, label))
        return pairs

    def summary_pairs(
        self, pairs: Sequence[tuple[str, str]], *, given: bool = False
    ) -> list[tuple[str, str]]:
        """The comparisons the summary's sentences speak of, among `pairs`: the suite's own
        `[report] compare` pairs when it names any (and no `--baseline` set them aside); else
        each "reference" or "standard" label against each "candidate" of its family (the modified
        colony against the classic one); else every pair."""
        if not given and self.suite_pairs():
            return [pair for pair in self.suite_pairs() if pair in pairs]
        standing = [
            (base, cand)
            for base, cand in pairs
            if self.standing.get(base) in STANDARD and self._candidate_of(cand, base)
        ]
        standing.sort(key=lambda pair: self.standing.get(pair[0]) != "reference")
        return standing or list(pairs)

    def _candidate_of(self, label: str, base: str) -> bool:
        return self.standing.get(label) == "candidate" and self.family[label] == self.family[base]

    def claims_pair(self) -> tuple[str, str] | None:
        """(reference, candidate) of one family for the paper's claims, or None."""
        for reference in self.preferred("reference"):
            for candidate in self.preferred("candidate"):
                if self.family[candidate] == self.family[reference]:
                    return reference, candidate
        return None

    def preferred(self, standing: str) -> list[str]:
        """The labels of a standing in suite order, those with their planner's defaults first."""
        found = [label for label in self.order if self.standing.get(label) == standing]
        return sorted(found, key=lambda label: label not in self.defaults)

    def compare_pair(self) -> tuple[str, str] | None:
        """What `antbench compare` pairs when not told: the suite's first pair, else the claims
        pair."""
        pairs = self.suite_pairs()
        return pairs[0] if pairs else self.claims_pair()

    def metrics(self, known: Catalogue) -> list[str]:
        """The paired tables' metrics: the suite's `[report] metrics` the store knows, else
        success and the headline metrics."""
        named = [
            name
            for name in self.settings.get("metrics") or ()
            if name == SUCCESS.name or name in known
        ]
        return named or headline_metrics(known)

    def extra_baselines_note(self, pairs: Sequence[tuple[str, str]], baseline: str) -> str:
        """What the page says of pairs whose baseline is not the report's, or ""."""
        others = [pair for pair in pairs if pair[0] != baseline]
        if not others:
            return ""
        if self.suite_pairs() and list(pairs) == self.suite_pairs():
            return 'Rows read "planner vs baseline".'
        bases = list(dict.fromkeys(base for base, _ in others))
        candidates = list(dict.fromkeys(candidate for _, candidate in others))
        families = list(dict.fromkeys(self.family[base] for base in bases))
        return (
            f"The other standard {' and '.join(families)} planners in the store "
            f"({', '.join(bases)}) are baselines too, for each candidate label of their family "
            f'({", ".join(candidates)}): those rows read "planner vs baseline".'
        )


def headline_path_metrics(known: Catalogue) -> list[Metric]:
    """The headline metrics measured on the path (length, turns): the ablation's panels."""
    return [m for m in known.where(headline=True) if m.successful_only]


def report_roles(results: Results) -> Roles:
    """The roles of a store's labels (see the module's docstring)."""
    labels = suite_labels(results)
    names = results.planner_names()
    facts: dict[str, tuple[str, str, tuple[str, ...]]] = {}
    for record in results.label_records:  # runs in order: the latest declaration stands
        if names.get(record.label) == record.planner_name:
            facts[record.label] = (record.family, record.standing, record.metrics)
    for label in labels.order:
        if label not in facts:  # a store written before `run_labels`
            facts[label] = installed_class_facts(names[label])
    settings: dict[str, Any] = {}
    for run in sorted(results.runs, key=lambda r: r.run_id):  # a later run's keys stand
        settings.update(run.report)
    return Roles(
        labels,
        family={label: f[0] or names[label] for label, f in facts.items()},
        standing={label: f[1] for label, f in facts.items()},
        declared={label: f[2] for label, f in facts.items()},
        settings=settings,
    )
