"""Designs per second of a study of the Method III hydraulic example (modes + KE fractions + MAC tracking).

Baseline: a plain loop that builds each variant and calls ``mountlab.modes`` (which computes the KE
fractions), measured in the same run. Then the batched kernel in this process, ``processes`` with 2
workers and an embedded Dask ``LocalCluster`` with 2 workers, as ratios to the loop; finally a
10^6-variant study with 2 worker processes written to Parquet (``--full`` only, or ``--variants N``).

The machine is shared: the rates vary from run to run by tens of per cent with the other users' load
(the load average is printed). Run as ``python benchmarks/study.py [--full]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # tiny matrices: threads only cost on a shared machine


import numpy as np
from numpy.typing import NDArray

import mountlab
from mountlab.design._study import evaluate_chunk, prepare, study

# Spawned workers import this module again (as __mp_main__): what only the parent needs (the study
# file reader with pydantic and ruamel, Parquet output, sampling) is imported inside the functions, so
# that a worker imports what a worker of `mountlab study` does (0.4 s of CPU each, not 0.6 s).

ROOT = Path(__file__).resolve().parents[1]
STUDY = """
system: park_singh_sec52_hydraulic.yaml
method: mechanical
sampler: {{kind: random, samples: {samples}, seed: 7}}
parameters:
  - {{field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}}
  - {{field: "mounts[*].u", kind: scale, distribution: uniform, low: 0.85, high: 1.15, common: true}}
  - {{field: "mounts[2].position.z", kind: offset, distribution: uniform, low: -3 mm, high: 3 mm}}
  - {{field: "body.mass", kind: scale, distribution: uniform, low: 0.97, high: 1.03}}
outputs: [modes]
"""


def spec_for(samples: int) -> mountlab.StudySpec:
    from mountlab.io.study_file import loads_study

    return loads_study(STUDY.format(samples=samples), file="benchmark", folder=ROOT / "examples")


def _timed(fn: Callable[[], object]) -> tuple[float, float]:
    """Wall-clock and CPU seconds of ``fn()`` (this process's CPU time: less sensitive to other users)."""
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


def single_process_rates(rounds: int = 4, loop_designs: int = 100, chunk: int = 4096) -> dict[str, Rate]:
    """Loop, eig floor and batched kernel, interleaved round by round so that all three see the same load.

    Each round: ``loop_designs`` designs through ``mountlab.modes``, numpy's stacked ``eig`` on two
    chunks' first-order matrices, and ``evaluate_chunk`` on the same two chunks (modes + KE + tracking).
    """
    from mountlab.design._batched import assemble
    from mountlab.design._sampling import sample_values
    from mountlab.design._variants import apply_values

    spec = spec_for(2 * chunk)
    kernel, _ = prepare(spec)
    values = sample_values(spec.sampler, spec.parameters)
    chunks = [values[lo : lo + chunk] for lo in range(0, values.shape[0], chunk)]
    systems = []
    for part in chunks:
        s = assemble(kernel.plan, part)
        systems.append(-np.linalg.solve(s.a, s.b))
    evaluate_chunk(kernel, 0, values[:64])  # warm up
    totals = {name: [0, 0.0, 0.0] for name in ("loop", "floor", "kernel")}

    def add(name: str, designs: int, fn: Callable[[], object]) -> None:
        wall, cpu = _timed(fn)
        totals[name][0] += designs
        totals[name][1] += wall
        totals[name][2] += cpu

    def loop(rows: NDArray[np.float64]) -> None:
        for x in rows:
            mountlab.modes(apply_values(spec.system, spec.parameters, x), "mechanical")

    for r in range(rounds):
        rows = values[(r * loop_designs) % values.shape[0] :][:loop_designs]
        add("loop", rows.shape[0], lambda rows=rows: loop(rows))
        add("floor", values.shape[0], lambda: [np.linalg.eig(x) for x in systems])
        add("kernel", values.shape[0], lambda: [evaluate_chunk(kernel, 0, part) for part in chunks])
    return {name: Rate(n / wall, n / cpu) for name, (n, wall, cpu) in totals.items()}


@dataclass(frozen=True)
class Rate:
    """Two rates [designs/s]: wall clock and per CPU second of this process (executors: whole study and
    steady state, both wall clock)."""

    wall: float
    cpu: float


def study_rate(n: int, **options: object) -> Rate:
    """Designs/s of a whole study (start-up, sampling and summary included) and in steady state.

    Steady state: the variants finished after the first chunk over the time from the first chunk's end
    to the last chunk's (the progress callback's times), i.e. what the workers deliver once running.
    """
    spec = spec_for(n)
    stamps: list[tuple[float, int]] = []
    start = time.perf_counter()
    study(spec, chunk=4096, progress=lambda done, _: stamps.append((time.perf_counter(), done)), **options)  # type: ignore[arg-type]
    whole = n / (time.perf_counter() - start)
    (t0, d0), (t1, d1) = stamps[1], stamps[-1]  # stamps[0]: the call before any chunk
    return Rate(whole, (d1 - d0) / (t1 - t0))


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--full", action="store_true", help="also time a 10^6-variant study")
    parser.add_argument("--variants", type=int, default=None, help="variants of the large study")
    parser.add_argument("--large-only", action="store_true", help="only the large study")
    parser.add_argument("--repeat", type=int, default=1, help="print the ratio table this many times")
    args = parser.parse_args()
    if not args.large_only:
        tables = []
        for _ in range(args.repeat):
            print(
                f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores "
                "(shared machine: rates are noisy)"
            )
            tables.append(ratios())
        if args.repeat > 1:
            print(f"median of {args.repeat} tables (designs/s and x loop):")
            for name in tables[0]:
                wall, ratio = (float(np.median([t[name][k] for t in tables])) for k in (0, 1))
                print(f"  {name:28s} whole study {wall:10,.0f} {ratio:6.1f}x")
    large(args.variants or (1_000_000 if args.full else 0))
    sys.stdout.flush()


def ratios() -> dict[str, tuple[float, float]]:
    """Print the table; return each executor's whole-study rate and its ratio to the loop."""
    single = single_process_rates()
    loop = single["loop"]
    rows = [
        ("loop over mountlab.modes", single["loop"]),
        ("floor: numpy eig alone", single["floor"]),
        ("batched kernel, 1 process", single["kernel"]),
    ]
    # The executors: wall clock of a whole study (worker start-up, sampling, summary included) and in
    # steady state; their CPU time is in other processes. Each is compared with the loop's rate measured
    # right before and right after it (their mean), so that a change of the machine's speed between the
    # table's rows (other users) does not enter the ratio.
    bracket = loop_rate()
    executors = [("processes, 2 workers", study_rate(131072, executor="processes", workers=2))]
    after = loop_rate()
    loops = [0.5 * (bracket + after)]
    from distributed import Client

    from mountlab.design._executors import embedded_cluster

    # The cluster `--executor dask` embeds, started before the clock (its start-up is not the study's).
    with embedded_cluster(2) as cluster, Client(cluster):
        executors.append(
            ("dask, 2 workers", study_rate(131072, executor="dask", scheduler=cluster.scheduler_address))
        )
    loops.append(0.5 * (after + loop_rate()))
    print(f"{'':28s} {'designs/s':>10s} {'x loop':>7s} {'per CPU-s':>10s} {'x loop':>7s}")
    for name, r in rows:
        print(f"{name:28s} {r.wall:10,.0f} {r.wall / loop.wall:7.1f} {r.cpu:10,.0f} {r.cpu / loop.cpu:7.1f}")
    print(
        f"{'':28s} {'whole study':>11s} {'x loop':>6s} {'steady':>10s} {'x loop':>7s}  (designs/s, wall clock; "
        "x loop: against the loop run just before and after)"
    )
    for (name, r), base in zip(executors, loops, strict=True):
        print(
            f"{name:28s} {r.wall:11,.0f} {r.wall / base:6.1f} {r.cpu:10,.0f} {r.cpu / base:7.1f}"
            f"  (loop {base:,.0f}/s)"
        )
    return {name: (r.wall, r.wall / base) for (name, r), base in zip(executors, loops, strict=True)}


def loop_rate(designs: int = 300) -> float:
    """Designs/s of the plain loop over ``mountlab.modes`` (wall clock), on fresh variants."""
    from mountlab.design._sampling import sample_values
    from mountlab.design._variants import apply_values

    spec = spec_for(designs)
    values = sample_values(spec.sampler, spec.parameters)
    start = time.perf_counter()
    for x in values:
        mountlab.modes(apply_values(spec.system, spec.parameters, x), "mechanical")
    return designs / (time.perf_counter() - start)


def large(n_large: int) -> None:
    if n_large:
        from mountlab.io.study_output import ParquetStore

        spec = spec_for(n_large)
        with tempfile.TemporaryDirectory() as folder:
            store = ParquetStore(folder, spec.identity, n_large, 4096)
            start = time.perf_counter()
            result = study(spec, executor="processes", workers=2, chunk=4096, sink=store)
            elapsed = time.perf_counter() - start
            size = sum(f.stat().st_size for f in Path(folder).iterdir())
        print(
            f"{n_large:,}-variant study, 2 processes, Parquet: {elapsed:.1f} s ({n_large / elapsed:,.0f} designs/s), "
            f"{result.chunks} chunks, {size / 1e6:.0f} MB, {result.summary.n_ambiguous} ambiguous"
        )


if __name__ == "__main__":
    main()
