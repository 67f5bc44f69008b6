"""Reads a written report as a reader would and checks every sentence of its summary against its
tables: each comparison's direction and n against the rows of `comparisons.csv`, each claim's
verdict and counts against `claims.csv`, the verdict table's marks and numbers against
`by_family.csv`. It parses the text; it does not ask the report's code what the text meant.

`check_summary(out_dir, db)` returns what it checked (clauses, claims, verdict rows) and raises
AssertionError at the first sentence that does not agree with its table.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from antbench.results.reader import load_results

ALL_MAPS = "(all maps)"
DIRECTIONS = {"better": "better", "WORSE": "worse", "-": "no detectable difference"}
BULLET = re.compile(r"^- \*\*(?P<question>.+?):\*\* (?P<text>.*) \(\[evidence\]\(#[a-z0-9-]+\)\)$")
TOO_FEW_LEAD = re.compile(
    r"^too few (?P<unit>problems|pairs) to test (?:over|on its one map over) (?P<n>\d+) "
    r"(?:problems?|pairs?) \(its p cannot fall below (?P<floor>[0-9.e-]+)\)$"
)
TESTABLE = re.compile(
    r"^(?P<metric>.+?) (?P<dir>better|worse|no detectable difference) "
    r"(?P<where>over (?P<n>\d+) problems?|on its one map over (?P<pairs>\d+) pairs?) "
    r"\((?P<numbers>[^()]*)\)(?:, (?P<tally>.+))?$"
)
PER_MAP = re.compile(r"^(?P<metric>.+?) (?P<tally>(?:worse|better) on .+|no detectable .+)$")
TALLY = re.compile(
    r"(?P<dir>worse|better) on (?P<k>\d+) of (?P<total>\d+) maps?(?: \(Holm p (?P<ps>[^)]+)\))?"
)
NONE_OF = re.compile(r"^no detectable difference on any of (?P<total>\d+) maps?$")


@dataclass
class Checked:
    clauses: list[tuple[str, str, str, str]] = field(default_factory=list)  # pair, metric, dir, n
    claims: list[tuple[str, str]] = field(default_factory=list)
    verdict_rows: int = 0


def _csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def pvalue_text(p: float) -> str:
    """The rounding the report's text promises (docs/report.md): two significant digits."""
    return "< 0.001" if p < 0.001 else f"{p:.2g}"


def _summary(text: str) -> str:
    return text[text.index("## Summary\n") : text.index("## Tables\n")]


def _unescape(text: str) -> str:
    return re.sub(r"\\(.)", r"\1", text)


def _split_clauses(text: str) -> list[str]:
    """A sentence's metric clauses: split at '; ', a '; per map, ...' staying with its clause."""
    out: list[str] = []
    for piece in text.removesuffix(".").split("; "):
        if piece.startswith("per map, ") and out:
            out[-1] += "; " + piece
        else:
            out.append(piece)
    return out


def _metric_names(db: Path) -> dict[str, str]:
    """The name a sentence gives a metric -> its key ('absolute length' is the length)."""
    names = {m.label.lower(): m.name for m in load_results(db).metrics.values()}
    names |= {f"absolute {label}": name for label, name in list(names.items())}
    return names | {"success": "success"}


def _check_tally(tally: str, maps: list[dict[str, str]], where: str) -> None:
    tested = [r for r in maps if int(r["n_pairs"]) > 0]
    none = NONE_OF.match(tally)
    if none:
        assert int(none["total"]) == len(tested), where
        assert all(r["verdict"] == "-" for r in tested), where
        return
    parts = list(TALLY.finditer(tally))
    assert parts, f"{where}: no tally in {tally!r}"
    found = {"better": 0, "worse": 0}
    for part in parts:
        direction = part["dir"]
        rows = [r for r in tested if DIRECTIONS[r["verdict"]] == direction]
        assert int(part["k"]) == len(rows), f"{where}: {part[0]!r} but {len(rows)} rows"
        assert int(part["total"]) == len(tested), f"{where}: {part[0]!r} of {len(tested)} maps"
        if part["ps"]:
            shown = re.split(r", | and ", part["ps"])
            assert shown == [pvalue_text(float(r["p_holm"])) for r in rows], where
        found[direction] = len(rows)
    for direction in ("better", "worse"):
        rows = [r for r in tested if DIRECTIONS[r["verdict"]] == direction]
        assert found[direction] == len(rows), f"{where}: {direction} maps {len(rows)} not said"


def _check_comparison(
    pair: str, text: str, rows: list[dict[str, str]], names: dict[str, str], alpha: float
) -> list[tuple[str, str, str, str]]:
    candidate, baseline = pair.split(" against ")
    mine = [
        r for r in rows if r["candidate_label"] == candidate and r["baseline_label"] == baseline
    ]
    assert mine, f"{pair}: no rows in comparisons.csv"
    checked = []
    lead = None
    body = text.removesuffix(".")
    if body.startswith("too few "):
        head, body = body.split("; per map: ", 1)
        lead = TOO_FEW_LEAD.match(head)
        assert lead, f"{pair}: {head!r}"
        clauses = body.split("; ")
    else:
        clauses = _split_clauses(body)
    metrics_said = set()
    for clause in clauses:
        where = f"{pair}: {clause!r}"
        if lead is not None or "; per map, " in clause:
            name = ""
            if lead is None:
                head, per_map = clause.split("; per map, ", 1)
                name, _, rest = head.partition(" too few ")
                few = TOO_FEW_LEAD.match("too few " + rest)
                assert few, where
            else:
                few, per_map = lead, clause
            parsed = PER_MAP.match(per_map)
            assert parsed, where
            assert lead is not None or name == parsed["metric"], where
            metric = names[parsed["metric"]]
            of = [r for r in mine if r["metric"] == metric]
            maps = [r for r in of if r["map"] != ALL_MAPS]
            pooled = [r for r in of if r["map"] == ALL_MAPS]
            n = int(few["n"])
            if few["unit"] == "problems":
                assert pooled and pooled[0]["detail"] == f"{n} problems", where
            else:
                assert len(maps) == 1 and int(maps[0]["n_pairs"]) == n, where
            assert 2 / 2**n >= alpha, f"{where}: {n} units can reach p < {alpha}"
            assert math.isclose(float(few["floor"]), 2 / 2**n, rel_tol=0.05), where
            _check_tally(parsed["tally"], maps, where)
            checked.append((pair, metric, "too few problems to test", str(n)))
        else:
            parsed = TESTABLE.match(clause)
            assert parsed, f"{where}: neither form"
            metric = names[parsed["metric"]]
            of = [r for r in mine if r["metric"] == metric]
            maps = [r for r in of if r["map"] != ALL_MAPS]
            pooled = [r for r in of if r["map"] == ALL_MAPS]
            if parsed["n"]:
                n = int(parsed["n"])
                assert pooled and pooled[0]["detail"] == f"{n} problems", where
                test = pooled[0]
            else:
                n = int(parsed["pairs"])
                assert not pooled and len(maps) == 1 and int(maps[0]["n_pairs"]) == n, where
                test = maps[0]
            assert 2 / 2**n < alpha, f"{where}: {n} units cannot reach p < {alpha}"
            assert DIRECTIONS[test["verdict"]] == parsed["dir"], f"{where}: {test['verdict']}"
            assert parsed["numbers"].endswith(f"Holm p {pvalue_text(float(test['p_holm']))}"), where
            if parsed["tally"]:
                _check_tally(parsed["tally"], maps, where)
            else:  # no map's own test differs
                assert all(r["verdict"] == "-" for r in maps) or not pooled, where
            checked.append((pair, metric, parsed["dir"], str(n)))
        metrics_said.add(metric)
    assert metrics_said == {r["metric"] for r in mine}, f"{pair}: metrics {metrics_said}"
    return checked


def _check_claim(name: str, text: str, claims: dict[str, dict[str, str]]) -> tuple[str, str]:
    row = claims[name]
    verdict, _, reason = text.partition(": ")
    assert verdict == row["verdict"], f"{name}: {verdict!r} against {row['verdict']!r}"
    assert reason.startswith(row["reason"]), name
    better = [m for m in row["better_maps"].split("; ") if m]
    worse = [m for m in row["worse_maps"].split("; ") if m]
    for word, maps in (("better", better), ("worse", worse)):
        said = re.search(rf"{word} on (\d+)", row["reason"])
        if said:
            assert int(said[1]) == len(maps), f"{name}: {said[0]} but {len(maps)} maps"
        elif maps:
            assert f"{word} pooled" in row["reason"] or word == "worse", name
    if verdict.startswith("supported on "):
        k = int(verdict.split()[2])
        assert k == len(better) and not worse, name
    over = re.search(r"over (\d+) problems", text)
    if over and row["n_problems"]:
        assert int(over[1]) == int(row["n_problems"]), name
    return name, verdict


def _verdict_table(summary: str) -> list[list[str]]:
    lines = [line for line in summary.splitlines() if line.startswith("|")]
    return [[c.strip() for c in line.strip("|").split(" | ")] for line in lines[2:]]


def _check_verdict_table(summary: str, out_dir: Path) -> int:
    family_rows = _csv(out_dir / "tables" / "by_family.csv")
    shown = _verdict_table(summary)
    assert len(shown) == len(family_rows)
    family = ""
    for cells, row in zip(shown, family_rows, strict=True):
        family = _unescape(cells[0]) or family
        assert (family, _unescape(cells[1])) == (row["family"], row["planner_label"])
        assert cells[2] == row["trials"]
        rate = cells[3].strip("*").split(" ")[0]
        assert rate == f"{100 * float(row['success_rate']):.0f}%"
    # the bold cells are the best of their family's column
    by_family: dict[str, list[tuple[list[str], dict[str, str]]]] = {}
    family = ""
    for cells, row in zip(shown, family_rows, strict=True):
        family = _unescape(cells[0]) or family
        by_family.setdefault(family, []).append((cells, row))
    for family, group in by_family.items():
        for column, key, higher in (
            (3, "success_rate", True),
            (4, "gap_median", False),
            (5, "turns_median", False),
            (6, "runtime_s_median", False),
        ):
            values = []
            for _, row in group:
                value = row.get(key, "")
                ranked = key != "runtime_s_median" or float(row["success_rate"] or 0) > 0
                values.append(float(value) if value and ranked else None)
            finite = [v for v in values if v is not None]
            top = (max if higher else min)(finite) if len(group) > 1 and finite else None
            for (cells, _), value in zip(group, values, strict=True):
                best = (
                    top is not None
                    and value is not None
                    and abs(value - top) <= 1e-9 * max(1.0, abs(top))
                )
                bold = cells[column].startswith("**")
                assert bold == best, f"{family}, column {column}: {cells[column]} ({value}, {top})"
    return len(shown)


def check_summary(out_dir: Path, db: Path, alpha: float = 0.05) -> Checked:
    """Every sentence of the summary of the report in `out_dir` (of store `db`) against its
    tables; see the module's docstring."""
    text = (out_dir / "report.md").read_text(encoding="utf-8")
    summary = _summary(text)
    rows = _csv(out_dir / "tables" / "comparisons.csv")
    claims_csv = out_dir / "tables" / "claims.csv"
    claims = {r["claim"]: r for r in _csv(claims_csv)} if claims_csv.exists() else {}
    names = _metric_names(db)
    out = Checked(verdict_rows=_check_verdict_table(summary, out_dir))
    for line in summary.splitlines():
        bullet = BULLET.match(line)
        if not bullet:
            continue
        question, sentence = _unescape(bullet["question"]), _unescape(bullet["text"])
        if question.startswith("The paper's claim: "):
            out.claims.append(_check_claim(question.split(": ", 1)[1], sentence, claims))
        else:
            out.clauses += _check_comparison(question, sentence, rows, names, alpha)
    return out
