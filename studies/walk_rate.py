"""The bench's real-walk ratios without its assertion, for this checkout and, with `--against`,
another one, interleaved round by round: the figures `measured.walk_rate_ratio_*` (docs/aco.md,
"What a step costs").

    python -m studies.walk_rate                                       # this checkout
    python -m studies.walk_rate --against /work/wt/s6-walk-rate-base  # and a baseline, interleaved

Per colony, exactly `test_real_walk_rate_512_within_1_5x_of_20`'s measurement
(benchmarks/speed/test_colony_scaling.py: its problems, scaled defaults, iterations and rounds):
each round's rate of each size in M ant steps per thread second and their ratio, the median and
range of the rounds' ratios (the median is what the bench judges) and of each size's rates, and
the ant steps at 512x512 (equal in two checkouts when their walks are the same). Each checkout
runs in a process of its own venv (`CHECKOUT/.venv/bin/python`) with this checkout's bench
module, so both run the same measurement; the two take turns within every round, the first
alternating. `--cpu N` keeps both on one CPU: on the shared 2-core VM, unpinned, one checkout's
rates at both sizes were once a third above the other's in all 8 rounds while another session
loaded a core, which the ratio cancels but a comparison of two checkouts' rates does not.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve()
BENCH = HERE.parent.parent / "benchmarks" / "speed" / "test_colony_scaling.py"


def _bench():
    spec = importlib.util.spec_from_file_location("colony_scaling_bench", BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _worker(cpu: int | None) -> int:
    """Read colony names from stdin; for each, one round of the bench's measurement as JSON."""
    if cpu is not None:
        os.sched_setaffinity(0, {cpu})
    bench = _bench()
    for line in sys.stdin:
        name = line.strip()
        rounds, results = bench.real_rounds(
            name, 1, bench.LARGE_ITERATIONS[name], bench.SMALL_SECONDS
        )
        reply = dict(rounds[0], steps=int(results["512"].stats["ant_steps"]))
        print(json.dumps(reply), flush=True)
    return 0


def _start(checkout: Path, cpu: int | None) -> subprocess.Popen:
    python = checkout / ".venv" / "bin" / "python"
    return subprocess.Popen(
        [str(python), str(HERE), "--worker", *([] if cpu is None else [str(cpu)])],
        cwd=checkout,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )


def _ask(worker: subprocess.Popen, name: str) -> dict:
    assert worker.stdin is not None and worker.stdout is not None
    worker.stdin.write(name + "\n")
    worker.stdin.flush()
    line = worker.stdout.readline()
    if not line:
        raise SystemExit(f"studies.walk_rate: the worker for {name} stopped (see its stderr)")
    return json.loads(line)


def _summary(label: str, name: str, rounds: list[dict]) -> str:
    small = [r["20x20"] / 1e6 for r in rounds]
    large = [r["512"] / 1e6 for r in rounds]
    ratios = [r["ratio"] for r in rounds]
    steps = sorted({r["steps"] for r in rounds})
    return (
        f"{label} {name}: ratio median {statistics.median(ratios):.2f} "
        f"[{min(ratios):.2f}-{max(ratios):.2f}]; M steps/s median 20x20 "
        f"{statistics.median(small):.2f} [{min(small):.2f}-{max(small):.2f}], 512x512 "
        f"{statistics.median(large):.2f} [{min(large):.2f}-{max(large):.2f}]; {len(rounds)} "
        f"rounds; steps at 512x512 {steps}"
    )


def main(argv: list[str]) -> int:
    if argv[:1] == ["--worker"]:
        return _worker(int(argv[1]) if len(argv) > 1 else None)
    bench = _bench()
    parser = argparse.ArgumentParser(prog="python -m studies.walk_rate")
    parser.add_argument("--against", type=Path, help="a baseline checkout with its own .venv")
    parser.add_argument("--rounds", type=int, default=bench.REAL_ROUNDS)
    parser.add_argument(
        "--cpu", type=int, help="run both checkouts on this CPU (else where the OS puts them)"
    )
    parser.add_argument("colonies", nargs="*", default=list(bench.COLONIES))
    args = parser.parse_args(argv)
    checkouts = {"this": HERE.parent.parent}
    if args.against is not None:
        checkouts["against"] = args.against.resolve()
    workers = {label: _start(path, args.cpu) for label, path in checkouts.items()}
    rounds: dict[tuple[str, str], list[dict]] = {}
    try:
        for index in range(args.rounds):
            for name in args.colonies:
                order = list(workers) if index % 2 == 0 else list(workers)[::-1]
                for label in order:
                    reply = _ask(workers[label], name)
                    rounds.setdefault((label, name), []).append(reply)
                    print(f"round {index + 1} {label} {name} {json.dumps(reply)}", flush=True)
    finally:
        for worker in workers.values():
            assert worker.stdin is not None
            worker.stdin.close()
            worker.wait()
    for label, path in checkouts.items():
        print(f"{label}: {path}")
    for name in args.colonies:
        for label in workers:
            print(_summary(label, name, rounds[(label, name)]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
