"""The force kernel evaluates rational elements (hydraulic, tf) in real arithmetic as P(jω) + E(jω)/D(jω);
checked against each element's own ``dynamic_stiffness`` through the eager formula of
tests/test_frf_forces_on_request.py, for denominators of order 1, 2 and 3 and a numerator two orders
above the denominator, in every method that takes them."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.assembly._matrices import _RationalOnGrid
from mountlab.model import Element, Hydraulic, Maxwell, TransferFunction
from mountlab.model._rational import RationalStiffness
from test_frf_forces_on_request import TOLERANCE, eager_mount_forces

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "park_singh_sec52_rubber.yaml"
F_HZ = np.linspace(0.5, 120.0, 6000)

RATIONALS: dict[str, Element] = {
    # K(s) = k (1 + s/z)/(1 + s/p): a first-order lead, z < p (passive).
    "first order": TransferFunction.from_coefficients(
        np.array([2.0e5 / 60.0, 2.0e5]), np.array([1.0 / 400.0, 1.0])
    ),
    # mass-like numerator two orders above a first-order denominator
    "improper": TransferFunction.from_coefficients(
        np.array([0.5, 300.0 + 0.5 * 80.0, 1.5e5 + 300.0 * 80.0, 1.5e5 * 80.0]), np.array([1.0, 80.0])
    ),
    "hydraulic": Hydraulic(k_r=2.15e5, c_r=150.0, m_M=40.0, c_M=1500.0, k_M=2.0e5),
    "maxwell": Maxwell(1.2e5, ((3.0e4, 30.0), (2.0e4, 2.0), (1.0e4, 0.05))),
}


@pytest.mark.parametrize("name", RATIONALS)
def test_rational_on_grid_equals_the_elements_own_value(name: str) -> None:
    element = RATIONALS[name]
    tf = element.transfer_function()
    assert tf is not None
    omega = 2.0 * np.pi * F_HZ
    grid = _RationalOnGrid(tf, omega.size)
    got = np.empty(omega.size, dtype=complex)
    grid(omega, got)
    expected = element.dynamic_stiffness(omega)
    # Same rational function, other order of operations: a few ulps of |K| (conditioning ~10 here).
    assert np.max(np.abs(got - expected) / np.abs(expected)) < 1e-13


def test_a_pole_on_the_grid_is_not_finite() -> None:
    tf = RationalStiffness(np.array([1.0e5]), np.array([1.0, 0.0, (2 * np.pi * 10.0) ** 2]))
    got = np.empty(3, dtype=complex)
    _RationalOnGrid(tf, 3)(2 * np.pi * np.array([5.0, 10.0, 15.0]), got)
    assert np.isfinite(got[[0, 2]]).all() and not np.isfinite(got[1])


# Every method that takes the element (a tf element has no mechanical model).
CASES = [
    (name, method)
    for name in RATIONALS
    for method in ("direct", "mechanical", "tf")
    if not (method == "mechanical" and isinstance(RATIONALS[name], TransferFunction))
]


@pytest.mark.parametrize(("name", "method"), CASES)
def test_mount_forces_with_rational_elements_equal_the_eager_formula(name: str, method: str) -> None:
    system = mountlab.load(EXAMPLE)
    element = RATIONALS[name]
    mount = system.mounts[1]
    system = replace(
        system,
        mounts=(
            system.mounts[0],
            replace(mount, elements=(mount.elements[0], mount.elements[1], element)),
            *system.mounts[2:],
        ),
    )
    assert method in mountlab.assembly.methods_supported(system)
    result = mountlab.frf(system, F_HZ, method, mount_forces=True)  # type: ignore[arg-type]
    expected = eager_mount_forces(system, F_HZ, np.array(result.response))
    assert np.max(np.abs(result.mount_force - expected)) <= TOLERANCE * np.max(np.abs(expected))


@pytest.mark.parametrize(
    ("name", "method", "together"),
    [
        ("hydraulic", "mechanical", True),
        ("hydraulic", "tf", True),
        ("maxwell", "mechanical", True),
        ("first order", "tf", True),
        ("hydraulic", "tf-paper", False),  # derivative forcing: the force kernel
        ("improper", "tf", False),  # an s² term: the force kernel
    ],
)
def test_which_path_computes_the_forces(name: str, method: str, together: bool) -> None:
    """Mount forces as more pole-residue outputs (K_j(λ_r) δ_{j,r} per mode) where that is exact; both
    paths are held to the eager formula above."""
    from mountlab.analysis._complex import eigensolution
    from mountlab.analysis._modal_frf import modal_response_and_forces
    from mountlab.assembly import extended_system, load_vector

    system = mountlab.load(EXAMPLE)
    mount = system.mounts[1]
    elements = (mount.elements[0], mount.elements[1], RATIONALS[name])
    system = replace(system, mounts=(system.mounts[0], replace(mount, elements=elements), *system.mounts[2:]))
    sol = eigensolution(extended_system(system, method))
    got = modal_response_and_forces(sol, system, 2 * np.pi * F_HZ[:50], load_vector(system))
    assert (got is not None) == together
