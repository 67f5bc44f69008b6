"""`antbench report`'s work in a fresh process of its own, measured as its targets are stated: the
time after the imports (wall and CPU, the drawing workers' CPU included), the whole process's CPU
and peak memory. Shared by test_report_speed.py (issue 22: the default suite's report within
10 s on two free cores) and test_report_scale.py (issue 23: 10,000 trials within 30 s and
500 MB).

The targets are "on two free cores", and the machine the suite runs on is shared: the wall time
measured under other jobs says little, the CPU time does not depend on them (much). On two free
cores the report's wall time is at least its CPU time over two (the figures are drawn in two
worker processes while the parent works out the tables) and at least the parent's own CPU time
(its part is serial): `free_two_core_seconds` is that bound, the one the targets are judged on.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import psutil

# The report in a process of its own, so that its memory is the report's, not what the test
# process (the speed suite's other benchmarks, their arenas and caches) holds; it prints the
# report's own wall and CPU time after its imports (its own CPU and that of its drawing workers,
# which it has waited for when build_report returns).
REPORT_IN_A_PROCESS = """
import resource, sys, time
from antbench.report.build import build_report

def cpu(who):
    usage = resource.getrusage(who)
    return usage.ru_utime + usage.ru_stime

own, workers = cpu(resource.RUSAGE_SELF), cpu(resource.RUSAGE_CHILDREN)
started = time.perf_counter()
written = build_report(sys.argv[1], sys.argv[2])
seconds = time.perf_counter() - started
own, workers = cpu(resource.RUSAGE_SELF) - own, cpu(resource.RUSAGE_CHILDREN) - workers
print(seconds, own, workers, len(written))
"""


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _pss(process: psutil.Process) -> int:
    """Proportional set size: each page shared by n processes counts 1/n in each (forked drawing
    workers share most of the parent's pages), so the sum over processes is their memory."""
    return process.memory_full_info().pss


def report_in_a_process(store: Path, out: Path, every_s: float = 0.02) -> dict[str, float]:
    """Build the report in a fresh Python process; sample (every `every_s`) the largest resident
    memory of that process alone and of it with its drawing workers. Summing the workers' RSS
    counts the pages they share with it (forked) once per process: an upper bound; summing their
    proportional set sizes (PSS) counts each page once: the memory the report holds.

    Returns seconds (wall, after imports), cpu_seconds (after imports, the parent's and its
    workers' user + sys), parent_cpu_seconds, whole_cpu_seconds (the whole process from its
    start, imports included, with its workers), free_two_core_seconds (see the module's
    docstring), whole_seconds (wall of the whole process, start to exit, as `time antbench
    report` gives it), whole_free_two_core_seconds (the bound for the whole command: the CPU
    before the report's work, serial, plus free_two_core_seconds), files, own_mb and total_mb."""
    before = _children_cpu()
    started = time.perf_counter()
    proc = psutil.Popen(
        [sys.executable, "-c", REPORT_IN_A_PROCESS, str(store), str(out)],
        stdout=subprocess.PIPE,
        text=True,
    )
    own_mb = total_mb = pss_mb = 0.0
    while proc.poll() is None:
        try:
            workers = proc.children(recursive=True)
            own = proc.memory_info().rss
            children = sum(c.memory_info().rss for c in workers)
            pss = _pss(proc) + sum(_pss(c) for c in workers)
        except psutil.Error:  # a worker that ended between the listing and the read
            time.sleep(every_s)
            continue
        own_mb = max(own_mb, own / 1e6)
        total_mb = max(total_mb, (own + children) / 1e6)
        pss_mb = max(pss_mb, pss / 1e6)
        time.sleep(every_s)
    stdout, _ = proc.communicate()
    whole_seconds = time.perf_counter() - started
    assert proc.returncode == 0, stdout
    whole_cpu = _children_cpu() - before  # the report process and the workers it waited for
    seconds, parent_cpu, workers_cpu, files = stdout.split()[-4:]
    cpu = float(parent_cpu) + float(workers_cpu)
    free_two_cores = max(cpu / 2, float(parent_cpu))
    return {
        "seconds": float(seconds),
        "cpu_seconds": cpu,
        "parent_cpu_seconds": float(parent_cpu),
        "whole_cpu_seconds": whole_cpu,
        "free_two_core_seconds": free_two_cores,
        "whole_seconds": whole_seconds,
        # the whole command on two free cores: its start and imports run in the parent alone,
        # before the drawing workers exist
        "whole_free_two_core_seconds": whole_cpu - cpu + free_two_cores,
        "files": int(files),
        "own_mb": own_mb,
        "total_mb": total_mb,
        "pss_mb": pss_mb,
    }


# the load average under which the machine counts as having two free cores for the report: its
# own parent and two workers are not yet running when it is read
FREE_LOAD = 0.5


def check_on_free_cores(request, bound_s: float, target_s: float, what: str) -> str:
    """Assert `bound_s` <= `target_s` when the run is timed and the machine is free (1-minute
    load average under FREE_LOAD when called); otherwise say why it is only recorded. Returns the
    sentence printed beside the figures."""
    load = os.getloadavg()[0]
    if request.config.getoption("benchmark_disable", False):
        return f"{what}: smoke run, not checked"
    if load >= FREE_LOAD:
        return f"{what}: not checked, load average {load:.1f} (no two free cores)"
    assert bound_s <= target_s, f"{what}: {bound_s:.1f} s on two free cores > {target_s:g} s"
    return f"{what}: {bound_s:.1f} s <= {target_s:g} s, checked at load {load:.1f}"
