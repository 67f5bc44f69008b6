"""The HTML report in headless Chromium, as a person would read it at 1400 x 1000: the verdict
table and the summary in the first screen, no table wider than the page, the filter box and the
column sorting work, every image loads, no console error, no network request leaves the page;
screenshots (the whole page and the first screen) are kept as test artifacts.

Chromium is Debian's `chromium`; when it is missing and we are root, the test installs it with
apt-get, otherwise it skips with the reason. The screenshot goes to $ANTBENCH_ARTIFACTS if set,
else to pytest's temporary folder; its path is printed (shown with `pytest -s` or `-rA`).
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from chromium_pipe import open_page
from report_fixtures import open_map, paired_trials, wall_map, write_store

from antbench.report.build import build_report

CANDIDATES = ("chromium", "chromium-browser", "/usr/bin/chromium")


def _find() -> str | None:
    return next((found for name in CANDIDATES if (found := shutil.which(name))), None)


@pytest.fixture(scope="session")
def chromium() -> str:
    found = _find()
    if found is not None:
        return found
    if not hasattr(os, "geteuid") or os.geteuid() != 0 or shutil.which("apt-get") is None:
        pytest.skip("headless Chromium is not installed (apt-get install -y chromium, as root)")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    install = ["apt-get", "install", "-y", "--no-install-recommends", "chromium"]
    done = subprocess.run(install, env=env, capture_output=True, text=True, timeout=900)
    if done.returncode != 0:  # the package lists may be stale or absent
        subprocess.run(["apt-get", "update"], env=env, capture_output=True, timeout=600)
        done = subprocess.run(install, env=env, capture_output=True, text=True, timeout=900)
    found = _find()
    if found is None:
        tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no output"]
        pytest.skip(f"could not install chromium with apt-get: {tail[0]}")
    return found


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("browser")
    trials = paired_trials(
        [wall_map(), open_map()], range(6), length_shift=0.5, candidate_fails=[2],
        extra_labels={"aco-modified[staged=False]": {"params": {"staged": False}}},
    )  # fmt: skip
    db = write_store(folder / "results.db", trials)
    build_report(db, folder / "report")
    return folder / "report"


def artifact_dir(tmp_path_factory) -> Path:
    chosen = os.environ.get("ANTBENCH_ARTIFACTS")
    folder = Path(chosen) if chosen else tmp_path_factory.mktemp("artifacts")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


WIDTH, HEIGHT = 1400, 1000  # a laptop's browser window

# Measured after the load, in this order (each is a JavaScript expression).
PROBES = {
    # the table the report opens with: every row on the first screen, the best cells marked
    "verdict": "(() => { const t = document.querySelector('#verdict table');"
    " const r = t.getBoundingClientRect(); return {top: r.top, bottom: r.bottom,"
    " rows: t.tBodies[0].rows.length, best: t.querySelectorAll('td.best strong').length,"
    " first: document.querySelector('h2').nextElementSibling.id}; })()",
    "findings": "(() => { const r = document.getElementById('findings').getBoundingClientRect();"
    " return {top: r.top, bottom: r.bottom, items: document.querySelectorAll('#findings li')"
    ".length}; })()",
    # open every folded table, then measure every table against the page
    "tables": "(() => { document.querySelectorAll('details').forEach(d => { d.open = true; });"
    " const page = document.documentElement.clientWidth;"
    " return {page: page, scroll: document.documentElement.scrollWidth,"
    " rights: Array.from(document.querySelectorAll('table'))"
    ".map(t => Math.ceil(t.getBoundingClientRect().right)),"
    " overflowing: Array.from(document.querySelectorAll('.scroll'))"
    ".filter(d => d.scrollWidth > d.clientWidth).length}; })()",
    # type a label into the first table's filter box
    "filter": "(() => { const box = document.querySelector('input.filter');"
    " const rows = Array.from(box.nextElementSibling.querySelectorAll('tbody tr'));"
    " box.value = 'STAGED=false'; box.dispatchEvent(new Event('input'));"
    " const shown = rows.filter(r => !r.hidden);"
    " const all = shown.every(r => r.textContent.toLowerCase().includes('staged=false'));"
    " box.value = ''; box.dispatchEvent(new Event('input'));"
    " return {rows: rows.length, shown: shown.length, match: all,"
    " after: rows.filter(r => !r.hidden).length}; })()",
    # click the success header twice: rows sorted up, then down
    "sort": "(() => { const table = document.querySelector('table.data');"
    " const th = Array.from(table.tHead.rows[0].cells).findIndex(c => c.textContent"
    ".startsWith('Success')); const head = table.tHead.rows[0].cells[th];"
    " const values = () => Array.from(table.tBodies[0].rows).map(r => Number(r.cells[th]"
    ".dataset.v)); head.click(); const up = values(); head.click(); const down = values();"
    " return {up: up, down: down}; })()",
}


def test_report_reads_as_a_person_would_see_it(chromium, report_dir, tmp_path_factory):
    """At 1400 px: the summary in the first screen, no table wider than the page, the filter and
    the sorting work, every image loads, no console error, nothing from the network."""
    artifacts = artifact_dir(tmp_path_factory)
    screenshot, first = artifacts / "report-index.png", artifacts / "report-first-screen.png"
    profile = tmp_path_factory.mktemp("chromium-profile")  # a new, empty user data dir
    page = open_page(
        chromium, profile, (report_dir / "index.html").as_uri(), screenshot, width=WIDTH,
        height=HEIGHT, probes=PROBES, first_screen=first,
    )  # fmt: skip
    print(f"report screenshots: {screenshot}, {first}")
    assert page["errors"] == []
    probes = page["probes"]
    verdict = probes["verdict"]
    assert verdict["first"] == "verdict"  # the summary opens with it
    assert verdict["rows"] == 6 and verdict["best"] >= 4, verdict
    assert 0 < verdict["top"] < verdict["bottom"] <= HEIGHT, verdict
    findings = probes["findings"]
    assert findings["items"] >= 4 and verdict["bottom"] < findings["top"] < HEIGHT
    tables = probes["tables"]
    assert len(tables["rights"]) > 5
    assert tables["scroll"] <= tables["page"] <= WIDTH
    assert max(tables["rights"]) <= tables["page"] and tables["overflowing"] == 0, tables
    filtered = probes["filter"]
    assert 0 < filtered["shown"] < filtered["rows"] and filtered["match"], filtered
    assert filtered["after"] == filtered["rows"]
    up, down = probes["sort"]["up"], probes["sort"]["down"]
    assert up == sorted(up) and down == sorted(up, reverse=True) and up != down
    figures = list((report_dir / "figures").glob("*.png"))
    assert len(page["images"]) == len(figures) > 0
    assert all(img["complete"] and img["width"] > 0 for img in page["images"]), page["images"]
    outside = [u for u in page["requests"] if not u.startswith(("file:", "data:"))]
    assert outside == []
    assert screenshot.stat().st_size > 10_000
    assert screenshot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_check_sees_a_broken_page(chromium, report_dir, tmp_path_factory):
    """The same check on a page with a console error and a missing image must complain."""
    broken = report_dir / "broken.html"
    html = (report_dir / "index.html").read_text()
    broken.write_text(
        html.replace("</body>", '<script>console.error("boom")</script>'
                     '<img src="missing.png" alt="x"></body>')
    )  # fmt: skip
    profile = tmp_path_factory.mktemp("chromium-profile")
    shot = tmp_path_factory.mktemp("shots") / "broken.png"
    page = open_page(chromium, profile, broken.as_uri(), shot)
    assert "boom" in page["errors"]
    assert any("ERR_FILE_NOT_FOUND" in e for e in page["errors"])
    assert page["images"][-1]["width"] == 0


# The per-map table of a store of 32 maps (64 rows): paged by 50, the pager's buttons and the
# filter working together.
PAGING = (
    "(() => { document.querySelectorAll('details').forEach(d => { d.open = true; });"
    " const table = Array.from(document.querySelectorAll('table.data'))"
    ".find(t => t.tBodies[0].rows.length === 64);"
    " const shown = () => Array.from(table.tBodies[0].rows).filter(r => !r.hidden).length;"
    " const pager = table.parentNode.parentNode.querySelector('.pager');"
    " const [back, next] = pager.querySelectorAll('button');"
    " const first = shown(), info = pager.textContent; next.click();"
    " const second = shown(), last = next.disabled; back.click();"
    " const box = table.parentNode.previousElementSibling;"
    " box.value = 'wall-0'; box.dispatchEvent(new Event('input'));"
    " const filtered = shown(), alone = next.disabled;"
    " return {first: first, info: info, second: second, last: last, filtered: filtered,"
    " alone: alone, back: back.disabled}; })()"
)


def test_a_long_table_is_paged_in_the_browser(chromium, tmp_path_factory):
    folder = tmp_path_factory.mktemp("paged")
    maps = [open_map(f"open-{i:02d}") for i in range(20)]
    maps += [wall_map(f"wall-{i:02d}") for i in range(12)]
    db = write_store(folder / "results.db", paired_trials(maps, range(2)))
    build_report(db, folder / "report")
    shot = folder / "paged.png"
    page = open_page(
        chromium, tmp_path_factory.mktemp("chromium-profile"),
        (folder / "report" / "index.html").as_uri(), shot, width=WIDTH, height=HEIGHT,
        probes={"paging": PAGING},
    )  # fmt: skip
    assert page["errors"] == []
    paging = page["probes"]["paging"]
    assert paging["first"] == 50 and "rows 1-50 of 64" in paging["info"], paging
    assert paging["second"] == 14 and paging["last"], paging
    # 'wall-0' matches the rows of wall-00 ... wall-09, two labels each: one page
    assert paging["filtered"] == 20 and paging["alone"] and paging["back"], paging
