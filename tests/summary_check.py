"""Reads a written report as a reader would and checks every sentence of its summary against its
tables: each comparison's direction and n against the rows of `comparisons.csv` (the
strongest standard colony's against `strongest_tests.csv`, the colony it names and its numbers
against `strongest.csv` and the rule), each claim's
verdict and counts against `claims.csv` (and the mechanisms it names as carrying it against
`attribution.csv`), each attribution sentence's groups, numbers, n and verdicts against
`attribution.csv`, the verdict table's marks and numbers against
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


ATTRIBUTION_QUESTION = "Which mechanisms carry it: "
STRONGEST_QUESTION = "Against the strongest standard colony on "
STRONGEST_SELECTION = re.compile(
    r"^(?P<label>.+?) \((?P<settings>.+?)\) is (?:the strongest of (?P<k>\d+) standard colonies|"
    r"the only standard colony): success (?P<success>\d+|–)%?, median (?:gap|length) [^,]+, "
    r"runtime [^,]+ over (?P<n>\d+) problems? \(.+\); chosen on the same trials it is tested "
    r"on, which favours it \(the winner's curse\)"
)
LEADS = {
    "Carried by": "carries",
    "Carried on some maps by": "carries on some maps",
    "Works against it": "works against",
    "Helps one colony and hurts the other": "helps one colony and hurts the other",
    "No effect shown": "no effect shown",
}
LEAD = re.compile(r"(?:^|(?<=\. ))(" + "|".join(LEADS) + r"): ")
ATTRIBUTION_CLAUSE = re.compile(
    r"^(?P<diff>[+−]?[0-9.]+|0)(?P<unit> [a-z ]+?)?(?: \[(?P<lo>[^,\]]+), (?P<hi>[^\]]+)\])? "
    r"over (?P<n>\d+) (?P<what>problems?|pairs?), Holm p (?P<p>[^,]+), (?P<verdict>.+)$"
)


@dataclass
class Checked:
    clauses: list[tuple[str, str, str, str]] = field(default_factory=list)  # pair, metric, dir, n
    claims: list[tuple[str, str]] = field(default_factory=list)
    verdict_rows: int = 0
    # claim, mechanism, its standing, the pairs whose numbers the sentence gives
    attributions: list[tuple[str, str, str, int]] = field(default_factory=list)
    # map family, the strongest standard colony the sentence names
    strongest: list[tuple[str, str]] = field(default_factory=list)
    # the tests of those sentences: family, metric, direction, n
    strongest_clauses: list[tuple[str, str, str, str]] = field(default_factory=list)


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


def _claim_key(row: dict[str, str]) -> str:
    """How a claim's bullet names it: 'shorter paths', 'shorter paths (against X)'."""
    tested = row.get("tested_as", "")
    return f"{row['claim']} ({tested})" if tested else row["claim"]


def _check_claim(
    name: str, text: str, claims: dict[str, dict[str, str]], attribution: list[dict[str, str]]
) -> tuple[str, str]:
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
    if row.get("credit"):
        assert text.removesuffix(".").endswith("; " + row["credit"]), f"{name}: credit not said"
    if attribution and not row.get("tested_as"):
        end = r"(?:; on some of its maps|; works against it|\.$)"
        carried = re.search(r"; the mechanisms that carry it: (.+?)" + end, text)
        some = re.search(r"; on some of its maps: (.+?)(?:; works against it|\.$)", text)
        against = re.search(r"; works against it: (.+)\.$", text)
        mine = [r for r in attribution if r["claim"] == row["claim"]]
        said_of = ((carried, "carries"), (some, "carries on some maps"), (against, "works against"))
        for found, standing in said_of:
            said = set(_names(found[1])) if found else set()
            expected = {r["mechanism"] for r in mine if r["standing"] == standing}
            assert said == expected, f"{name}: {standing} {sorted(said)}, not {sorted(expected)}"
        if not carried:
            assert "no single mechanism carries it" in text, name
    return name, verdict


def _top_level(text: str) -> list[str]:
    """Items of a list 'a (x, y), b and c (z)': split at ', ' and ' and ' outside parentheses."""
    items, depth, start, i = [], 0, 0, 0
    while i < len(text):
        ch = text[i]
        depth += (ch == "(") - (ch == ")")
        for sep in (", ", " and "):
            if depth == 0 and text.startswith(sep, i):
                items.append(text[start:i])
                start = i + len(sep)
                i += len(sep) - 1
                break
        i += 1
    items.append(text[start:])
    return [item for item in items if item]


def _names(text: str) -> list[str]:
    """The mechanisms a list names, each without its parenthesis."""
    return [item.split(" (", 1)[0] for item in _top_level(text)]


def _close(shown: str, value: float, scale: float) -> bool:
    """A shown number rounds `value` (times `scale`) to its own decimals."""
    number = float(shown.replace("−", "-"))
    places = len(shown.split(".")[1]) if "." in shown else 0
    return abs(number - scale * value) <= 0.5 * 10**-places + 1e-9


def _check_attribution(
    claim: str, text: str, rows: list[dict[str, str]], names: dict[str, str]
) -> list[tuple[str, str, str, int]]:
    mine = [r for r in rows if r["claim"] == claim]
    assert mine, f"{claim}: no rows in attribution.csv"
    labels = {v: k for k, v in names.items() if not k.startswith("absolute ")}
    out = []
    leads = list(LEAD.finditer(text))
    assert leads and leads[0].start() == 0, f"{claim}: {text[:60]!r}"
    said: dict[str, str] = {}
    for lead, after in zip(leads, [*leads[1:], None], strict=True):
        body = text[lead.end() : after.start() if after else len(text)].strip().removesuffix(".")
        standing = LEADS[lead[1]]
        for item in _top_level(body):
            name, _, inner = item.partition(" (")
            assert name not in said, f"{claim}: {name} named twice"
            said[name] = standing
            pairs = [r for r in mine if r["mechanism"] == name]
            assert pairs, f"{claim}: {name!r} is no declared mechanism"
            assert {r["standing"] for r in pairs} == {standing}, f"{claim}: {name} {standing}"
            effects = {r["effect"] for r in pairs}
            helps = next((e for e in ("carries", "carries on some maps") if e in effects), "")
            against = "works against" in effects
            if helps:
                expected = "helps one colony and hurts the other" if against else helps
            else:
                expected = "works against" if against else "no effect shown"
            assert standing == expected, f"{claim}: {name} is {standing}, its pairs {effects}"
            for r in pairs:  # a pair carries exactly when it supports the claim
                assert (r["effect"] == "carries") == (r["kind"] == "supported"), f"{claim}: {r}"
                some = r["effect"] == "carries on some maps"
                assert some == (r["kind"] == "partly supported"), f"{claim}: {r}"
            if standing == "no effect shown":
                assert not inner, f"{claim}: {name} has numbers but no effect"
                out.append((claim, name, standing, 0))
                continue
            parts = re.split(r"; (?=added to |removed from )", inner.removesuffix(")"))
            reading = pairs[0]["reading"]
            if reading:
                assert parts[0] == reading, f"{claim}: {name}: the reading is not said"
                parts = parts[1:]
            assert len(parts) == len(pairs), f"{claim}: {name}: {len(parts)} of {len(pairs)} pairs"
            for part, r in zip(parts, pairs, strict=True):
                how = f"{'added to' if r['way'] == 'adds' else 'removed from'} {r['base']}: "
                label = labels.get(r["metric"], r["metric"])
                assert part.startswith(how + label + " "), f"{claim}: {part!r}"
                parsed = ATTRIBUTION_CLAUSE.match(part[len(how + label + " ") :])
                assert parsed, f"{claim}: {part!r}"
                scale = 100.0 if r["metric"] == "success" else 1.0
                assert _close(parsed["diff"], float(r["difference"]), scale), f"{claim}: {part!r}"
                if parsed["lo"]:
                    assert _close(parsed["lo"], float(r["ci_low"]), scale), part
                    assert _close(parsed["hi"], float(r["ci_high"]), scale), part
                if parsed["what"].startswith("problem"):
                    assert int(parsed["n"]) == int(r["n_problems"]), part
                else:
                    assert int(parsed["n"]) == int(r["n_pairs"]), part
                assert parsed["p"] == pvalue_text(float(r["p_holm"])), part
                assert parsed["verdict"] == r["verdict"], part
            out.append((claim, name, standing, len(pairs)))
    assert set(said) == {r["mechanism"] for r in mine}, f"{claim}: mechanisms {sorted(said)}"
    return out


def _rule_key(row: dict[str, str]) -> tuple[float, float, float]:
    """The strongest-colony rule (docs/report.md): highest success, then lowest median gap (the
    length when the store has no gap), then lowest median runtime."""
    path = row["median_gap"] or row["median_length"]
    return (
        -float(row["success"]),
        float(path) if path else math.inf,
        float(row["median_runtime_s"]) if row["median_runtime_s"] else math.inf,
    )


def _check_strongest(
    question: str,
    text: str,
    standings: list[dict[str, str]],
    tests: list[dict[str, str]],
    names: dict[str, str],
    alpha: float,
) -> tuple[tuple[str, str], list[tuple[str, str, str, str]]]:
    family, _, label = question.removeprefix(STRONGEST_QUESTION).partition(" maps, ")
    ranked = [r for r in standings if r["family"] == family]
    assert ranked, f"{question}: no rows in strongest.csv"
    top = ranked[0]
    assert top["strongest"] == "True" and top["label"] == label, f"{question}: {top['label']}"
    assert all(_rule_key(top) <= _rule_key(r) for r in ranked), f"{question}: not the strongest"
    selection, _, against = text.partition(". Against it: ")
    parsed = STRONGEST_SELECTION.match(selection)
    assert parsed, f"{question}: {selection[:80]!r}"
    assert parsed["label"] == label and parsed["settings"] == top["settings"], question
    assert int(parsed["k"] or 1) == len(ranked), f"{question}: {parsed['k']} of {len(ranked)}"
    assert parsed["success"] == f"{100 * float(top['success']):.0f}", question
    assert int(parsed["n"]) == int(top["problems"]), question
    rows = [r for r in tests if r["map_family"] == family]
    if against == "no paired trials.":
        assert not rows, f"{question}: says no pairs, strongest_tests.csv has {len(rows)} rows"
        return (family, label), []
    pair = f"{top['candidate_label']} against {label}"
    return (family, label), _check_comparison(pair, against, rows, names, alpha)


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
    claims = {_claim_key(r): r for r in _csv(claims_csv)} if claims_csv.exists() else {}
    attribution_csv = out_dir / "tables" / "attribution.csv"
    attribution = _csv(attribution_csv) if attribution_csv.exists() else []
    names = _metric_names(db)
    standings_csv = out_dir / "tables" / "strongest.csv"
    standings = _csv(standings_csv) if standings_csv.exists() else []
    tests = _csv(out_dir / "tables" / "strongest_tests.csv") if standings else []
    out = Checked(verdict_rows=_check_verdict_table(summary, out_dir))
    for line in summary.splitlines():
        bullet = BULLET.match(line)
        if not bullet:
            continue
        question, sentence = _unescape(bullet["question"]), _unescape(bullet["text"])
        if question.startswith("The paper's claim: "):
            name = question.split(": ", 1)[1]
            out.claims.append(_check_claim(name, sentence, claims, attribution))
        elif question.startswith(STRONGEST_QUESTION):
            named, clauses = _check_strongest(question, sentence, standings, tests, names, alpha)
            out.strongest.append(named)
            out.strongest_clauses += [(named[0], *clause[1:]) for clause in clauses]
        elif question.startswith(ATTRIBUTION_QUESTION):
            claim = question.removeprefix(ATTRIBUTION_QUESTION)
            out.attributions += _check_attribution(claim, sentence, attribution, names)
        else:
            out.clauses += _check_comparison(question, sentence, rows, names, alpha)
    return out
