"""Benchmark: one exact-kinematics equilibrium with table curves (issue 11, operating points).

Run from the repository root::

    python benchmarks/equilibrium.py

The system is ``examples/powertrain_load_cases.yaml`` (table curves on the two upper mounts' w axes,
stop curves on four more axes), case ``drive_1st`` (stops engaged). Printed: the best of 20 wall times
of :func:`mountlab.operating_point` (the solve and the posed system), of the Newton solve alone, and,
as the baseline measured in the same process, of one linear static solve (:func:`mountlab.static` of
the same system under the same load at K(0)), as ratios to that baseline; and the absolute time against
the 20 ms goal. Then the same for several bodies: ``examples/transverse_pendulum_cases.yaml`` (powertrain,
subframe and a torque rod, 17 coordinates; snubbers engaged in drive_1st) against its own linear static
solve of the same loads.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from pathlib import Path

import mountlab
from mountlab.analysis._equilibrium import solve_equilibrium
from mountlab.analysis._equilibrium_bodies import solve_bodies_equilibrium
from mountlab.analysis._operating_bodies import case_loads

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "powertrain_load_cases.yaml"
BODIES = ROOT / "examples" / "transverse_pendulum_cases.yaml"
REPEATS = 20
GOAL_S = 20e-3


def best(call: Callable[[], object]) -> float:
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def report(heading: str, cases: dict[str, Callable[[], object]], goal: str) -> None:
    """Time each case; print them against the first (the baseline) and the ``goal`` case against GOAL_S."""
    times = {name: best(call) for name, call in cases.items()}
    base = next(iter(times.values()))
    print(heading)
    print(f"{'case':42s} {'time [ms]':>10s} {'/ linear':>9s}")
    for name, elapsed in times.items():
        print(f"{name:42s} {1e3 * elapsed:10.3f} {elapsed / base:9.2f}")
    elapsed = times[goal]
    verdict = "meets" if elapsed < GOAL_S else "MISSES"
    print(f"{goal.split(' (')[0]}: {1e3 * elapsed:.2f} ms, {verdict} the {1e3 * GOAL_S:.0f} ms goal")


def main() -> None:
    system = mountlab.load(EXAMPLE)
    case = system.load_case("drive_1st")
    load = case.load(system.body.mass, system.gravity)
    linear = dataclasses.replace(system, excitation=mountlab.Excitation(force=load[:3], torque=load[3:]))
    point = mountlab.operating_point(system, "drive_1st")
    cases = {
        "linear static solve (baseline)": lambda: mountlab.static(linear),
        "Newton solve (table + stop curves)": lambda: solve_equilibrium(system, load, case.name),
        "operating_point (solve + posed system)": lambda: mountlab.operating_point(system, "drive_1st"),
    }
    heading = (
        f"{EXAMPLE.name}, case drive_1st: {point.iterations} Newton iterations, "
        f"{point.load_steps} load step(s), residual {point.residual:.1e}; best of {REPEATS}"
    )
    report(heading, cases, "operating_point (solve + posed system)")
    several()


def several() -> None:
    """The several-body line: the pendulum's drive_1st against its linear static solve."""
    system = mountlab.load(BODIES)
    case = system.load_case("drive_1st")
    loads = case_loads(system, case)
    excitation = mountlab.Excitation(torque=case.torque, body="powertrain")  # plus every weight below
    linear = dataclasses.replace(system, excitation=excitation)
    gravity = system.gravity
    point = mountlab.operating_point(system, "drive_1st")
    cases = {
        "linear static solve, all weights (baseline)": lambda: mountlab.static(linear, gravity=gravity),
        "Newton solve, 3 bodies (stop curves)": lambda: solve_bodies_equilibrium(system, loads, case.name),
        "operating_point, 3 bodies (solve + posed)": lambda: mountlab.operating_point(system, "drive_1st"),
    }
    heading = (
        f"{BODIES.name}, case drive_1st ({system.n_bodies} bodies, {system.n_dof} coordinates): "
        f"{point.iterations} Newton iterations, {point.load_steps} load step(s), residual {point.residual:.1e}"
    )
    report(heading, cases, "operating_point, 3 bodies (solve + posed)")


if __name__ == "__main__":
    main()
