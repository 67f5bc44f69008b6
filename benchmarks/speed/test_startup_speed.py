"""Start-up as users wait for it: whole `antbench` processes, each against `python -c pass` in the
same run (pytest-benchmark; plain `pytest` does not collect this folder).

    pytest benchmarks/speed/test_startup_speed.py                       # measure (5 rounds each)
    pytest benchmarks/speed/test_startup_speed.py --benchmark-disable   # smoke test, one run each

Targets (issue 14; quiet two cores, warm caches): `--help` under 0.3 s, `planners` under 0.5 s,
`maps list` under 0.6 s, `plan ... --json` under 1.5 s for A* and ACO. Figures: docs/running.md,
"Start-up".
"""

from __future__ import annotations

import subprocess
import sys

import pytest

COMMANDS = {
    "help": ["--help"],
    "planners": ["planners"],
    "maps-list": ["maps", "list"],
    "plan-astar": ["plan", "paper-style-20a", "--planner", "astar", "--json"],
    "plan-aco-classic": ["plan", "paper-style-20a", "--planner", "aco-classic", "--json"],
}


def _run(argv: list[str]) -> None:
    done = subprocess.run(argv, capture_output=True, timeout=300)
    assert done.returncode == 0, done.stderr.decode(errors="replace")[-2000:]


def _time(benchmark, argv: list[str]) -> None:
    _run(argv)  # warm the OS's file cache and numba's, outside the timing
    benchmark.pedantic(_run, args=(argv,), rounds=5, iterations=1)


@pytest.mark.benchmark(group="startup")
def test_python_itself_baseline(benchmark):
    _time(benchmark, [sys.executable, "-c", "pass"])


@pytest.mark.benchmark(group="startup")
@pytest.mark.parametrize("name", list(COMMANDS))
def test_antbench_command(benchmark, name):
    _time(benchmark, [sys.executable, "-m", "antbench.benchmarks.cli", *COMMANDS[name]])
