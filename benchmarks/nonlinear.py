"""Nonlinear transient: time per simulated second, against solve_ivp on the same equations.

Tip-in of examples/tip_in.yaml (0 -> 1450 N*m in 80 ms from load case curb, 0.4 s). Baselines measured
in the same process on the same right-hand side: scipy Radau with a finite-difference Jacobian, and the
explicit DOP853.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import mountlab
from mountlab import signals
from mountlab.analysis._nonlinear_time import ABS_SCALE, DEFAULT_RTOL, _equations, nonlinear_transient

DURATION = 0.4


def main() -> None:
    system = mountlab.load(Path(__file__).resolve().parents[1] / "examples" / "tip_in.yaml")
    t = signals.time_grid(DURATION, 1e-3)
    history = signals.scaled(t, signals.step(t, 1450.0, 0.0, 0.08), system.excitation.generalized)
    start = time.perf_counter()
    result = nonlinear_transient(system, "curb", history)
    ours = time.perf_counter() - start
    eq, _, _ = _equations(system, "curb", history)
    y0 = np.zeros(2 * eq.n + eq.a.shape[0])
    rows = [("mountlab (Radau, analytic Jacobian)", ours, result.steps)]
    for name, kwargs in (("solve_ivp Radau, finite-difference Jacobian", {"method": "Radau"}),
                         ("solve_ivp DOP853 (explicit)", {"method": "DOP853"})):  # fmt: skip
        start = time.perf_counter()
        sol = solve_ivp(
            eq.rhs, (0.0, DURATION), y0, rtol=DEFAULT_RTOL, atol=DEFAULT_RTOL * ABS_SCALE, **kwargs
        )
        rows.append((name, time.perf_counter() - start, sol.t.size - 1))
    print(f"tip_in.yaml, case curb, {DURATION} s simulated, rtol {DEFAULT_RTOL:g}")
    print(f"{'integration':48s} {'s per simulated s':>18s} {'steps':>7s} {'/ mountlab':>10s}")
    for name, seconds, steps in rows:
        print(f"{name:48s} {seconds / DURATION:18.2f} {steps:7d} {seconds / ours:10.2f}")


if __name__ == "__main__":
    main()
