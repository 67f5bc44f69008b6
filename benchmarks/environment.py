"""Where and with what a suite ran: versions, Python, host, CPU, git commit (for `suite_runs`)."""

from __future__ import annotations

import os
import platform
import socket
import subprocess
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

PACKAGES = (
    "antbench",
    "numpy",
    "numba",
    "scipy",
    "networkx",
    "ompl",
    "matplotlib",
    "dask",
    "distributed",
    "tqdm",
    "psutil",
    "pillow",
)


def package_versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str | None]:
    found: dict[str, str | None] = {}
    for name in packages:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = None
    return found


def cpu_description() -> str:
    """Processor model and logical CPU count, e.g. 'Intel(R) Xeon(R) ... x 2'."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model} x {os.cpu_count()}"


def git_commit(folder: Path | None = None) -> str | None:
    """Commit of the antbench checkout (with '+dirty' for local changes), or None outside git."""
    folder = folder or Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(
            ["git", "-C", str(folder), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(folder), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return f"{head}+dirty" if dirty else head or None


def describe() -> dict[str, Any]:
    versions = package_versions()
    return {
        "antbench_version": versions.get("antbench"),
        "versions": versions,
        "python": sys.version,
        "host": socket.gethostname(),
        "cpu": cpu_description(),
        "git_commit": git_commit(),
    }
