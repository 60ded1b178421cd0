"""Nonlinear transient: time per simulated second, against solve_ivp on the same equations.

Tip-in of examples/tip_in.yaml (0 -> 1450 N*m in 80 ms from load case curb, 0.4 s), as the file is and
with every stop 100 times stiffer (a hard snubber), and with a fast Maxwell branch on the u axes (an
internal state with a 10 us relaxation time: stiff equations). Baselines measured in the same
process on the same right-hand side: scipy Radau with a finite-difference Jacobian, and the explicit
DOP853.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import mountlab
from mountlab import signals
from mountlab.analysis._nonlinear_time import ABS_SCALE, DEFAULT_RTOL, _equations, nonlinear_transient
from mountlab.model.curves import Stop, StopCurve

DURATION = 0.4
STIFF = 100.0
TAU = 1e-5  # s: a fast relaxation (eigenvalue about -1/tau) makes the equations stiff


def _harder(system: mountlab.System, factor: float) -> mountlab.System:
    def stop(s: Stop | None) -> Stop | None:
        return None if s is None else Stop(s.clearance, s.rate * factor)

    mounts = []
    for mount in system.mounts:
        curves = tuple(
            StopCurve(c.rate, stop(c.positive), stop(c.negative)) if isinstance(c, StopCurve) else c
            for c in mount.curves
        )
        mounts.append(dataclasses.replace(mount, curves=curves))
    return dataclasses.replace(system, mounts=tuple(mounts))


def _fast_branch(system: mountlab.System, tau: float) -> mountlab.System:
    """Every Kelvin-Voigt u axis gets a Maxwell branch (k/2, relaxation time tau): a stiff internal state."""
    mounts = []
    for mount in system.mounts:
        u, v, w = mount.elements
        if isinstance(u, mountlab.KelvinVoigt):
            u = mountlab.Maxwell(u.k, ((0.5 * u.k, 0.5 * u.k * tau),))
        mounts.append(dataclasses.replace(mount, elements=(u, v, w)))
    return dataclasses.replace(system, mounts=tuple(mounts))


def _run(label: str, system: mountlab.System) -> None:
    t = signals.time_grid(DURATION, 1e-3)
    history = signals.scaled(t, signals.step(t, 1450.0, 0.0, 0.08), system.excitation.generalized)
    start = time.perf_counter()
    result = nonlinear_transient(system, "curb", history)
    ours = time.perf_counter() - start
    eq, _, _ = _equations(system, "curb", history)
    y0 = np.zeros(2 * eq.n + eq.a.shape[0])
    rows = [("mountlab (Radau, analytic Jacobian, events)", ours, result.steps)]
    for name, kwargs in (("solve_ivp Radau, finite-difference Jacobian", {"method": "Radau"}),
                         ("solve_ivp DOP853 (explicit)", {"method": "DOP853"})):  # fmt: skip
        start = time.perf_counter()
        sol = solve_ivp(
            eq.rhs, (0.0, DURATION), y0, rtol=DEFAULT_RTOL, atol=DEFAULT_RTOL * ABS_SCALE, **kwargs
        )
        rows.append((name, time.perf_counter() - start, sol.t.size - 1))
    print(f"{label}: {DURATION} s simulated, rtol {DEFAULT_RTOL:g}")
    print(f"  {'integration':46s} {'s per simulated s':>18s} {'steps':>7s} {'/ mountlab':>10s}")
    for name, seconds, steps in rows:
        print(f"  {name:46s} {seconds / DURATION:18.2f} {steps:7d} {seconds / ours:10.2f}")


def main() -> None:
    system = mountlab.load(Path(__file__).resolve().parents[1] / "examples" / "tip_in.yaml")
    _run("tip_in.yaml, case curb", system)
    _run(f"tip_in.yaml, case curb, stops {STIFF:g} x stiffer", _harder(system, STIFF))
    _run(
        f"tip_in.yaml, case curb, Maxwell branch tau = {1e6 * TAU:g} us on the u axes",
        _fast_branch(system, TAU),
    )


if __name__ == "__main__":
    main()
