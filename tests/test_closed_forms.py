"""Tier 1: closed forms and textbook cases.

Every expected number here is derived by hand in the docstrings below, never read back from mountlab.

The layout used throughout is the textbook symmetric mounting (Harris' Shock and Vibration Handbook,
ch. 3, "four identical isolators in a plane through the CG"): four identical mounts at (±a, ±b, 0)
relative to the CG, local axes u, v, w along global x, y, z, element stiffness k_x on u, k_y on v, k_z on w.
With Tᵢ = [I, Lᵢ] (paper notes, item 2) and K = Σ Tᵢᵀ diag(k_x, k_y, k_z) Tᵢ (item 3):

* translational block Σ diag(k) = 4 diag(k_x, k_y, k_z);
* coupling block diag(k) Σ Lᵢ = 0, because Σ rᵢ = 0;
* rotational block Σ Lᵢᵀ diag(k) Lᵢ. With r_z = 0, Lᵢ = [[0, 0, −r_y], [0, 0, r_x], [r_y, −r_x, 0]] and the
  entries are (θx, θx) = k_z r_y², (θy, θy) = k_z r_x², (θz, θz) = k_x r_y² + k_y r_x²,
  (θx, θy) = −k_z r_x r_y (which cancels over the four sign combinations), the rest zero.

So K = diag(4k_x, 4k_y, 4k_z, 4k_z b², 4k_z a², 4(k_x b² + k_y a²)), and with a diagonal inertia tensor every
dof is its own 1-dof oscillator: ω = √(K_ii / M_ii). The same holds for K(jω) of any element law, since it
enters exactly where k does (Eq. 1), so Method I responses are 1-dof receptances.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import mountlab
from mountlab.model import (
    Body,
    Excitation,
    Hydraulic,
    Hysteretic,
    KelvinVoigt,
    Mount,
    System,
    Table,
    rotation_xyz,
)

MASS = 100.0  # kg
INERTIA = np.diag([2.0, 3.0, 4.0])  # kg m^2
A, B = 0.3, 0.2  # m, mount half-spacings along x and y
KX, KY, KZ = 1.0e5, 2.0e5, 4.0e5  # N/m, per mount, along u = x, v = y, w = z
CX, CY, CZ = 40.0, 60.0, 90.0  # N s/m


def symmetric_system(
    element: Callable[[str], object],
    excitation: Excitation | None = None,
    rotation: Callable[[int], np.ndarray] | None = None,
) -> System:
    """Four mounts at (±A, ±B, 0); ``element(axis)`` builds the element on axis 'u', 'v' or 'w'."""
    positions = [(A, B, 0.0), (A, -B, 0.0), (-A, B, 0.0), (-A, -B, 0.0)]
    mounts = tuple(
        Mount(
            name=str(i + 1),
            position=np.array(p),
            rotation=np.eye(3) if rotation is None else rotation(i),
            elements=(element("u"), element("v"), element("w")),
        )
        for i, p in enumerate(positions)
    )
    return System(body=Body(MASS, INERTIA), mounts=mounts, excitation=excitation or Excitation())


def kelvin_voigt(axis: str) -> KelvinVoigt:
    return {"u": KelvinVoigt(KX, CX), "v": KelvinVoigt(KY, CY), "w": KelvinVoigt(KZ, CZ)}[axis]


# Hand-derived diagonal of K (module docstring), in dof order x, y, z, θx, θy, θz.
K_DIAG = np.array([4 * KX, 4 * KY, 4 * KZ, 4 * KZ * B**2, 4 * KZ * A**2, 4 * (KX * B**2 + KY * A**2)])
C_DIAG = np.array([4 * CX, 4 * CY, 4 * CZ, 4 * CZ * B**2, 4 * CZ * A**2, 4 * (CX * B**2 + CY * A**2)])
M_DIAG = np.array([MASS, MASS, MASS, *np.diag(INERTIA)])
DOFS = ("x", "y", "z", "rx", "ry", "rz")
F_HZ = np.linspace(0.5, 60.0, 400)  # spans every natural frequency (10-35 Hz) and beyond


def test_decoupled_natural_frequencies() -> None:
    omega = np.sqrt(K_DIAG / M_DIAG)
    expected = np.sort(omega) / (2 * np.pi)
    result = mountlab.modes(symmetric_system(kelvin_voigt), method="real")
    # rtol 1e-12: a symmetric-definite eigenproblem of a diagonal pencil; LAPACK is accurate to a few ulp.
    np.testing.assert_allclose(result.natural_frequencies_hz, expected, rtol=1e-12)


def test_decoupled_ke_fractions_and_dominant_dof() -> None:
    order = np.argsort(np.sqrt(K_DIAG / M_DIAG))
    result = mountlab.modes(symmetric_system(kelvin_voigt), method="real")
    assert result.dominant == tuple(DOFS[i] for i in order)
    # Each mode is a single dof, so its KE fraction is exactly 1 there and 0 elsewhere; 1e-12 absorbs the
    # rounding of eigenvectors of a diagonal pencil (off-diagonal components are O(eps)).
    np.testing.assert_allclose(result.ke_fractions, np.eye(6)[order], atol=1e-12)


def test_mode_shapes_are_mass_normalised_unit_vectors() -> None:
    order = np.argsort(np.sqrt(K_DIAG / M_DIAG))
    result = mountlab.modes(symmetric_system(kelvin_voigt), method="real")
    # Mode r of a diagonal pencil is e_i / √M_ii (φᵀMφ = 1, largest component positive).
    expected = np.eye(6)[:, order] / np.sqrt(M_DIAG[order])
    np.testing.assert_allclose(result.mode_shapes, expected, atol=1e-12)


def test_isotropic_mounts_do_not_care_about_orientation() -> None:
    """R (k I) Rᵀ = k I: with isotropic mounts any orientation gives the k_x = k_y = k_z closed form."""
    k = 2.0e5
    angles = np.deg2rad([[10, 20, 30], [-40, 5, 75], [90, -30, 0], [15, 60, -120]])
    system = symmetric_system(lambda axis: KelvinVoigt(k), rotation=lambda i: rotation_xyz(angles[i]))
    k_diag = np.array([4 * k, 4 * k, 4 * k, 4 * k * B**2, 4 * k * A**2, 4 * k * (A**2 + B**2)])
    expected = np.sort(np.sqrt(k_diag / M_DIAG)) / (2 * np.pi)
    result = mountlab.modes(system, method="real")
    # rtol 1e-12: as above; the rotations only add O(eps) rounding to K.
    np.testing.assert_allclose(result.natural_frequencies_hz, expected, rtol=1e-12)


@pytest.mark.parametrize(("dof", "load"), [(0, "force"), (3, "torque"), (5, "torque")])
def test_method_i_receptance_is_one_dof_kelvin_voigt(dof: int, load: str) -> None:
    """q_i = g / (K_ii − ω² M_ii + jω C_ii) for a unit load in dof i; every other dof stays still."""
    vector = np.zeros(3)
    vector[dof % 3] = 1.0
    excitation = Excitation(force=vector) if load == "force" else Excitation(torque=vector)
    result = mountlab.frf(symmetric_system(kelvin_voigt, excitation), F_HZ)
    w = 2 * np.pi * F_HZ
    expected = 1.0 / (K_DIAG[dof] - w**2 * M_DIAG[dof] + 1j * w * C_DIAG[dof])
    # rtol 1e-10: a 6x6 diagonal solve; near resonance the relative rounding grows like eps / (2ζ) with ζ
    # about 0.5 % here, i.e. ~1e-14, far inside 1e-10.
    np.testing.assert_allclose(result.response[:, dof], expected, rtol=1e-10)
    others = np.delete(result.response, dof, axis=1)
    # Exactly zero in exact arithmetic; 1e-12 of the peak allows rounding in the decoupled solve.
    assert np.max(np.abs(others)) <= 1e-12 * np.max(np.abs(expected))


def test_method_i_receptance_is_one_dof_hysteretic() -> None:
    """Structural damping: x = F / (4k(1 + jη) − ω² m) (Harris ch. 2, complex stiffness)."""
    k, eta = 1.5e5, 0.12
    system = symmetric_system(lambda axis: Hysteretic(k, eta), Excitation(force=np.array([1.0, 0, 0])))
    result = mountlab.frf(system, F_HZ)
    w = 2 * np.pi * F_HZ
    expected = 1.0 / (4 * k * (1 + 1j * eta) - w**2 * MASS)
    # rtol 1e-10: as for the Kelvin-Voigt receptance (η = 0.12 keeps the peak mild).
    np.testing.assert_allclose(result.dof("x"), expected, rtol=1e-10)


def test_table_with_constant_k_and_c_equals_kelvin_voigt() -> None:
    f_table = np.array([0.1, 1.0, 10.0, 100.0, 1000.0])

    def table(axis: str) -> Table:
        kv = kelvin_voigt(axis)
        return Table(f_table, np.full(5, kv.k), np.full(5, kv.c))

    excitation = Excitation(force=np.array([0.3, -0.2, 1.0]), torque=np.array([1.0, 2.0, -0.5]))
    tabled = mountlab.frf(symmetric_system(table, excitation), F_HZ)
    direct = mountlab.frf(symmetric_system(kelvin_voigt, excitation), F_HZ)
    # rtol 1e-12: PCHIP through constant data is the constant up to rounding of its Hermite basis (a few ulp).
    np.testing.assert_allclose(tabled.response, direct.response, rtol=1e-12)


def test_table_at_its_nodes_uses_the_measured_values() -> None:
    """At a table frequency the interpolant equals the data, so x = F / (4k(f) − ω²m + jω 4c(f))."""
    f_table = np.array([2.0, 5.0, 12.0, 20.0, 35.0, 60.0])
    k_table = np.array([1.0e5, 1.1e5, 1.3e5, 1.6e5, 2.0e5, 2.5e5])
    c_table = np.array([80.0, 70.0, 60.0, 50.0, 45.0, 40.0])

    def table(axis: str) -> Table | KelvinVoigt:
        return Table(f_table, k_table, c_table) if axis == "u" else kelvin_voigt(axis)

    system = symmetric_system(table, Excitation(force=np.array([1.0, 0, 0])))
    result = mountlab.frf(system, f_table)
    w = 2 * np.pi * f_table
    expected = 1.0 / (4 * k_table - w**2 * MASS + 1j * w * 4 * c_table)
    # rtol 1e-12: interpolation at a node returns the node value up to rounding (log/exp of f).
    np.testing.assert_allclose(result.dof("x"), expected, rtol=1e-12)


def test_hydraulic_mount_equals_its_mechanical_model_solved_directly() -> None:
    """Hydraulic mounts on u (Fig. 3b, paper Sec. 5.2 values): solve body x plus the four inertia-track
    masses x_M as one 5-dof system, independently of the element's K(jω):

        [−ω²m + 4(k_r + k_M + jω c_r)] x − k_M Σ x_Mi = F,
        −k_M x + (−ω² m_M + jω c_M + k_M) x_Mi = 0.
    """
    k_r, c_r, m_m, c_m, k_m = 512.95e3, 198.0, 62.8, 2666.0, 436.95e3

    def element(axis: str) -> Hydraulic | KelvinVoigt:
        return Hydraulic(k_r=k_r, c_r=c_r, m_M=m_m, c_M=c_m, k_M=k_m) if axis == "u" else kelvin_voigt(axis)

    system = symmetric_system(element, Excitation(force=np.array([1.0, 0, 0])))
    result = mountlab.frf(system, F_HZ)
    expected = np.empty(F_HZ.size, dtype=complex)
    for i, w in enumerate(2 * np.pi * F_HZ):
        d = np.zeros((5, 5), dtype=complex)
        d[0, 0] = -(w**2) * MASS + 4 * (k_r + k_m + 1j * w * c_r)
        d[0, 1:] = d[1:, 0] = -k_m
        d[1:, 1:] += np.eye(4) * (-(w**2) * m_m + 1j * w * c_m + k_m)
        expected[i] = np.linalg.solve(d, np.array([1.0, 0, 0, 0, 0]))[0]
    # rtol 1e-9: the two routes differ only in rounding, but the hydraulic notch and the k_M² cancellation
    # lose a few more digits than a plain 1-dof (condition of the 5x5 system up to ~1e4).
    np.testing.assert_allclose(result.dof("x"), expected, rtol=1e-9)


def test_static_deflection_is_diagonal_solve() -> None:
    """K q = [F; T + p × F] with the diagonal K above: q_i = g_i / K_ii; each mount carries its share."""
    force = np.array([120.0, -80.0, 300.0])  # N
    torque = np.array([5.0, -3.0, 2.0])  # N m
    point = np.array([0.05, 0.1, -0.15])  # m from the CG
    moment = torque + np.array(
        [
            point[1] * force[2] - point[2] * force[1],
            point[2] * force[0] - point[0] * force[2],
            point[0] * force[1] - point[1] * force[0],
        ]
    )  # r × F written out
    load = np.concatenate([force, moment])
    system = symmetric_system(kelvin_voigt, Excitation(torque=torque, force=force, point=point))
    result = mountlab.static(system)
    # rtol 1e-12: a 6x6 diagonal solve, rounding only.
    np.testing.assert_allclose(result.load, load, rtol=1e-12)
    np.testing.assert_allclose(result.displacement, load / K_DIAG, rtol=1e-12)
    # Mount i deflects by q_t + θ × r_i (paper notes, item 2), along u = x, v = y, w = z.
    q_t, theta = load[:3] / K_DIAG[:3], load[3:] / K_DIAG[3:]
    positions = [(A, B, 0.0), (A, -B, 0.0), (-A, B, 0.0), (-A, -B, 0.0)]
    expected_deflection = np.array([q_t + np.cross(theta, p) for p in positions])
    np.testing.assert_allclose(result.deflection, expected_deflection, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(
        result.force, expected_deflection * np.array([KX, KY, KZ]), rtol=1e-12, atol=1e-9
    )
    # Equilibrium of the body: the forces passed to the base add up to the applied force.
    np.testing.assert_allclose(result.force_global.sum(axis=0), force, rtol=1e-12)
