"""Benchmark: time response by exact modal discretisation against scipy.signal.lsim and solve_ivp.

Run from the repository root::

    python benchmarks/time.py

System: examples/park_singh_sec52_hydraulic.yaml (hydraulic mount at #1), 1 s at 10 kHz sampling, input the
firing torque of a four-cylinder four-stroke engine at 800 rpm (26.7 Hz firing frequency) along the file's
excitation. All cases solve the same state-space system (Method II, remainder form) with the same
piecewise-linear input; mountlab's time includes its eigensolution. solve_ivp is run at the loosest
relative tolerance (of 1e-6 ... 1e-11) at which it matches the exact response to 1e-6 of the peak.
Printed: time of each case and the speed-up of mountlab over it, in one process.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.signal import lsim

import mountlab
from mountlab import signals
from mountlab.assembly import extended_system

ROOT = Path(__file__).resolve().parents[1]
SYSTEM_FILE = ROOT / "examples" / "park_singh_sec52_hydraulic.yaml"
DURATION_S, DT_S, RPM = 1.0, 1e-4, 800.0
MATCH = 1e-6  # relative to the peak response


def best_time(run: Callable[[], np.ndarray], repeat: int) -> tuple[float, np.ndarray]:
    best, result = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    assert result is not None
    return best, result


def main() -> int:
    system = mountlab.load(SYSTEM_FILE)
    t = signals.time_grid(DURATION_S, DT_S)
    history = signals.scaled(t, signals.firing_torque(t, RPM, cylinders=4), system.excitation.generalized)

    ext = extended_system(system, "tf")
    a_inv = np.linalg.inv(ext.A)
    a_sys = -a_inv @ ext.B
    b_sys = a_inv @ ext.forcing[0]
    c_sys = np.eye(ext.n_states)[ext.body_rows]

    def exact() -> np.ndarray:
        return mountlab.transient(system, history, "tf").response

    def scipy_lsim() -> np.ndarray:
        _, y, _ = lsim((a_sys, b_sys, c_sys, np.zeros((6, 6))), history.load, t, interp=True)
        return np.asarray(y)

    def ivp(rtol: float) -> Callable[[], np.ndarray]:
        load = history.load

        def rhs(tt: float, p: np.ndarray) -> np.ndarray:
            k = min(int(tt / DT_S), t.size - 2)
            frac = (tt - t[k]) / DT_S
            return a_sys @ p + b_sys @ (load[k] + frac * (load[k + 1] - load[k]))

        def run() -> np.ndarray:
            sol = solve_ivp(rhs, (0.0, t[-1]), np.zeros(ext.n_states), t_eval=t, rtol=rtol, atol=rtol * 1e-6)
            return np.asarray(sol.y[ext.body_rows].T)

        return run

    rows: list[tuple[str, float, np.ndarray]] = []
    t_exact, q_exact = best_time(exact, 5)
    rows.append(("mountlab.transient (exact FOH, modal)", t_exact, q_exact))
    t_lsim, q_lsim = best_time(scipy_lsim, 3)
    rows.append(("scipy.signal.lsim (interp=True)", t_lsim, q_lsim))
    peak = float(np.max(np.abs(q_exact)))
    chosen = None
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11):
        t_ivp, q_ivp = best_time(ivp(rtol), 1)
        if np.max(np.abs(q_ivp - q_exact)) <= MATCH * peak:
            chosen = (rtol, t_ivp, q_ivp)
            break
    if chosen is None:
        print("error: solve_ivp did not match to 1e-6 at any tolerance tried", file=sys.stderr)
        return 1
    rows.append((f"solve_ivp RK45, rtol={chosen[0]:g}", chosen[1], chosen[2]))

    print(
        f"{SYSTEM_FILE.name}: {t.size:,} samples ({DURATION_S:g} s at {1 / DT_S:g} Hz), firing torque at {RPM:g} rpm"
    )
    width = max(len(name) for name, _, _ in rows)
    print(f"{'method':<{width}}  {'time [s]':>9}  {'mountlab speed-up':>17}  {'max diff / peak':>15}")
    for name, seconds, q in rows:
        diff = float(np.max(np.abs(q - q_exact)) / peak)
        print(f"{name:<{width}}  {seconds:>9.4f}  {seconds / t_exact:>17.1f}  {diff:>15.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
