"""The modified colony's stages counted in iterations alone against iterations or seconds
(`stage_clock`), paired, in one run (docs/aco.md, "Scale"):

    python -m studies.stage_clock -o stage.db        # then the per-map comparison is printed

Four maps where the scaled budget rule plans far more iterations than the 5 s budget runs: the
generated 200x200 random and concave-trap maps, the 512x512 random map, and MovingAI's `arena2`
(its last bucket, from ../shared, when it is there); 5 seeds. Every other argument goes to
`antbench run`.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("ANTBENCH_SHARED", ROOT.parent / "shared"))
ARENA = SHARED / "maps" / "movingai" / "arena2.map.scen"
LABELS = ("stages by iterations", "stages by budget")

HEAD = """name = "stage-clock"
description = "aco-modified at its scaled rule and 5 s: stages by iterations or by budget"
seeds = 5
timeout = 60

[report]
pheromone = "none"

[motion]
connectivity = 8
corner_cutting = false

[budget]
seconds = 5
"""
GENERATED = "".join(
    f'\n[[maps]]\ngenerator = "{kind}"\nheight = {n}\nwidth = {n}\nseeds = [1]\n{extra}'
    for kind, n, extra in (
        ("concave-traps", 200, ""),
        ("random", 200, "params = { density = 0.2 }\n"),
        ("random", 512, "params = { density = 0.2 }\n"),
    )
)
PLANNERS = "".join(
    f'\n[[planners]]\nplanner = "aco-modified"\nlabel = "{label}"\n'
    f'params = {{ budget_rule = "scaled", stage_clock = "{clock}" }}\n'
    for label, clock in zip(LABELS, ("iterations", "budget"), strict=True)
)


def suite_text(arena: Path | None) -> str:
    maps = GENERATED
    if arena is not None:
        maps = (
            f'\n[[maps]]\nscenario = "{arena}"\nfamily = "movingai"\nbuckets = [90, 90]\n'
            "sample = 1\n" + maps
        )
    return HEAD + maps + PLANNERS


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="stage-clock.db")
    args, rest = parser.parse_known_args(argv)
    arena = ARENA if ARENA.is_file() else None
    if arena is None:
        sys.stderr.write(f"studies.stage_clock: no {ARENA}: the generated maps only\n")
    cli = [sys.executable, "-m", "antbench.benchmarks.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        suite = Path(tmp) / "stage-clock.toml"
        suite.write_text(suite_text(arena), encoding="utf-8")
        command = [*cli, "run", str(suite), "-o", args.output, *rest]
        if arena is not None:
            command += ["--map-root", str(arena.parent)]
        status = subprocess.call(command)
    if status != 0:
        return status
    baseline, candidate = LABELS
    compare = ["compare", args.output, "--baseline", baseline, "--candidate", candidate]
    return subprocess.call([*cli, *compare, "--per-map"])


if __name__ == "__main__":
    raise SystemExit(main())
