"""Benchmark: reading a 1 MB system file (issue 9, YAML speed).

Run from the repository root::

    python benchmarks/load.py

The file is ``tests/fixtures/good_minimal.yaml`` with its first mount repeated 5,100 times (about 1 MB).
Printed: the best of 3 wall times of mountlab's reader (values and line map), ruamel.yaml's round-trip
loader (what mountlab used before) and ruamel.yaml's pure-Python safe loader, in the same process, as
ratios to mountlab's reader.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from ruamel.yaml import YAML

from mountlab.io._yaml import parse_document

ROOT = Path(__file__).resolve().parents[1]
GOOD = ROOT / "tests" / "fixtures" / "good_minimal.yaml"
MOUNTS = 5100
REPEATS = 3


def many_mounts(n: int) -> str:
    good = GOOD.read_text(encoding="utf-8")
    head, mounts = good.split("mounts:\n")
    block = mounts.split('  - name: "2"')[0]
    return head + "mounts:\n" + "".join(block.replace('name: "1"', f'name: "m{i}"') for i in range(n))


def best(call: Callable[[], object]) -> float:
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    text = many_mounts(MOUNTS)
    cases = {
        "mountlab reader (values + line map)": lambda: parse_document(text, "yaml", "big.yaml"),
        "ruamel.yaml round-trip (before)": lambda: YAML(typ="rt").load(text),
        "ruamel.yaml safe, pure Python": lambda: YAML(typ="safe", pure=True).load(text),
    }
    times = {name: best(call) for name, call in cases.items()}
    base = times["mountlab reader (values + line map)"]
    print(f"{len(text) / 1e6:.2f} MB YAML, {MOUNTS} mounts, best of {REPEATS}")
    print(f"{'case':40s} {'time [s]':>9s} {'/ mountlab':>11s}")
    for name, elapsed in times.items():
        print(f"{name:40s} {elapsed:9.3f} {elapsed / base:11.2f}")


if __name__ == "__main__":
    main()
