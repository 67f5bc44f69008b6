"""Which mechanisms carry each claim: read from the suite's `[report.attribution]`, judged by the
claims' rule, said in sentences the summary checker holds to attribution.csv; the suite reader
refuses a declaration that names what the suite does not have; the shipped attribution suites
declare every label they run."""

from __future__ import annotations

import csv
import tomllib
from pathlib import Path

import pytest
from report_fixtures import open_map, paired_trials, wall_map, write_store
from summary_check import check_summary

from antbench.benchmarks.errors import SuiteError
from antbench.benchmarks.suite import parse_suite
from antbench.report.build import build_report

SUITES = Path(__file__).resolve().parents[1] / "benchmarks" / "suites"
HELPS = "helpful switch"
HURTS = "harmful switch"
IDLE = "idle switch"
READING = "a reading of ours: the paper says otherwise"
ATTRIBUTION = {
    "labels": [
        {"label": "helps", "base": "aco-classic", "adds": HELPS},
        {"label": "hurts", "base": "aco-classic", "adds": HURTS},
        {"label": "idle", "base": "aco-classic", "adds": IDLE},
        # removing the helpful switch from the candidate makes it longer: it carries there too
        {"label": "without", "base": "aco-modified", "removes": HELPS},
    ],
    "readings": {HELPS: READING},
    "against": {"helps": "Ant System with the helpful switch"},
}


def _store(tmp_path: Path) -> Path:
    maps = [wall_map(f"trap-{n}", "trap", n) for n in (12, 13, 14)]
    maps += [open_map(f"open-{n}", "random", n) for n in (10, 11, 12)]
    extra = {
        "helps": {"params": {"alpha": 2.0}, "length": -4.0},
        "hurts": {"params": {"alpha": 3.0}, "length": 4.0},
        "idle": {"params": {"alpha": 4.0}, "length": 0.0},
        "without": {"params": {"alpha": 5.0}, "length": 0.0},
    }
    trials = paired_trials(maps, range(10), length_shift=-3.0, extra_labels=extra)
    return write_store(tmp_path / "r.db", trials, report={"attribution": ATTRIBUTION})


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("attribution")
    db = _store(folder)
    out = folder / "out"
    build_report(db, out, workers=1)
    return db, out


def _rows(out: Path, name: str) -> list[dict[str, str]]:
    with (out / "tables" / name).open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_each_mechanism_is_credited_by_its_pairs(report):
    _, out = report
    rows = [r for r in _rows(out, "attribution.csv") if r["claim"] == "shorter paths"]
    standing = {r["mechanism"]: r["standing"] for r in rows}
    assert standing == {HELPS: "carries", HURTS: "works against", IDLE: "no effect shown"}
    helps = [r for r in rows if r["mechanism"] == HELPS]
    # the side with the mechanism minus the side without, on every one of the 6 maps
    assert [(r["way"], r["baseline_label"], r["candidate_label"]) for r in helps] == [
        ("adds", "aco-classic", "helps"),
        ("removes", "without", "aco-modified"),
    ]
    assert [float(r["difference"]) for r in helps] == [-4.0, -3.0]
    assert all(r["n_problems"] == "6" and float(r["p_holm"]) < 0.05 for r in helps)


def test_the_sentences_agree_with_the_tables_and_name_the_reading(report):
    db, out = report
    checked = check_summary(out, db)
    assert ("shorter paths", HELPS, "carries", 2) in checked.attributions
    assert ("shorter paths", HURTS, "works against", 1) in checked.attributions
    text = (out / "report.md").read_text()
    claim = next(line for line in text.splitlines() if "claim: shorter paths:**" in line)
    assert f"the mechanisms that carry it: {HELPS} (a reading of ours)" in claim
    assert f"works against it: {HURTS}" in claim
    said = next(line for line in text.splitlines() if "carry it: shorter paths:**" in line)
    assert f"Carried by: {HELPS} ({READING}; added to aco-classic: length −4" in said


def test_the_claims_are_judged_against_the_declared_baselines_too(report):
    _, out = report
    rows = _rows(out, "claims.csv")
    against = [r for r in rows if r["tested_as"] == "against helps"]
    assert {r["claim"] for r in against} == {
        "shorter paths", "fewer turns", "escape from concave traps", "faster convergence",
    }  # fmt: skip
    shorter = next(r for r in against if r["claim"] == "shorter paths")
    # the candidate is 3 cells shorter than Ant System, the 'helps' label 4: not supported
    assert shorter["baseline_label"] == "helps" and float(shorter["difference"]) == 1.0
    assert shorter["verdict"] == "not supported"
    assert shorter["credit"] == "the baseline is Ant System with the helpful switch"


def test_a_report_without_the_declaration_has_no_attribution(tmp_path):
    trials = paired_trials([wall_map("trap-12", "trap", 12)], range(10), length_shift=-3.0)
    db = write_store(tmp_path / "r.db", trials)
    build_report(db, tmp_path / "out", workers=1)
    assert not (tmp_path / "out" / "tables" / "attribution.csv").exists()
    assert "Which mechanisms carry" not in (tmp_path / "out" / "report.md").read_text()


SUITE = """
name = "s"
seeds = 2
[[maps]]
preset = "paper-style-20a"
[[planners]]
planner = "aco-classic"
[[planners]]
planner = "aco-classic"
label = "stepping"
params = {{ dead_end = "backtrack" }}
[report.attribution]
{body}
"""


@pytest.mark.parametrize(
    "body, wording",
    [
        ('labels = [{ label = "steping", base = "aco-classic", adds = "x" }]',
         "report.attribution.labels[0].label = 'steping': unknown planner label 'steping'; "
         "did you mean 'stepping'?"),
        ('labels = [{ label = "stepping", base = "aco-classic", adds = "x", removes = "y" }]',
         "must name exactly one of 'adds' or 'removes'"),
        ('labels = [{ label = "stepping", base = "stepping", adds = "x" }]',
         "report.attribution.labels[0].base = 'stepping': is the row's own label"),
        ('labels = [{ label = "stepping", base = "aco-classic", adds = "x" }]\n'
         'readings = { y = "ours" }', "unknown mechanism 'y'"),
        ('labels = [{ label = "stepping", base = "aco-classic", adds = "x" }]\n'
         'against = { nobody = "ours" }', "unknown planner label 'nobody'"),
        ("labels = []", "report.attribution.labels = []: must be a non-empty list of tables"),
        ('label = "stepping"', "report.attribution.label = 'stepping': unknown key"),
    ],
)  # fmt: skip
def test_a_bad_declaration_is_named(tmp_path, body, wording):
    path = tmp_path / "s.toml"
    path.write_text(SUITE.format(body=body))
    with pytest.raises(SuiteError) as error:
        parse_suite(path.read_text(), path=path)
    assert wording in str(error.value) and str(path) in str(error.value)


@pytest.mark.parametrize("name", ["aco-attribution", "aco-attribution-ci", "default"])
def test_the_shipped_suites_declare_what_they_run(name):
    """Every label the attribution suites run but their two bases is declared once; each
    declared row's base is the colony it changes; the suites read."""
    path = SUITES / f"{name}.toml"
    suite = parse_suite(path.read_text(), path=path)
    text = tomllib.loads(path.read_text())
    declared = text["report"]["attribution"]
    rows = declared["labels"]
    labels = [entry.label for entry in suite.planners]
    bases = {row["base"] for row in rows}
    assert bases <= {"aco-classic", "aco-modified"}
    if name != "default":
        assert sorted(row["label"] for row in rows) == sorted(set(labels) - bases)
    assert all(row["label"] in labels for row in rows)
    mechanisms = {row.get("adds") or row.get("removes") for row in rows}
    assert set(declared.get("readings", {})) <= mechanisms
    assert set(declared["against"]) <= set(labels)
    assert suite.report.stored()["attribution"]["labels"] == rows
