"""Benchmark: frequency response by Method I (vectorised), by modal superposition (Methods II, III),
against a plain per-frequency numpy.linalg.solve loop and python-control, all in one process.

Run from the repository root::

    python benchmarks/frf.py                 # 100,000 points, best of 3
    python benchmarks/frf.py --points 2000   # quick look

System: examples/park_singh_sec52_hydraulic.yaml (Park and Singh Sec. 5.2, hydraulic mount at #1), sweep
0.5-100 Hz. Every case must agree with the reference loop to 1e-9 relative (per frequency, in the 2-norm of
the six CG responses) or the script stops with an error. A new case is one more entry in ``CASES``.
The modal cases include the eigensolution. python-control (the ``bench`` extra) is timed on the same
state-space system if it is installed.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

import mountlab
from mountlab.assembly import axis_matrix, element_stiffnesses, mass_matrix
from mountlab.model import System

ROOT = Path(__file__).resolve().parents[1]
SYSTEM_FILE = ROOT / "examples" / "park_singh_sec52_hydraulic.yaml"
F_MIN_HZ, F_MAX_HZ = 0.5, 100.0
AGREEMENT = 1e-9  # relative, per frequency (Methods I, II, III agree to 1e-9, issue 3)

ComplexArray = NDArray[np.complex128]
Solver = Callable[[System, NDArray[np.float64]], ComplexArray]


@dataclass(frozen=True)
class Case:
    name: str
    run: Solver


def vectorised(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
    """mountlab's own Method I: every element's K(jω) on the whole grid, one batched solve."""
    return mountlab.frf(system, f_hz, method="direct").response


def loop_elements(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
    """What a straightforward implementation does: per frequency, ask every element for K(jω), assemble
    D(ω) = Σ K_j t_j t_jᵀ − ω² M and call numpy.linalg.solve."""
    t = axis_matrix(system).vectors  # (n_elements, 6), built once: it does not depend on ω
    elements = [element for _, _, element in system.elements()]
    m = mass_matrix(system)
    load = system.excitation.generalized.astype(complex)
    q = np.empty((f_hz.size, 6), dtype=complex)
    for i, w in enumerate(2.0 * np.pi * f_hz):
        kj = np.array([complex(element.dynamic_stiffness(w)) for element in elements])
        d = t.T @ (kj[:, None] * t) - w**2 * m
        q[i] = np.linalg.solve(d, load)
    return q


def loop_solve(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
    """The plain per-frequency loop: element stiffnesses K_j(jω) evaluated once on the whole grid (so the
    loop is not charged for Python calls into the elements), then per frequency assemble and solve."""
    t = axis_matrix(system).vectors
    omega = 2.0 * np.pi * f_hz
    kj = element_stiffnesses(system, omega)
    m = mass_matrix(system)
    load = system.excitation.generalized.astype(complex)
    q = np.empty((f_hz.size, 6), dtype=complex)
    for i, w in enumerate(omega):
        d = t.T @ (kj[i][:, None] * t) - w**2 * m
        q[i] = np.linalg.solve(d, load)
    return q


def modal(method: str) -> Solver:
    def run(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
        """mountlab.frf by modal superposition: extended system, eigensolution, p = U (jωI − Λ)⁻¹ Vᵀ G."""
        return mountlab.frf(system, f_hz, method=method).response

    return run


def python_control(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
    """control.frequency_response of the same state-space system ṗ = −A⁻¹B p + A⁻¹G f, output q."""
    import control

    ext = mountlab.extended_system(system, "tf")
    a_inv = np.linalg.inv(ext.A)
    sys_ss = control.ss(
        -a_inv @ ext.B,
        a_inv @ ext.forcing[0] @ system.excitation.generalized[:, None],
        np.eye(ext.n_states)[ext.body_rows],
        np.zeros((6, 1)),
    )
    response = control.frequency_response(sys_ss, 2.0 * np.pi * f_hz)
    return np.asarray(response.complex[:, 0, :].T, dtype=complex)


def _has_control() -> bool:
    try:
        import control  # noqa: F401
    except ImportError:
        return False
    return True


REFERENCE = "loop: numpy.linalg.solve per frequency"
CASES: list[Case] = [
    Case(REFERENCE, loop_solve),
    Case("loop: element K(jω) calls + solve", loop_elements),
    Case("Method I, mountlab.frf direct (vectorised)", vectorised),
    Case("modal, mountlab.frf tf (II)", modal("tf")),
    Case("modal, mountlab.frf tf-paper (II)", modal("tf-paper")),
    Case("modal, mountlab.frf mechanical (III)", modal("mechanical")),
]
if _has_control():
    CASES.append(Case("python-control frequency_response", python_control))


def best_time(
    run: Solver, system: System, f_hz: NDArray[np.float64], repeat: int
) -> tuple[float, ComplexArray]:
    best, result = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = run(system, f_hz)
        best = min(best, time.perf_counter() - start)
    assert result is not None
    return best, result


def relative_difference(q: ComplexArray, reference: ComplexArray) -> float:
    return float(np.max(np.linalg.norm(q - reference, axis=1) / np.linalg.norm(reference, axis=1)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100_000, help="frequencies in the sweep")
    parser.add_argument("--repeat", type=int, default=3, help="runs per case; the best is reported")
    parser.add_argument(
        "--only", nargs="*", default=None, help="case names to run (the reference always runs)"
    )
    args = parser.parse_args(argv)

    system = mountlab.load(SYSTEM_FILE)
    f_hz = np.linspace(F_MIN_HZ, F_MAX_HZ, args.points)
    cases = [c for c in CASES if args.only is None or c.name == REFERENCE or c.name in args.only]

    timings: dict[str, float] = {}
    results: dict[str, ComplexArray] = {}
    for case in cases:
        timings[case.name], results[case.name] = best_time(case.run, system, f_hz, args.repeat)

    reference = results[REFERENCE]
    width = max(len(c.name) for c in cases)
    print(
        f"{SYSTEM_FILE.name}: {args.points:,} frequencies {F_MIN_HZ:g}-{F_MAX_HZ:g} Hz, best of {args.repeat}"
    )
    print(f"{'method':<{width}}  {'time [s]':>10}  {'speed-up vs loop':>16}  {'max rel. diff':>13}")
    failed = []
    for case in cases:
        diff = relative_difference(results[case.name], reference)
        speedup = timings[REFERENCE] / timings[case.name]
        print(f"{case.name:<{width}}  {timings[case.name]:>10.4f}  {speedup:>16.1f}  {diff:>13.1e}")
        if not diff <= AGREEMENT:
            failed.append(case.name)
    if failed:
        print(
            f"error: {', '.join(failed)} disagree with the reference by more than {AGREEMENT:g}",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
