"""Benchmark: start-up time of the CLI against ``python -c "import numpy"`` (issue 10).

Run from the repository root::

    python benchmarks/startup.py

Each command runs in a fresh subprocess (the same interpreter as this script, its ``mountlab`` console
script beside it), best of 5 wall times after one warm-up run that fills the OS file cache. The baseline
``python -c "import numpy"`` is measured in the same run, so the ratios compare like with like on a
loaded machine. Printed: a table of the best wall time [ms] and its ratio to the numpy import, and the
same for the child's CPU time (user + system), which leaves out the waits for a core on a shared machine.

The children run without ``PYTHONDONTWRITEBYTECODE`` (set on some sandboxes and CI images), so the
warm-up run writes the bytecode cache as a user's first run does; with it set, every start recompiles
mountlab's sources (about 0.2 s here), which is not what a user's second start costs.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "park_singh_sec52_hydraulic.yaml"
REPEATS = 5
ENV = {key: value for key, value in os.environ.items() if key != "PYTHONDONTWRITEBYTECODE"}


def _mountlab() -> list[str]:
    script = Path(sys.executable).with_name("mountlab")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-c", "from mountlab.cli import main; main()"]


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def best_of(command: list[str], repeats: int = REPEATS) -> tuple[float, float]:
    """Best wall time [s] and best CPU time [s] (user + system of the child) of ``repeats`` runs (after
    one warm-up); the command must exit 0. On a shared machine the CPU time leaves out the waits for a
    core that inflate the wall time."""
    subprocess.run(command, check=True, capture_output=True, cwd=ROOT, env=ENV)
    walls, cpus = [], []
    for _ in range(repeats):
        cpu, start = _children_cpu(), time.perf_counter()
        subprocess.run(command, check=True, capture_output=True, cwd=ROOT, env=ENV)
        walls.append(time.perf_counter() - start)
        cpus.append(_children_cpu() - cpu)
    return min(walls), min(cpus)


def main() -> None:
    cli = _mountlab()
    cases = [
        ('python -c "import numpy"', [sys.executable, "-c", "import numpy"]),
        ("mountlab --help", [*cli, "--help"]),
        ("mountlab validate EXAMPLE", [*cli, "validate", str(EXAMPLE)]),
        ("mountlab modes EXAMPLE --json", [*cli, "modes", str(EXAMPLE), "--json"]),
    ]
    results = [(label, *best_of(command)) for label, command in cases]
    wall0, cpu0 = results[0][1], results[0][2]
    print(
        f"start-up, best of {REPEATS} (subprocess wall and CPU time); EXAMPLE = {EXAMPLE.relative_to(ROOT)}"
    )
    print(f"{'command':<34} {'wall [ms]':>10} {'/ import numpy':>15} {'CPU [ms]':>10} {'/ import numpy':>15}")
    for label, wall, cpu in results:
        print(f"{label:<34} {1e3 * wall:>10.1f} {wall / wall0:>15.2f} {1e3 * cpu:>10.1f} {cpu / cpu0:>15.2f}")


if __name__ == "__main__":
    main()
