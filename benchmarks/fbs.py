"""Benchmark: LM-FBS of the measured-receiver example, vectorised over frequency (issue 13).

Run from the repository root::

    python benchmarks/fbs.py

The system is ``examples/measured/vehicle_frf.yaml`` (a powertrain on three mounts on a measured vehicle
body, 9 interface dofs), on its measured grid repeated to 2,000 frequencies by interpolation. Printed: the
best of 5 wall times of :func:`mountlab.paths` (source solve, FBS, path contributions), of the FBS kernel
alone (:func:`mountlab.analysis._fbs.lm_fbs`), and, as the baseline measured in the same process, of the
same kernel written as a Python loop over the frequencies (one small solve each), as ratios to it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import mountlab
from mountlab.analysis._fbs import lm_fbs, signed_boolean

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "measured" / "vehicle_frf.yaml"
REPEATS = 5
N_F = 2000


def best(func: Callable[[], object]) -> float:
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    system = mountlab.load(EXAMPLE)
    f = np.linspace(2.0, 200.0, N_F)
    rng = np.random.default_rng(1)
    n, n_c = 30, 9
    y = rng.normal(size=(N_F, n, n)) + 1j * rng.normal(size=(N_F, n, n))
    y = y + np.swapaxes(y, 1, 2)
    b = signed_boolean(n, [(i, i + n_c) for i in range(n_c)])
    yb, yf = y @ b.T, y[:, :, :1]

    def loop() -> None:
        for k in range(N_F):
            lam = np.linalg.solve(b @ yb[k], b @ yf[k])
            _ = yf[k] - yb[k] @ lam

    baseline = best(loop)
    kernel = best(lambda: lm_fbs(yb, yf, b))
    whole = best(lambda: mountlab.paths(system, f))
    print(f"{N_F} frequencies, {n} dofs, {n_c} interface dofs")
    print(f"baseline (Python loop over frequencies): {1e3 * baseline:.1f} ms")
    print(f"lm_fbs, stacked solves: {1e3 * kernel:.1f} ms = {kernel / baseline:.3f} x baseline")
    print(f"mountlab.paths on the example: {1e3 * whole:.1f} ms = {whole / baseline:.3f} x baseline")


if __name__ == "__main__":
    main()
