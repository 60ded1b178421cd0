"""Benchmark: start-up time of the CLI against ``python -c "import numpy"`` (issue 10).

Run from the repository root::

    python benchmarks/startup.py

Each command runs in a fresh subprocess (the same interpreter as this script, its ``mountlab`` console
script beside it), best of 5 wall times after one warm-up run that fills the OS file cache. The baseline
``python -c "import numpy"`` is measured in the same run, so the ratios compare like with like on a
loaded machine. Printed: a table of the best time [ms] and its ratio to the numpy import.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "park_singh_sec52_hydraulic.yaml"
REPEATS = 5


def _mountlab() -> list[str]:
    script = Path(sys.executable).with_name("mountlab")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-c", "from mountlab.cli import main; main()"]


def best_of(command: list[str], repeats: int = REPEATS) -> float:
    """Best wall time [s] of ``repeats`` runs (after one warm-up); the command must exit 0."""
    subprocess.run(command, check=True, capture_output=True, cwd=ROOT)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    cli = _mountlab()
    cases = [
        ('python -c "import numpy"', [sys.executable, "-c", "import numpy"]),
        ("mountlab --help", [*cli, "--help"]),
        ("mountlab validate EXAMPLE", [*cli, "validate", str(EXAMPLE)]),
        ("mountlab modes EXAMPLE --json", [*cli, "modes", str(EXAMPLE), "--json"]),
    ]
    results = [(label, best_of(command)) for label, command in cases]
    baseline = results[0][1]
    print(f"start-up, best of {REPEATS} (subprocess wall time); EXAMPLE = {EXAMPLE.relative_to(ROOT)}")
    print(f"{'command':<34} {'time [ms]':>10} {'/ import numpy':>15}")
    for label, seconds in results:
        print(f"{label:<34} {1e3 * seconds:>10.1f} {seconds / baseline:>15.2f}")


if __name__ == "__main__":
    main()
