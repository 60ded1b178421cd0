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
from mountlab.assembly import extended_system, mass_matrix, stiffness_matrix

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


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ([1.0, np.nan, 3.0], "not a finite number"),
        ([1.0, 2.0, np.inf], "not a finite number"),
        ([np.nan, 2.0], "not a finite number"),
        ([-1.0, 2.0], "negative"),
        ([1.0, 3.0, 2.0], "not strictly increasing"),
        ([1.0, 1.0], "not strictly increasing"),
    ],
)
def test_grid_fast_path_leaves_every_bad_grid_to_the_named_checks(grid: list[float], message: str) -> None:
    from mountlab.analysis._frf import check_frequency_grid

    with pytest.raises(mountlab.errors.InputError, match=message):
        check_frequency_grid(grid)
    np.testing.assert_array_equal(check_frequency_grid([0.0, 0.5, 7.0]), [0.0, 0.5, 7.0])


def test_modal_kernel_reports_a_pole_on_the_grid() -> None:
    from mountlab.analysis._modal_frf import PoleResidue

    poles = np.array([-0.0 + 10.0j, -0.0 - 10.0j, -3.0 + 0j])
    residues = np.array([[1.0 + 2.0j, 1.0 - 2.0j, 0.5]])
    form = PoleResidue.build(poles, residues, [])
    omega = np.linspace(1.0, 19.0, 10_001)  # holds ω = 10 exactly, in the third of four blocks
    values, finite = form.evaluate_finite(omega, block=3000)
    assert not finite and not np.all(np.isfinite(values))
    _, finite = form.evaluate_finite(omega[omega != 10.0], block=3000)
    assert finite


def test_frf_searches_the_grid_only_when_the_modal_kernel_saw_a_non_finite_block(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import mountlab.analysis._modal_frf as kernel

    def broken(sol, omega, force):  # type: ignore[no-untyped-def]
        q = np.ones((omega.size, 6), dtype=complex)
        q[1, 2] = np.inf
        return q, False

    monkeypatch.setattr(kernel, "body_response_finite", broken)
    with pytest.raises(mountlab.errors.NumericalError, match=r"undefined at 7\.25 Hz"):
        mountlab.frf(mountlab.load(EXAMPLE), np.array([1.0, 7.25, 50.0]), "mechanical")
