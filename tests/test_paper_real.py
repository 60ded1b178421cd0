"""Tier 4: the paper's Sec. 5.2 focalized system (Table 3(a), Eqs. 38-39) with real modes.

Expected numbers are the paper's printed values (Park and Singh, Table 3(a)) or closed forms derived here
from the focalized geometry of paper notes, item 4.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.assembly import dynamic_stiffness_matrix, mass_matrix, stiffness_matrix
from mountlab.model import System

# Sec. 5.2 inputs (paper notes, item 17).
K_A = 280e3  # N/m, compressive
L_K = 2.5  # k_a / k_b
PHI = np.deg2rad(30.0)
R_Y = 0.198  # m
I_XX = 1.65  # kg m^2

# Table 3(a), first column ("k ≠ k(ω), c ≠ c(ω)"): ω_r [Hz], ζ [%] and the dominant dof of each row.
TABLE_3A_HZ = np.array([10.4, 12.5, 15.5, 22.2, 28.2, 32.3])
TABLE_3A_ZETA_PCT = np.array([0.4, 0.8, 1.6, 1.7, 1.7, 3.2])
TABLE_3A_DOMINANT = ("x", "y", "z", "rx", "rz", "ry")


def eq38_rz(l_k: float = L_K, phi: float = PHI, r_y: float = R_Y) -> float:
    """Eq. 38: r_z / r_y = (L_k − 1) tan φ / (L_k tan² φ + 1), with the sign of paper notes, item 4 (mounts
    below the CG, r_z < 0)."""
    return -r_y * (l_k - 1.0) * np.tan(phi) / (l_k * np.tan(phi) ** 2 + 1.0)


def with_rz(system: System, r_z: float) -> System:
    mounts = tuple(
        dataclasses.replace(m, position=np.array([m.position[0], m.position[1], r_z])) for m in system.mounts
    )
    return dataclasses.replace(system, mounts=mounts)


@pytest.fixture(scope="module")
def rubber(examples_dir: Path) -> System:
    return mountlab.load(examples_dir / "park_singh_sec52_rubber.yaml")


def test_real_natural_frequencies_match_table_3a(rubber: System) -> None:
    result = mountlab.modes(rubber, method="real")
    # 0.1 Hz (the tolerance): Table 3(a) lists the complex solution with damping, which moves the
    # frequencies by up to ~0.07 Hz from the undamped ones (θy: 32.40 Hz real vs 32.3 printed, the closest
    # call, 0.0999 Hz).
    np.testing.assert_allclose(result.natural_frequencies_hz, TABLE_3A_HZ, rtol=0, atol=0.1)
    assert result.dominant == TABLE_3A_DOMINANT


def test_assembled_k_and_c_reproduce_table_3a_complex_column(examples_dir: Path) -> None:
    """The complex column itself, at the printed digits, from mountlab's assembled M, K and C with an
    eigensolution written here (first-order form, |λ|/2π and −Re λ/|λ|, paper notes, item 6).

    Table 3(a) is the system with 10 c_a on the compressive axis of mount 1 (paper notes, item 17)."""
    system = mountlab.load(examples_dir / "park_singh_sec52_damped.yaml")
    m = mass_matrix(system)
    k = stiffness_matrix(system)
    # Kelvin-Voigt elements only: Im D(ω) / ω is the constant C at any ω > 0.
    c = dynamic_stiffness_matrix(system, np.array([1.0]))[0].imag
    a = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    lam = np.linalg.eigvals(a)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    f_hz = np.abs(lam) / (2 * np.pi)
    zeta_pct = 100 * (-lam.real / np.abs(lam))
    # Half a unit in the last printed digit (the paper rounds to 0.1 Hz and 0.1 %), plus 1e-9 for rounding.
    np.testing.assert_allclose(f_hz, TABLE_3A_HZ, rtol=0, atol=0.05 + 1e-9)
    np.testing.assert_allclose(zeta_pct, TABLE_3A_ZETA_PCT, rtol=0, atol=0.05 + 1e-9)


def test_eq38_value() -> None:
    # Paper notes, item 16: Eq. 38 gives −93.53 mm, printed as −94 mm in Sec. 5.2. 5e-6 m = the 0.01 mm digit.
    assert eq38_rz() == pytest.approx(-0.09353, abs=5e-6)


def test_eq38_decouples_lateral_and_roll(rubber: System) -> None:
    """K[y, θx] per mount (+r_y side, axes w = (0, −s, c), v = (0, c, s)) is
    −k_a s (r_z s + r_y c) + k_b c (r_y s − r_z c), which vanishes exactly when Eq. 38 holds."""
    k = stiffness_matrix(with_rz(rubber, eq38_rz()))
    # The terms of the sum are ~k_a r_y ~ 6e4 N; cancellation leaves rounding of ~1e-16 of that.
    assert abs(k[1, 3]) <= 1e-12 * np.sqrt(k[1, 1] * k[3, 3])
    # θx couples to nothing else either: x, z, θy, θz cancel by the ±r_x, ±r_y symmetry.
    others = np.delete(k[3], 3)
    assert np.max(np.abs(others)) <= 1e-12 * np.sqrt(k[3, 3] * np.max(np.diag(k)))


def test_eq38_roll_mode_is_pure_roll(rubber: System) -> None:
    result = mountlab.modes(with_rz(rubber, eq38_rz()), method="real")
    roll = TABLE_3A_DOMINANT.index("rx")
    assert result.dominant[roll] == "rx"
    # Exact decoupling: the roll mode is θx alone, so its fraction is 1 up to rounding (1e-12); this is far
    # stronger than the "> 0.9999".
    assert result.ke_fractions[roll, 3] >= 1 - 1e-12


def test_file_rz_of_94_mm_is_decoupled_to_the_paper_digits(rubber: System) -> None:
    """With r_z = −94 mm (0.47 mm off Eq. 38, paper notes, item 16) the roll mode is still > 99.99 % θx."""
    result = mountlab.modes(rubber, method="real")
    roll = result.dominant.index("rx")
    assert result.ke_fractions[roll, 3] > 0.9999
    # ... but not exactly: K[y, θx] is small but present (≈ 289 N/rad, from the per-mount formula above).
    k = stiffness_matrix(rubber)
    r_z = -0.094
    s, c = np.sin(PHI), np.cos(PHI)
    k_y_rx = 4 * (-K_A * s * (r_z * s + R_Y * c) + K_A / L_K * c * (R_Y * s - r_z * c))
    # rtol 1e-9: the hand formula and the assembly differ only in rounding (the value is a difference of
    # terms ~1e5 times larger, so ~1e-11 relative is the rounding floor).
    assert k[1, 3] == pytest.approx(k_y_rx, rel=1e-9)


def test_eq39_corrected_roll_stiffness(rubber: System) -> None:
    """Per mount, roll θx moves the mount point by θx (0, −r_z, r_y), so with the axes of item 4

        k_θxθx = 4 [k_a (r_y cos φ + r_z sin φ)² + k_b (r_y sin φ − r_z cos φ)²].

    Substituting r_z from Eq. 38, with D = L_k sin² φ + cos² φ: r_y c + r_z s = r_y c / D and
    r_y s − r_z c = r_y L_k s / D, so k_θxθx = 4 k_a r_y² (c² + L_k s²) / D² = 4 k_a r_y² / D, which is paper
    notes, item 11. (Eq. 39 as printed, 4 k_a r_y² (sin² φ / L_k + cos² φ), is the same formula at r_z = 0,
    where the roll is not decoupled; both are checked.)
    """
    d = L_K * np.sin(PHI) ** 2 + np.cos(PHI) ** 2
    corrected = 4 * K_A * R_Y**2 / d
    k = stiffness_matrix(with_rz(rubber, eq38_rz()))
    # rtol 1e-12: rounding only.
    assert k[3, 3] == pytest.approx(corrected, rel=1e-12)
    printed = 4 * K_A * R_Y**2 * (np.sin(PHI) ** 2 / L_K + np.cos(PHI) ** 2)
    assert stiffness_matrix(with_rz(rubber, 0.0))[3, 3] == pytest.approx(printed, rel=1e-12)
    # The two differ by 14 %: the correction matters at the paper's digits.
    assert abs(corrected / printed - 1) > 0.1


def test_eq39_roll_frequency_is_the_one_dof_closed_form(rubber: System) -> None:
    """With Eq. 38 the 6-dof system reduces to Eq. 39, I_xx θ̈x + k_θxθx θx = T: ω = √(k_θxθx / I_xx)."""
    d = L_K * np.sin(PHI) ** 2 + np.cos(PHI) ** 2
    expected = np.sqrt(4 * K_A * R_Y**2 / d / I_XX) / (2 * np.pi)
    result = mountlab.modes(with_rz(rubber, eq38_rz()), method="real")
    roll = result.dominant.index("rx")
    # rtol 1e-12: eigenvalue of a pencil in which θx is an exact 1x1 block.
    assert result.natural_frequencies_hz[roll] == pytest.approx(expected, rel=1e-12)
    # ... and the roll mode is the torque roll axis of the file's torque [1, 0, 0] (alignment 1).
    assert result.tra_alignment[roll] == pytest.approx(1.0, abs=1e-12)
