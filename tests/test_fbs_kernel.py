"""LM-FBS kernel (analysis/_fbs.py) on arrays: two spring-mass subsystems coupled in the dual form equal
the same masses and springs assembled directly (primal assembly, one shared coordinate)."""

from __future__ import annotations

import numpy as np
import pytest

from mountlab.analysis._fbs import coupled_receptance, interface_conditioning, lm_fbs, signed_boolean
from mountlab.errors import NumericalError

F_HZ = np.linspace(0.5, 40.0, 97)
OMEGA = 2.0 * np.pi * F_HZ


def _receptance(m: np.ndarray, c: np.ndarray, k: np.ndarray) -> np.ndarray:
    """[−ω² M + jω C + K]⁻¹ per frequency, by an explicit inverse per frequency (the reference)."""
    return np.stack([np.linalg.inv(-(w**2) * m + 1j * w * c + k) for w in OMEGA])


def _chain(masses: list[float], springs: list[float], dampers: list[float], ground: float) -> tuple:
    """M, C, K of masses in a chain, springs/dampers between neighbours, the first mass to ground."""
    n = len(masses)
    m = np.diag(masses)
    k = np.zeros((n, n))
    c = np.zeros((n, n))
    k[0, 0] += ground
    for i, (s, d) in enumerate(zip(springs, dampers, strict=True)):
        for mat, v in ((k, s), (c, d)):
            mat[i, i] += v
            mat[i + 1, i + 1] += v
            mat[i, i + 1] -= v
            mat[i + 1, i] -= v
    return m, c, k


def test_dual_assembly_equals_the_directly_assembled_system() -> None:
    # Subsystem A: 3 masses, grounded at the first; subsystem B: 2 masses, free (a floating receiver
    # with a rigid-body mode: its receptance is finite for ω > 0 only, which the grid respects).
    ma, ca, ka = _chain([2.0, 1.5, 1.0], [4.0e3, 3.0e3], [2.0, 1.0], ground=6.0e3)
    mb, cb, kb = _chain([0.8, 1.2], [2.5e3], [1.5], ground=0.0)
    # Coupled: A's last mass and B's first are one body (a rigid joint). Primal assembly: 4 coordinates
    # [a0, a1, a2 = b0, b1]; B's matrices are added on coordinates (2, 3).
    n = 4
    m, c, k = (np.zeros((n, n)) for _ in range(3))
    for full, a, b in ((m, ma, mb), (c, ca, cb), (k, ka, kb)):
        full[:3, :3] += a
        full[2:, 2:] += b
    primal = _receptance(m, c, k)
    y = np.zeros((OMEGA.size, 5, 5), dtype=complex)
    y[:, :3, :3] = _receptance(ma, ca, ka)
    y[:, 3:, 3:] = _receptance(mb, cb, kb)
    b = signed_boolean(5, [(2, 3)])
    coupled = coupled_receptance(y, b, f_hz=F_HZ)
    # Map the dual's 5 dofs to the primal's 4: dof 3 (B's first) is the shared coordinate 2.
    keep = [0, 1, 2, 4]
    expected = primal
    # Tolerance: both are double-precision inverses of matrices whose condition numbers stay below 1e4
    # on this grid (checked below), so they agree to ~1e-12 relative; 1e-9 as the issue states.
    assert np.max(interface_conditioning(y @ b.T, b)) < 1e4
    scale = np.max(np.abs(expected), axis=(1, 2))[:, None, None]
    assert np.max(np.abs(coupled[:, keep][:, :, keep] - expected) / scale) < 1e-9
    # Compatibility holds exactly in the coupled receptance: the two copies of the shared dof agree.
    assert np.max(np.abs(coupled[:, 2] - coupled[:, 3]) / scale[:, 0]) < 1e-12


def test_applied_form_gives_the_interface_force_of_the_joint() -> None:
    # A 1-dof oscillator (m1, k1 to ground) joined to a free mass m2: the joint force on m2 under a
    # unit force on m1 is m2 ω² u ... by hand: the coupled body (m1 + m2) has u = 1/(k1 − ω²(m1+m2)),
    # and the force accelerating m2 is −ω² m2 u applied onto m2: λ = −ω² m2 u.
    m1, k1, m2 = 3.0, 2.0e4, 1.0
    y = np.zeros((OMEGA.size, 2, 2), dtype=complex)
    y[:, 0, 0] = 1.0 / (k1 - OMEGA**2 * m1)
    y[:, 1, 1] = 1.0 / (-(OMEGA**2) * m2)
    b = signed_boolean(2, [(0, 1)])
    load = np.zeros((OMEGA.size, 2, 1), dtype=complex)
    load[:, :, 0] = y[:, :, 0]  # Y f for f = e_0
    out = lm_fbs(y @ b.T, load, b, f_hz=F_HZ)
    u = 1.0 / (k1 - OMEGA**2 * (m1 + m2))
    # Tolerance: closed form against double-precision arithmetic on 2x2 data, no cancellation > 1e3.
    np.testing.assert_allclose(out.response[:, 0, 0], u, rtol=1e-12)
    np.testing.assert_allclose(out.response[:, 1, 0], u, rtol=1e-12)
    np.testing.assert_allclose(out.interface_forces[:, 0, 0], -(OMEGA**2) * m2 * u, rtol=1e-11)


def test_a_singular_interface_names_the_frequency() -> None:
    y = np.zeros((3, 2, 2), dtype=complex)
    y[:, 0, 0] = [1.0, 1.0, 1.0]
    y[:, 1, 1] = [1.0, -1.0, 1.0]  # B Y Bᵀ = y00 + y11 = 0 at the second frequency
    b = signed_boolean(2, [(0, 1)])
    with pytest.raises(NumericalError, match=r"singular at 2 Hz"):
        coupled_receptance(y, b, f_hz=[1.0, 2.0, 3.0])
    y[1, 1, 1] = np.nan
    with pytest.raises(NumericalError, match=r"not finite at 2 Hz"):
        coupled_receptance(y, b, f_hz=[1.0, 2.0, 3.0])


def test_signed_boolean_refuses_a_pair_of_one_dof() -> None:
    with pytest.raises(ValueError, match="two different dofs"):
        signed_boolean(3, [(1, 1)])
    with pytest.raises(ValueError, match="two different dofs"):
        signed_boolean(3, [(0, 3)])
