"""`build_report(db, out_dir)`: every table and figure of a results store, as HTML and Markdown.

Layout of out_dir: index.html, report.md, figures/*.png (and *.svg, *.pdf when asked for),
tables/*.csv, and .antbench-report.json (the files it wrote; see antbench.report.owned).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from antbench.report import attribution, strongest, tables, views
from antbench.report.bounded import ProblemChoice, choose_problems
from antbench.report.compare import COLUMNS as COMPARISON_COLUMNS
from antbench.report.compare import (
    Comparison,
    as_dicts,
    compare_labels,
    iteration_metrics,
    parse_metrics,
)
from antbench.report.content import FigureItem, ReportContent
from antbench.report.drawing import Drawing, usable_cpus
from antbench.report.errors import ReportError
from antbench.report.figure_sections import (
    Builder,
    anytime_builders,
    frame_builders,
    pheromone_builders,
)
from antbench.report.figures.ablation import ablation_figure, ablation_groups
from antbench.report.figures.convergence import convergence_figure
from antbench.report.figures.distributions import distributed_metrics, distribution_figure
from antbench.report.figures.gallery import gallery_figure
from antbench.report.figures.overview import overview_figure
from antbench.report.figures.paths import path_overlay_figure, paths_grid_figure
from antbench.report.figures.scale import scale_builders
from antbench.report.figures.style import FORMATS, Styles, figure_stem, slug
from antbench.report.figures.turns import turn_histogram_figure
from antbench.report.findings import Evidence, findings
from antbench.report.html import write_html
from antbench.report.literature import literature_tables
from antbench.report.markdown import write_markdown
from antbench.report.owned import clear_owned, record_owned
from antbench.report.paper_claims import CSV_COLUMNS as CLAIM_COLUMNS
from antbench.report.paper_claims import NOT_TESTED, evaluate_claims
from antbench.report.paper_claims import as_dicts as as_claim_dicts
from antbench.report.progress import Steps, quiet
from antbench.report.roles import Roles, report_roles
from antbench.report.selection import select
from antbench.report.verdict import verdict_table
from antbench.results.catalogue import Metric
from antbench.results.reader import Results, load_results

# drawers at most (this process and the forked workers): each worker holds a copy of what the
# figures touch of the store, and matplotlib
MAX_DRAWING_WORKERS = 4


def _figure_builders(
    content: ReportContent, styles: Styles, roles: Roles, seed: int
) -> list[Builder]:
    """(section, stem, title, caption, build) of every figure the store supports, in page order."""
    results = content.results
    choice = choose_problems(results)
    drawn_maps = {results.problems[k].map_key for k in choice.problems if k in results.problems}
    if not choice.bounded:  # every map with trials (a store holds its suite's maps, and a
        # partial run, `--only` or an interrupted one, has trials on a few of them)
        drawn_maps |= set(results.trials_by_map)
    maps_caption = (
        "Every map of the report with the start (circle) and goal (star) of its main "
        "problem (the one with the most trials); blocked cells dark."
    )
    if choice.bounded:
        maps_caption = (
            f"The {len(drawn_maps)} maps of the problems drawn one by one below (of the "
            f"report's {len(results.maps)}) with the start (circle) and goal (star) of their "
            "main problem (the one with the most trials); blocked cells dark." + choice.note()
        )
    builders: list[Builder] = [
        (
            "Maps",
            "maps",
            "The suite's maps",
            maps_caption,
            lambda: gallery_figure(results, drawn_maps),
        )
    ]
    builders += _path_builders(results, styles, choice, drawn_maps)
    builders += pheromone_builders(results)
    builders += frame_builders(results, styles)
    for family in results.families:
        builders.append(
            (
                "Convergence",
                f"convergence-{figure_stem(family)}",
                f"Convergence on {family} maps",
                "Median length of the best path so far, relative to the optimum, over trials "
                "with the interquartile band, by iteration for the planners whose traces have an "
                "iteration axis (more than one row, iterations increasing) and by wall time for "
                "all. A trace the harness bounded to the suite's trace_rows keeps every row where "
                "the best changes, so the curves are exact.",
                lambda family=family: convergence_figure(results, family, styles),
            )
        )
    builders += anytime_builders(results, styles, choice)
    builders += scale_builders(results, styles)
    shown = distributed_metrics(results.metrics)
    for family in results.families:
        builders.append(
            (
                "Distributions",
                f"distributions-{figure_stem(family)}",
                f"{_sentence([m.label.lower() for m in shown]).capitalize()} on {family} maps",
                f"Box plots (median, quartiles, whiskers at 1.5 IQR); {_over_which(shown)}.",
                lambda family=family: distribution_figure(results, family, styles, shown),
            )
        )
    builders.append(
        (
            "Turns",
            "turn-angles",
            "Turn-angle histogram per planner",
            "Mean number of heading changes of each angle per successful trial.",
            lambda: turn_histogram_figure(results, styles),
        )
    )
    for group in ablation_groups(results, roles):
        builders.append(
            (
                "Ablation",
                f"ablation-{figure_stem(group.planner_name)}",
                f"Ablation of {group.planner_name}",
                "Paired differences (label minus reference) on the same problems and seeds, with "
                f"95% bootstrap intervals. Reference: {group.why_reference}.",
                lambda group=group: ablation_figure(results, group, styles, seed=seed),
            )
        )
    return builders


# maps drawn large one by one, per map family: the others are in the family's small multiples
LARGE_MAPS_PER_FAMILY = 1


def _path_builders(
    results: Results, styles: Styles, choice: ProblemChoice, drawn_maps: set[str]
) -> list[Builder]:
    """A family's maps with their paths as small multiples (a family of two maps or more), and a
    bounded gallery of maps drawn large with each path's length and turns: per family, the map
    of the problem where the planners differ most (`choose_problems`)."""
    large = choose_problems(results, limit=LARGE_MAPS_PER_FAMILY * len(results.families))
    large_maps = {results.problems[k].map_key for k in large.problems if k in results.problems}
    ordered = sorted(
        (kv for kv in results.maps.items() if kv[0] in drawn_maps),
        key=lambda kv: (kv[1].family, kv[1].name),
    )
    builders: list[Builder] = []
    for family in results.families:
        keys = [key for key, record in ordered if record.family == family]
        if len(keys) < 2:
            continue
        builders.append(
            (
                "Paths per family",
                f"paths-{figure_stem(family)}",
                f"Paths on the {family} maps",
                "Each map of the family with each planner's median-length successful trial on "
                "its main problem (bold) and its other successful seeds (thin, faint); start "
                "(circle) and goal (star) marked. Lengths and turns per map are in the per-map "
                "table; the maps drawn large below give them in their legends." + choice.note(),
                lambda keys=keys, family=family: paths_grid_figure(results, keys, styles, family),
            )
        )
    for key, record in ordered:
        if key not in large_maps:
            continue
        builders.append(
            (
                "Paths per map",
                f"map-{figure_stem(record.name)}",
                f"Representative paths on {record.name}",
                "Each planner's median-length successful trial on the map's main problem "
                "(bold) and its other successful seeds (thin, faint); start (circle) and goal "
                "(star) marked. The optimum is the shortest path on the "
                "grid's moves; a continuous planner's path can be shorter." + large.note(),
                lambda key=key: path_overlay_figure(results, key, styles),
            )
        )
    return builders


SMALL_SECTIONS = ("Paths per map", "Anytime per problem", "Budget per problem")


def _add_figures(
    content: ReportContent, builders: Sequence[Builder], saved: Sequence[tuple[Path, ...]]
) -> None:
    for (section, _, title, caption, _), paths in zip(builders, saved, strict=True):
        if paths:
            small = section in SMALL_SECTIONS
            content.figures.append(
                FigureItem(section, title, caption, paths[0], paths[1:], small=small)
            )


SUMMARY_CAPTION = (
    "Trials, success rate with its 95% Wilson interval, and the median [first quartile, third "
    "quartile] of each metric: path metrics over successful trials, costs such as runtime over "
    "all trials; a count of iterations in its planner's own unit, one column per unit. Numbers "
    "are rounded to what their spread supports."
)


def _sentence(words: Sequence[str]) -> str:
    """'a', 'a and b', 'a, b and c'."""
    words = list(words)
    return ", ".join(words[:-1]) + " and " + words[-1] if len(words) > 1 else "".join(words)


def _over_which(metrics: Sequence[Metric], first: str = "successful") -> str:
    """'length and turns over successful trials, runtime over all trials' (`first` "all": the
    numbers over all trials first)."""
    parts = []
    kinds = {"successful": "successful trials", "all": "all trials"}
    for over in sorted(kinds, key=lambda kind: kind != first):
        chosen = [m.label.lower() for m in metrics if m.over == over]
        if chosen:
            parts.append(f"{_sentence(chosen)} over {kinds[over]}")
    return ", ".join(parts)


def mechanism_caption(family: str, metrics: Sequence[Metric]) -> str:
    """What a "Mechanisms" table shows, from the declarations of its columns."""
    return (
        f"What the mechanisms of the {family} planners did, per map family: median [first "
        f"quartile, third quartile] of {_over_which(metrics, first='all')}; a trial without the "
        'number has none (docs/metrics.md, "Mechanism diagnostics").'
    )


def _comparisons(
    results: Results,
    pairs: Sequence[tuple[str, str]],
    metrics: Sequence[Metric],
    seed: int,
    content: ReportContent,
    progress: Steps,
) -> list[Comparison]:
    done = []
    units = results.iteration_units()
    counted = iteration_metrics(metrics)
    for base, candidate in pairs:
        chosen = list(metrics)
        if counted and units.get(base) != units.get(candidate):
            # counts in two units are no pair of numbers: those metrics are left out of this pair
            chosen = [m for m in metrics if m not in counted]
            names = ", ".join(m.label.lower() for m in counted)
            content.notes.append(
                f"{candidate} vs {base}: {names} not compared ({candidate} counts "
                f"{units.get(candidate)}, {base} {units.get(base)})"
            )
        try:
            done.append(compare_labels(results, base, candidate, chosen, seed=seed))
        except ReportError as error:
            content.notes.append(f"comparison {base} vs {candidate} skipped: {error}")
        progress.advance(f"{candidate} vs {base}")
    return done


def _tables(
    content: ReportContent,
    roles: Roles,
    pairs: Sequence[tuple[str, str]],
    seed: int,
    progress: Steps,
) -> None:
    results, baseline = content.results, content.baseline
    folder = content.out_dir / "tables"
    summarised = results.metrics.where(summarised=True)
    family_rows = tables.family_table(results)
    map_rows = tables.map_table(results)
    for title, name, rows, column, header, collapsed in (
        ("Per map family and planner", "by_family.csv", family_rows, "family", "Family", False),
        ("Per map and planner", "by_map.csv", map_rows, "map", "Map", True),
    ):
        csv = tables.write_csv(rows, folder / name, tuple(rows[0]) if rows else ())
        content.csv_files.append(csv)
        content.tables.append(
            views.summary_table(
                rows, summarised, group_column=column, group_header=header, title=title,
                caption=SUMMARY_CAPTION, csv=csv, collapsed=collapsed,
            )
        )  # fmt: skip
    content.tables += literature_tables(results, folder)  # a literature suite's table
    found = tables.mechanism_tables(results, roles.family, roles.declared)
    for family, shown, mechanism_rows in found:
        alone = len(found) == 1  # one planner family: the one table of today's reports
        name = "mechanisms.csv" if alone else f"mechanisms-{slug(family)}.csv"
        csv = tables.write_csv(mechanism_rows, folder / name, tuple(mechanism_rows[0]))
        content.csv_files.append(csv)
        content.tables.append(
            views.summary_table(
                mechanism_rows, shown, group_column="family", group_header="Family",
                title="Mechanisms" if alone else f"Mechanisms: {family}",
                caption=mechanism_caption(family, shown), csv=csv, collapsed=False,
            )
        )  # fmt: skip
    metrics = parse_metrics(roles.metrics(results.metrics), results.metrics)
    comparisons = _comparisons(results, pairs, metrics, seed, content, progress)
    comparison_rows = [row for comparison in comparisons for row in as_dicts(comparison)]
    if comparison_rows:
        columns = ("baseline_label", "candidate_label", *COMPARISON_COLUMNS)
        csv = tables.write_csv(comparison_rows, folder / "comparisons.csv", columns)
        content.csv_files.append(csv)
        content.tables += views.comparison_tables(comparisons, results.metrics, baseline, csv)
    claimed = roles.claims_pair()
    same = [c for c in comparisons if (c.baseline, c.candidate) == claimed]
    claims = evaluate_claims(
        results, claimed, settings=roles.settings, comparison=same[0] if same else None, seed=seed
    )
    attributed = attribution.evaluate_attribution(results, claims, roles.settings, seed=seed)
    claims = attributed.claims if attributed is not None else claims
    credited: list = []
    if any(claim.verdict != NOT_TESTED for claim in claims):
        csv = tables.write_csv(as_claim_dicts(claims), folder / "claims.csv", CLAIM_COLUMNS)
        content.csv_files.append(csv)
        content.tables.append(views.claims_table(claims, results.metrics, csv))
        credited = attribution.add_to_report(content, attributed, results.metrics, folder)
    else:
        claims = []
    found = strongest.evaluate_strongest(results, roles, metrics, seed=seed)
    named = strongest.add_to_report(content, found, roles.family, folder)
    content.verdict = verdict_table(family_rows, results.metrics, content.csv_files[0])
    evidence = Evidence(
        results=results,
        family_rows=family_rows,
        comparisons=comparisons,
        baseline=baseline,
        family_anchor=content.tables[0].anchor,
        comparisons_anchor=views.COMPARISONS_ANCHOR,
        claims=claims,
        claims_anchor=views.CLAIMS_ANCHOR,
        requested=roles.summary_pairs(pairs, given=not content.suite_pairs),
        family=roles.family,
    )
    content.findings = findings(evidence) + credited + named


def check_formats(formats: Sequence[str] | str | None) -> tuple[str, ...]:
    """The figure formats to write, PNG first (the page and report.md show the PNG)."""
    if formats is None:
        return ("png",)
    names = [
        f.strip().lower().lstrip(".")
        for f in (formats.split(",") if isinstance(formats, str) else formats)
    ]
    names = [n for n in names if n]
    for name in names:
        if name not in FORMATS:
            raise ReportError(
                f"--formats: {name!r} is not a figure format (choose from {', '.join(FORMATS)})"
            )
    return ("png", *dict.fromkeys(n for n in names if n != "png"))


def build_report(
    db_path: str | Path,
    out_dir: str | Path,
    *,
    seed: int = 0,
    baseline: str | None = None,
    planners: Sequence[str] = (),
    maps: Sequence[str] = (),
    formats: Sequence[str] | str | None = None,
    progress: Steps | None = None,
    workers: int | None = None,
) -> list[Path]:
    """Write the report of one store into out_dir; returns every file written.

    `baseline` is the label the paired tables compare every other label against (default: the
    suite's, see antbench.report.roles); `planners` (labels) and `maps`
    (names, families or shell patterns) report part of the store; `formats` are the figure files
    to write besides PNG (svg, pdf); `workers` the processes that draw the figures, this one
    included (default: one per usable CPU, at most MAX_DRAWING_WORKERS; 1 draws them in this
    process). Bad options are a ReportError raised before anything is written. The figures and
    tables the previous report in out_dir listed are removed first.
    """
    progress = progress or quiet()
    chosen_formats = check_formats(formats)
    results = load_results(db_path)
    if not results.trials:
        raise ReportError(f"{db_path}: holds no finished trial to report on")
    if planners or maps:
        results = select(results, planners, maps, where=str(db_path))
    roles = report_roles(results)
    given = baseline is not None
    baseline = roles.check(baseline, f"{db_path}: --baseline") if given else roles.baseline()
    pairs = roles.pairs(baseline, given=given)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ReportError(f"{out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    clear_owned(out)
    content = ReportContent(
        results=results,
        out_dir=out,
        baseline=baseline,
        suite_pairs=not given and bool(roles.suite_pairs()),
        baselines_note=roles.extra_baselines_note(pairs, baseline),
    )
    unfinished = [r.run_id for r in results.runs if r.status != "finished"]
    if unfinished:
        content.notes.append(
            f"run(s) {', '.join(map(str, unfinished))} did not finish: the report covers the "
            "trials that did"
        )
    styles = Styles(roles.order, results.planner_names(), roles.standing)
    builders = _figure_builders(content, styles, roles, seed)
    comparisons = len(pairs)
    progress.add(comparisons + 1 + len(builders) + 1)  # the overview and the pages: one each
    jobs = [("overview", lambda: overview_figure(results, styles, results.labels))]
    jobs += [(stem, build) for _, stem, _, _, build in builders]
    if workers is None:
        workers = min(usable_cpus(), MAX_DRAWING_WORKERS)
    drawing = Drawing(jobs, out / "figures", chosen_formats, workers)
    try:  # the tables are worked out here while the workers draw
        _tables(content, roles, pairs, seed, progress)
        overview, *saved = drawing.results(progress.advance)
    finally:
        drawing.close()
    if overview:
        content.overview = FigureItem(
            "Summary",
            "Overview",
            "Left: success rate per planner and map family with 95% Wilson intervals. Right: "
            "median length of the solved trials relative to the optimum, bars from the first to "
            "the third quartile.",
            overview[0],
            overview[1:],
        )
    _add_figures(content, builders, saved)
    html_path = write_html(content, out / "index.html")
    md_path = write_markdown(content, out / "report.md")
    progress.advance("pages")
    written = [html_path, md_path]
    for item in ([content.overview] if content.overview else []) + content.figures:
        written += [item.png, *item.others]
    written += content.csv_files
    record_owned(out, written)
    return written
