"""The fast paths of issue 10 against straightforward formulas: the folded pole-residue kernel of the modal
methods, and Method I's blocked assembly and solve (polynomial elements as constant matrices). No timing
here: performance claims live in benchmarks/frf.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.analysis._frf import direct_response
from mountlab.analysis._modal_frf import PoleResidue
from mountlab.assembly import element_stiffnesses, mass_matrix, transmitted_forces

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "park_singh_sec52_hydraulic.yaml"
# Both sides are O(n_poles) sums of terms of similar size in double precision: 1e-13 relative leaves a
# margin of about 100 ulp while any wrong sign or missing term shows at the 1e-2 level.
KERNEL_TOLERANCE = 1e-13


def _random_pole_residue(rng: np.random.Generator, with_unpaired: bool) -> tuple[np.ndarray, np.ndarray]:
    upper = -rng.uniform(0.5, 20.0, 5) + 1j * rng.uniform(10.0, 600.0, 5)
    real = -rng.uniform(50.0, 3000.0, 2)
    poles = np.concatenate([upper, np.conj(upper), real]).astype(complex)
    r_upper = rng.standard_normal((4, 5)) + 1j * rng.standard_normal((4, 5))
    r_real = rng.standard_normal((4, 2)) + 0j
    residues = np.concatenate([r_upper, np.conj(r_upper), r_real], axis=1)
    if with_unpaired:  # a complex pole without partner, and a residue pair that is not conjugate
        poles = np.append(poles, -3.0 + 250.0j)
        residues = np.concatenate([residues, rng.standard_normal((4, 1)) + 1j], axis=1)
        residues[:, 5] += 1e-3j
    return poles, residues


@pytest.mark.parametrize("with_unpaired", [False, True])
@pytest.mark.parametrize("n_direct", [0, 1, 3])
def test_pole_residue_kernel_equals_the_complex_sum(with_unpaired: bool, n_direct: int) -> None:
    """y = Σ R_r/(jω − λ_r) + Σ D_i (jω)^i evaluated directly in complex arithmetic, over several blocks."""
    rng = np.random.default_rng(10)
    poles, residues = _random_pole_residue(rng, with_unpaired)
    direct = [rng.standard_normal(4) + 1j * rng.standard_normal(4) for _ in range(n_direct)]
    form = PoleResidue.build(poles, residues, direct)
    expected_pairs = 4 if with_unpaired else 5
    assert form.pairs.size == expected_pairs
    omega = np.linspace(0.0, 4000.0, 1001)
    s = 1j * omega[:, None]
    expected = (residues[None, :, :] / (s[:, :, None] - poles[None, None, :])).sum(axis=2)
    for i, term in enumerate(direct):
        expected = expected + term[None, :] * s**i
    got = form.evaluate(omega, block=64)
    scale = np.max(np.abs(expected), axis=1, keepdims=True)
    assert np.max(np.abs(got - expected) / scale) < KERNEL_TOLERANCE
    assert np.array_equal(got, form.evaluate(omega))  # block size changes nothing


def test_method_i_blocked_solve_equals_a_per_frequency_solve() -> None:
    """Across block boundaries, with the hydraulic element on the grid and the rest as constant matrices."""
    system = mountlab.load(EXAMPLE)
    f_hz = np.linspace(0.5, 100.0, 301)
    omega = 2.0 * np.pi * f_hz
    t = np.vstack([m.axis_vectors for m in system.mounts])
    kj = element_stiffnesses(system, omega)
    force = system.excitation.generalized
    loop = np.array(
        [
            np.linalg.solve(t.T @ (kj[i][:, None] * t) - w**2 * mass_matrix(system), force)
            for i, w in enumerate(omega)
        ]
    )
    for block in (7, 64, 4096):
        q, _ = direct_response(system, f_hz, force, block=block)
        assert np.max(np.abs(q - loop)) <= 1e-12 * np.max(np.abs(loop))


@pytest.mark.parametrize("method", ["mechanical", "tf", "tf-paper"])
def test_modal_frf_over_many_blocks_equals_method_i(method: str) -> None:
    """A grid longer than one block of the modal kernel; Method I is the independent reference."""
    system = mountlab.load(EXAMPLE)
    f_hz = np.linspace(0.5, 100.0, 5000)
    direct = mountlab.frf(system, f_hz, "direct").response
    modal = mountlab.frf(system, f_hz, method).response  # type: ignore[arg-type]
    rel = np.linalg.norm(modal - direct, axis=1) / np.linalg.norm(direct, axis=1)
    assert np.max(rel) < 1e-9  # the agreement bound of Methods I/II/III (issue 3)


def test_mount_forces_do_not_depend_on_the_block_size() -> None:
    """Blocks of 7 frequencies against the default block (4096 frequencies) and against K_j t_j q."""
    system = mountlab.load(EXAMPLE)
    f_hz = np.linspace(0.5, 100.0, 5000)  # more than one default block
    omega = 2.0 * np.pi * f_hz
    q = mountlab.frf(system, f_hz, "tf").response
    default = transmitted_forces(system, omega, q)
    small = transmitted_forces(system, omega, q, block=7)
    assert np.max(np.abs(default - small)) <= 1e-13 * np.max(np.abs(default))
    t = np.vstack([m.axis_vectors for m in system.mounts])
    element_force = element_stiffnesses(system, omega) * (q @ t.T)
    directions = np.vstack([m.rotation.T for m in system.mounts])  # row j: element j's global axis
    eager = (element_force[:, :, None] * directions[None, :, :]).reshape(f_hz.size, len(system.mounts), 3, 3)
    assert np.max(np.abs(default - eager.sum(axis=2))) <= 1e-12 * np.max(np.abs(default))
