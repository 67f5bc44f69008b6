"""Run the `scale` suite (benchmarks/suites/scale.toml), with MovingAI's own maps added where
../shared holds them (issue 23).

    python -m studies.scale_suite -o scale.db                 # the suite as shipped, plus MovingAI
    python -m studies.scale_suite -o scale.db --seeds 2       # a reduced run: seeds 0 and 1

A shipped suite must read in a clone without ../shared (the tests read every one), so MovingAI's
maps are not in scale.toml: this writes the suite with them appended (one problem of each map's
last bucket; `random512-10-0`, `8room_000` and `Berlin_0_512` are kept aside and never added)
into a temporary folder and runs it with `--map-root` on their folder. The suite keeps its name,
so its trials have the shipped suite's keys and `--resume` adds seeds to a reduced run.
Every other argument goes to `antbench run`.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from antbench.benchmarks.suite import packaged_suites

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("ANTBENCH_SHARED", ROOT.parent / "shared"))
KEPT_ASIDE = ("random512-10-0", "8room_000", "Berlin_0_512")  # independent checks only
# (scenario file, its last bucket): one problem of the longest bucket of each
MOVINGAI = (("arena2.map.scen", 90), ("maze512-1-0.map.scen", 1211))


def suite_text(seeds: int | None, movingai: Path | None) -> str:
    text = packaged_suites()["scale"].read_text(encoding="utf-8")
    if seeds is not None:
        text = re.sub(r"(?m)^seeds = \d+$", f"seeds = {seeds}", text, count=1)
    if movingai is not None:
        planners = text.index("[[planners]]")
        entries = "".join(
            f'[[maps]]\nscenario = "{movingai / scen}"\nfamily = "movingai"\n'
            f"buckets = [{bucket}, {bucket}]\nsample = 1\n\n"
            for scen, bucket in MOVINGAI
            if (movingai / scen).is_file() and not scen.startswith(KEPT_ASIDE)
        )
        text = text[:planners] + entries + text[planners:]
    return text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, help="run seeds 0 .. N-1 only (a reduced run)")
    args, rest = parser.parse_known_args(argv)
    folder = SHARED / "maps" / "movingai"
    movingai = folder if folder.is_dir() else None
    if movingai is None:
        sys.stderr.write(f"studies.scale_suite: no MovingAI maps in {folder}: the suite alone\n")
    with tempfile.TemporaryDirectory() as tmp:
        suite = Path(tmp) / "scale.toml"
        suite.write_text(suite_text(args.seeds, movingai), encoding="utf-8")
        command = [sys.executable, "-m", "antbench.benchmarks.cli", "run", str(suite), *rest]
        if movingai is not None:
            command += ["--map-root", str(movingai)]
        return subprocess.call(command)


if __name__ == "__main__":
    raise SystemExit(main())
