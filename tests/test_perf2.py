"""Issue 10, second pass: the eigensolutions behind ``mountlab modes`` use numpy's LAPACK only (no scipy on
the modes path), checked against scipy's generalized solvers as an independent reference."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import mountlab
from mountlab.analysis._complex import eigensolution
from mountlab.assembly import mass_matrix, stiffness_matrix
from mountlab.extended import extended_system

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "park_singh_sec52_hydraulic.yaml"


def _projectors(u: np.ndarray, v: np.ndarray, a: np.ndarray, order: np.ndarray) -> np.ndarray:
    """Spectral projectors U_r V_rᵀ A (unique for simple eigenvalues whatever the vectors' scaling)."""
    return np.einsum("ir,jr->rij", u[:, order], (a.T @ v)[:, order])


@pytest.mark.parametrize("seed", range(8))
def test_numpy_eigensolution_matches_scipy_qz_on_random_pencils(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 15))
    ext = extended_system(mountlab.load(EXAMPLE), "mechanical")
    a = rng.standard_normal((n, n)) + n * np.eye(n)
    b = rng.standard_normal((n, n)) * 10.0 ** rng.uniform(-2, 4)
    sol = eigensolution(replace(ext, A=a, B=b))
    lam_ref, vl, vr = scipy.linalg.eig(-b, a, left=True, right=True)
    ours = np.argsort(sol.eigenvalues.real + 1e-3 * sol.eigenvalues.imag)
    ref = np.argsort(lam_ref.real + 1e-3 * lam_ref.imag)
    np.testing.assert_allclose(sol.eigenvalues[ours], lam_ref[ref], rtol=1e-10, atol=0)
    # Reference adjoint vectors biorthonormalised (simple eigenvalues: diagonal scaling).
    v_ref = np.conj(vl) / np.einsum("ir,ij,jr->r", np.conj(vl), a, vr)
    p = _projectors(sol.right, sol.left, a, ours)
    p_ref = _projectors(vr, v_ref, a, ref)
    assert np.max(np.abs(p - p_ref)) <= 1e-10 * np.max(np.abs(p_ref))
    assert sol.residual_right < 1e-13 and sol.residual_left < 1e-13
    assert sol.biorthonormality < 1e-13 and sol.biorthonormality_b < 1e-13


@pytest.mark.parametrize("method", ["mechanical", "tf", "tf-paper"])
def test_numpy_eigensolution_matches_scipy_on_the_example(method: str) -> None:
    ext = extended_system(mountlab.load(EXAMPLE), method)
    sol = eigensolution(ext)
    lam_ref = scipy.linalg.eig(-ext.B, ext.A, right=False)
    gap = np.abs(sol.eigenvalues[:, None] - lam_ref[None, :]) / np.abs(lam_ref)[None, :]
    assert gap.min(axis=0).max() < 1e-12 and gap.min(axis=1).max() < 1e-12
    assert max(sol.residual_right, sol.residual_left) < 1e-15


def test_numpy_real_modes_match_scipy_eigh() -> None:
    system = mountlab.load(EXAMPLE)
    result = mountlab.modes(system, "real")
    k = stiffness_matrix(system, 0.0)
    m = mass_matrix(system)
    values = scipy.linalg.eigh(k, m, eigvals_only=True)
    np.testing.assert_allclose(result.natural_frequencies_hz, np.sqrt(values) / (2 * np.pi), rtol=1e-12)
    assert result.residual < 1e-14


def test_modes_json_imports_no_scipy() -> None:
    code = (
        "import sys\n"
        "from mountlab.cli import main\n"
        f"sys.argv = ['mountlab', 'modes', {str(EXAMPLE)!r}, '--json']\n"
        "try:\n    main()\nexcept SystemExit:\n    pass\n"
        "print('SCIPY' if any(m.startswith('scipy') for m in sys.modules) else 'CLEAN', file=sys.stderr)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert run.stderr.strip().splitlines()[-1] == "CLEAN", run.stderr


def test_a_defective_pencil_is_refused() -> None:
    """A Jordan block (double eigenvalue, one eigenvector) has no modal expansion."""
    ext = extended_system(mountlab.load(EXAMPLE), "mechanical")
    jordan = np.diag([-3.0, -3.0, -7.0, -11.0]) + np.diag([1.0, 0.0, 0.0], 1)
    with pytest.raises(mountlab.errors.NumericalError, match="defective"):
        eigensolution(replace(ext, A=np.eye(4), B=-jordan))
