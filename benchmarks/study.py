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
import logging
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # tiny matrices: threads only cost on a shared machine


import numpy as np

import mountlab
from mountlab.design._sampling import sample_values
from mountlab.design._study import evaluate_chunk, prepare, study
from mountlab.design._variants import apply_values
from mountlab.io.study_file import loads_study
from mountlab.io.study_output import ParquetStore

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
    return loads_study(STUDY.format(samples=samples), file="benchmark", folder=ROOT / "examples")


def loop_rate(n: int) -> float:
    spec = spec_for(n)
    values = sample_values(spec.sampler, spec.parameters)
    start = time.perf_counter()
    for row in values:
        mountlab.modes(apply_values(spec.system, spec.parameters, row), "mechanical")
    return n / (time.perf_counter() - start)


def kernel_rate(n: int, chunk: int = 4096) -> float:
    spec = spec_for(n)
    kernel, _ = prepare(spec)
    values = sample_values(spec.sampler, spec.parameters)
    evaluate_chunk(kernel, 0, values[:64])  # warm up
    start = time.perf_counter()
    for lo in range(0, n, chunk):
        evaluate_chunk(kernel, lo, values[lo : lo + chunk])
    return n / (time.perf_counter() - start)


def study_rate(n: int, **options: object) -> float:
    spec = spec_for(n)
    start = time.perf_counter()
    study(spec, chunk=4096, **options)  # type: ignore[arg-type]
    return n / (time.perf_counter() - start)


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
        for _ in range(args.repeat):
            print(
                f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores "
                "(shared machine: rates are noisy)"
            )
            ratios()
    large(args.variants or (1_000_000 if args.full else 0))
    sys.stdout.flush()


def floor_rate(n: int) -> float:
    """numpy.linalg.eig alone over the chunks' first-order matrices: the kernel's floor."""
    from mountlab.design._batched import assemble

    spec = spec_for(n)
    kernel, _ = prepare(spec)
    values = sample_values(spec.sampler, spec.parameters)
    stacks = [assemble(kernel.plan, values[lo : lo + 4096]) for lo in range(0, n, 4096)]
    systems = [-np.linalg.solve(s.a, s.b) for s in stacks]
    start = time.perf_counter()
    for x in systems:
        np.linalg.eig(x)
    return n / (time.perf_counter() - start)


def ratios() -> None:
    loop = loop_rate(300)
    rows = [("loop over mountlab.modes", loop)]
    rows.append(("floor: numpy eig alone", floor_rate(32768)))
    rows.append(("batched kernel, 1 process", kernel_rate(32768)))
    rows.append(("processes, 2 workers", study_rate(131072, executor="processes", workers=2)))
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster),
    ):
        rows.append(
            ("dask, 2 workers", study_rate(131072, executor="dask", scheduler=cluster.scheduler_address))
        )
    print(f"{'':28s} {'designs/s':>11s} {'x loop':>8s}")
    for name, rate in rows:
        print(f"{name:28s} {rate:11,.0f} {rate / loop:8.1f}")


def large(n_large: int) -> None:
    if n_large:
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
