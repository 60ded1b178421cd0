"""Benchmark: frequency response by Method I (vectorised), by modal superposition (Methods II, III),
against a straightforward numpy modal superposition, a plain per-frequency numpy.linalg.solve loop and
python-control, all in one process.

Run from the repository root::

    python benchmarks/frf.py                 # 100,000 points, best of 5
    python benchmarks/frf.py --points 2000   # quick look

BLAS runs on one thread (OPENBLAS_NUM_THREADS=1 unless already set): issue 10 defines the floor at one
core's matmul rate, and the header line prints the setting in force.

System: examples/park_singh_sec52_hydraulic.yaml (Park and Singh Sec. 5.2, hydraulic mount at #1), sweep
0.5-100 Hz. Every case must agree with the reference loop to 1e-9 relative (per frequency, in the 2-norm of
the six CG responses) or the script stops with an error. A new case is one more entry in ``CASES``.
The modal cases include the eigensolution. python-control (the ``bench`` extra) is timed on the same
state-space system if it is installed.

Every time is also printed as a ratio to the baseline "numpy modal, straightforward" (Method III system:
eigensolution of A⁻¹B, inverse of the eigenvector matrix, one complex matrix product for the six CG
responses) and to a floor estimate: that one complex (n × n_states) @ (n_states × 6) product, 8 n n_states 6
flops, at the numpy matmul rate measured on the same shapes in the same run. Then it checks the targets of
issue 10 (CG-only Methods III and II at or below the baseline and within 2x of the floor; Method I within
1.5x of its lower bound, np.linalg.solve alone on the precomputed matrices; mount forces on request within
2x of CG-only, for every method) and prints which are met; timings never change the exit code (a shared
machine is noisy: ``--clock cpu`` times this process's CPU time instead of the wall clock, which leaves
out the time it waits for a core, though not the slowdown of sharing caches and memory).

"Mount forces" cases ask for them in the call (``mountlab.frf(..., mount_forces=True)``: a modal method
computes them in the same kernel pass as the CG response); the ".mount_force" cases read them on first
access of a CG-only result instead (a second pass), for comparison.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

# Issue 10 defines the floor at one core's matrix-product rate, and a 2-core machine shared with others
# makes threaded BLAS timings meaningless: run every case on one BLAS thread unless the caller says
# otherwise (set before numpy is imported, which is when OpenBLAS reads it).
for _threads in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_threads, "1")

import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

import mountlab  # noqa: E402
from mountlab.assembly import axis_matrix, dynamic_stiffness_matrix, element_stiffnesses, mass_matrix  # noqa: E402
from mountlab.model import System  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SYSTEM_FILE = ROOT / "examples" / "park_singh_sec52_hydraulic.yaml"
F_MIN_HZ, F_MAX_HZ = 0.5, 100.0
AGREEMENT = 1e-9  # relative, per frequency (Methods I, II, III agree to 1e-9, issue 3)

ComplexArray = NDArray[np.complex128]
Solver = Callable[[System, NDArray[np.float64]], ComplexArray]
# Untimed preparation that returns the timed part (for a case whose inputs are precomputed).
Prepared = Callable[[System, NDArray[np.float64]], Callable[[], ComplexArray]]


@dataclass(frozen=True)
class Case:
    name: str
    run: Solver | None = None
    prepare: Prepared | None = None

    def timed(self, system: System, f_hz: NDArray[np.float64]) -> Callable[[], ComplexArray]:
        if self.prepare is not None:
            return self.prepare(system, f_hz)
        run = self.run
        assert run is not None
        return lambda: run(system, f_hz)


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


def straightforward_modal(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
    """What a straightforward numpy modal superposition does (Method III system): eigensolution of the
    first-order system ṗ = −A⁻¹B p + A⁻¹G f, inverse of the eigenvector matrix, the modal resolvent on the
    whole grid and one complex matrix product for the six CG responses."""
    ext = mountlab.extended_system(system, "mechanical")
    a_inv = np.linalg.inv(ext.A)
    lam, vectors = np.linalg.eig(-a_inv @ ext.B)
    participation = np.linalg.inv(vectors) @ (a_inv @ ext.forcing[0] @ system.excitation.generalized)
    output = ext.body_output @ vectors  # (6, n_states)
    s = 1j * 2.0 * np.pi * f_hz
    return np.asarray((participation / (s[:, None] - lam[None, :])) @ output.T, dtype=complex)


def solve_only(system: System, f_hz: NDArray[np.float64]) -> Callable[[], ComplexArray]:
    """Method I's lower bound: np.linalg.solve alone on the precomputed stacked matrices (not timed: their
    assembly)."""
    omega = 2.0 * np.pi * f_hz
    dyn = dynamic_stiffness_matrix(system, omega) - (omega**2)[:, None, None] * mass_matrix(system)[None]
    rhs = np.broadcast_to(system.excitation.generalized.astype(complex)[None, :, None], (f_hz.size, 6, 1))
    return lambda: np.asarray(np.linalg.solve(dyn, rhs)[..., 0], dtype=complex)


def mount_forces(method: str) -> Solver:
    def run(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
        """mountlab.frf with the mount forces on request (``mount_forces=True``: computed, and checked
        finite, in the call; a modal method computes them in the same kernel pass as the CG response)."""
        result = mountlab.frf(system, f_hz, method=method, mount_forces=True)
        _ = result.mount_force
        return result.response

    return run


def lazy_mount_forces(method: str) -> Solver:
    def run(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
        """mountlab.frf, then its mount forces computed on first access (a second kernel pass)."""
        result = mountlab.frf(system, f_hz, method=method)
        _ = result.mount_force
        return result.response

    return run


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
BASELINE = "numpy modal, straightforward (III)"
CG_III = "mountlab.frf CG-only, mechanical (III)"
CG_II = "mountlab.frf CG-only, tf (II)"
CG_II_PAPER = "mountlab.frf CG-only, tf-paper (II-paper)"
DIRECT = "mountlab.frf CG-only, direct (I)"
SOLVE_ONLY = "Method I lower bound: np.linalg.solve alone"
FORCES_III = "mountlab.frf + mount forces, mechanical (III)"
FORCES_II = "mountlab.frf + mount forces, tf (II)"
FORCES_II_PAPER = "mountlab.frf + mount forces, tf-paper (II-paper)"
FORCES_I = "mountlab.frf + mount forces, direct (I)"
LAZY_III = "mountlab.frf, then .mount_force, mechanical (III)"
LAZY_II = "mountlab.frf, then .mount_force, tf (II)"
CASES: list[Case] = [
    Case(REFERENCE, loop_solve),
    Case("loop: element K(jω) calls + solve", loop_elements),
    Case(BASELINE, straightforward_modal),
    Case(CG_III, modal("mechanical")),
    Case(CG_II, modal("tf")),
    Case(CG_II_PAPER, modal("tf-paper")),
    Case(DIRECT, vectorised),
    Case(SOLVE_ONLY, prepare=solve_only),
    Case(FORCES_III, mount_forces("mechanical")),
    Case(FORCES_II, mount_forces("tf")),
    Case(FORCES_II_PAPER, mount_forces("tf-paper")),
    Case(FORCES_I, mount_forces("direct")),
    Case(LAZY_III, lazy_mount_forces("mechanical")),
    Case(LAZY_II, lazy_mount_forces("tf")),
]
# (case, reference case, factor): the case's time must be at most factor x the reference's.
TARGETS: list[tuple[str, str, float]] = [
    (CG_III, BASELINE, 1.0),
    (CG_II, BASELINE, 1.0),
    (CG_III, "floor", 2.0),
    (CG_II, "floor", 2.0),
    (DIRECT, SOLVE_ONLY, 1.5),
    (FORCES_III, CG_III, 2.0),
    (FORCES_II, CG_II, 2.0),
    (FORCES_II_PAPER, CG_II_PAPER, 2.0),
    (FORCES_I, DIRECT, 2.0),
]
if _has_control():
    CASES.append(Case("python-control frequency_response", python_control))


def floor_product(system: System, n_points: int) -> tuple[Callable[[], ComplexArray], int]:
    """The floor estimate's timed part: the straightforward recipe's one complex (n × n_states) @
    (n_states × 6) product, on random data of exactly those shapes; its time gives the measured numpy
    matmul rate, 8 n n_states 6 flop per run."""
    n_states = mountlab.extended_system(system, "mechanical").n_states
    rng = np.random.default_rng(0)
    left = rng.standard_normal((n_points, n_states)) + 1j * rng.standard_normal((n_points, n_states))
    right = rng.standard_normal((n_states, 6)) + 1j * rng.standard_normal((n_states, 6))
    return (lambda: np.asarray(left @ right, dtype=complex)), n_states


def relative_difference(q: ComplexArray, reference: ComplexArray) -> float:
    return float(np.max(np.linalg.norm(q - reference, axis=1) / np.linalg.norm(reference, axis=1)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100_000, help="frequencies in the sweep")
    parser.add_argument(
        "--repeat", type=int, default=5, help="rounds over all cases; each case's best is reported"
    )
    parser.add_argument(
        "--clock",
        choices=("wall", "cpu"),
        default="wall",
        help="wall: time.perf_counter; cpu: time.process_time, this process's CPU time, which leaves out "
        "the time the process waits for a core on a shared machine",
    )
    parser.add_argument(
        "--only",
        nargs="*",
        default=None,
        help="case names to run (the reference and the baseline always run)",
    )
    args = parser.parse_args(argv)

    system = mountlab.load(SYSTEM_FILE)
    f_hz = np.linspace(F_MIN_HZ, F_MAX_HZ, args.points)
    always = (REFERENCE, BASELINE)
    cases = [c for c in CASES if args.only is None or c.name in always or c.name in args.only]

    # Round robin: every round runs every case once, so that a burst of load from other processes on a
    # shared machine hits all cases alike; each case keeps its best round.
    runs = {case.name: case.timed(system, f_hz) for case in cases}
    floor_run, n_states = floor_product(system, args.points)
    runs["floor"] = floor_run
    timings = dict.fromkeys(runs, np.inf)
    results: dict[str, ComplexArray] = {}
    clock = time.perf_counter if args.clock == "wall" else time.process_time
    # Each round runs the cases in a new order (seeded): a case that follows a memory-hungry one (the
    # loops, the straightforward recipe's grid-sized temporaries) starts on a cold cache, and a fixed
    # order would charge that to the same case every round.
    order = np.random.default_rng(10)
    names = list(runs)
    for _ in range(args.repeat):
        for name in order.permutation(names):
            run = runs[name]
            start = clock()
            results[name] = run()
            timings[name] = min(timings[name], clock() - start)
    rate = 8.0 * args.points * n_states * 6 / timings["floor"]

    reference = results[REFERENCE]
    base = timings[BASELINE]
    width = max(len(c.name) for c in cases)
    print(
        f"{SYSTEM_FILE.name}: {args.points:,} frequencies {F_MIN_HZ:g}-{F_MAX_HZ:g} Hz, best of {args.repeat} "
        f"({args.clock} clock), "
        f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']} (issue 10's floor is one core's rate: 1)"
    )
    print(
        f"floor estimate: {timings['floor'] * 1e3:.2f} ms (one complex product for 6 CG responses at the "
        f"measured numpy matmul rate {rate / 1e9:.2f} GFlop/s on its shapes)"
    )
    header = (
        f"{'case':<{width}}  {'time [ms]':>10}  {'x baseline':>10}  {'x floor':>8}  {'max rel. diff':>13}"
    )
    print(header)
    failed = []
    for case in cases:
        diff = relative_difference(results[case.name], reference)
        t = timings[case.name]
        print(
            f"{case.name:<{width}}  {t * 1e3:>10.2f}  {t / base:>10.2f}  {t / timings['floor']:>8.2f}  {diff:>13.1e}"
        )
        if not diff <= AGREEMENT:
            failed.append(case.name)
    print("targets (issue 10):")
    for name, against, factor in TARGETS:
        if name in timings and against in timings:
            ratio = timings[name] / timings[against]
            verdict = "met" if ratio <= factor else "MISSED"
            print(f"  {name} / {against}: {ratio:.2f} (target <= {factor:g}) {verdict}")
    if failed:
        print(
            f"error: {', '.join(failed)} disagree with the reference by more than {AGREEMENT:g}",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
