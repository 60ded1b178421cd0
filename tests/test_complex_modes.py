"""Methods II and III: complex modes, biorthonormality, modal FRF, and the paper's Tables 3(a) and 5.

Expected numbers come from the paper (Park and Singh, Tables 3(a) and 5), from closed forms, or from an
independent method (Method I direct inversion; LU solution of the state-space system).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.analysis._complex import direct_state_response, eigensolution, modal_response
from mountlab.assembly import extended_system, methods_supported
from mountlab.errors import MethodError
from mountlab.model import (
    Body,
    Excitation,
    Hydraulic,
    KelvinVoigt,
    Mount,
    System,
    Table,
    TransferFunction,
    rotation_xyz,
)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EXTENDED = ("mechanical", "tf", "tf-paper")


def _energy_relative_error(system: System, q: np.ndarray, q_ref: np.ndarray) -> float:
    """max over ω of ‖M^½ (q − q_ref)‖ / ‖M^½ q_ref‖: a unit-consistent (energy) norm of the 6-dof error."""
    w = np.sqrt(np.diag(system.body.mass_matrix))
    return float(np.max(np.linalg.norm((q - q_ref) * w, axis=1) / np.linalg.norm(q_ref * w, axis=1)))


@pytest.mark.parametrize(
    "path",
    sorted(p for p in EXAMPLES.glob("*.yaml") if not p.name.endswith((".spec.yaml", "_study.yaml"))),
    ids=lambda p: p.name,
)
def test_every_example_every_method_agrees_with_direct_inversion(path: Path) -> None:
    system = mountlab.load(path)
    supported = methods_supported(system)
    assert "direct" in supported and "mechanical" in supported and "tf" in supported
    f_hz = np.linspace(0.5, 100.0, 1500)
    direct = mountlab.frf(system, f_hz, "direct").response
    reference = None
    for method in (m for m in EXTENDED if m in supported):
        modal = mountlab.frf(system, f_hz, method)
        assert modal.method == method
        # Issue 3: Methods I, II (both forms) and III agree to a relative 1e-9 over 0.5-100 Hz.
        assert _energy_relative_error(system, modal.response, direct) < 1e-9
        modes = mountlab.modes(system, method)
        assert isinstance(modes, mountlab.ComplexModes)
        assert modes.biorthonormality < 1e-10 and modes.residual_right < 1e-10 and modes.residual_left < 1e-10
        np.testing.assert_allclose(modes.ke_fractions.sum(axis=1), 1.0, rtol=1e-12)
        if reference is None:
            reference = modes.eigenvalues
        else:
            # Eigenvalues of II and III agree to 1e-9 (relative).
            np.testing.assert_allclose(modes.eigenvalues, reference, rtol=1e-9)


def test_modal_response_matches_state_space_lu() -> None:
    """Modal superposition p = U (jωI − Λ)⁻¹ Vᵀ G equals (jωA + B)⁻¹ G solved by LU (incl. σ_fd forcing)."""
    system = mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    omega = 2 * np.pi * np.geomspace(0.5, 100, 60)
    for method in EXTENDED:
        ext = extended_system(system, method)
        q, _ = modal_response(eigensolution(ext), omega, system.excitation.generalized)
        lu = direct_state_response(ext, omega, system.excitation.generalized)
        assert _energy_relative_error(system, q, lu) < 1e-10


def test_paper_form_needs_sigma_fd() -> None:
    """Dropping the extra forcing σ_fd of Eq. 22d gives a wrong FRF (paper notes item 20b): the test can fail."""
    system = mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    ext = extended_system(system, "tf-paper")
    assert len(ext.forcing) == 2  # f and ḟ terms
    crippled = replace(ext, forcing=(ext.forcing[0],))
    omega = 2 * np.pi * np.linspace(0.5, 100, 400)
    direct = mountlab.frf(system, omega / (2 * np.pi)).response
    q, _ = modal_response(eigensolution(crippled), omega, system.excitation.generalized)
    assert _energy_relative_error(system, q, direct) > 1e-2


# Table 3(a), first column: rubber system with c = 300 N s/m on the compressive axis of mount 1
# (paper notes item 17). (dominant, ω_r [Hz], ζ [%]) as printed.
TABLE_3A = [
    ("x", 10.4, 0.4),
    ("y", 12.5, 0.8),
    ("z", 15.5, 1.6),
    ("rx", 22.2, 1.7),
    ("rz", 28.2, 1.7),
    ("ry", 32.3, 3.2),
]


@pytest.mark.parametrize("method", EXTENDED)
def test_table_3a_first_column(method: str) -> None:
    modes = mountlab.modes(mountlab.load(EXAMPLES / "park_singh_sec52_damped.yaml"), method)
    assert modes.natural_frequencies_hz.size == 6
    for r, (dof, f_hz, zeta_pct) in enumerate(TABLE_3A):
        assert modes.dominant[r] == dof
        # To the digits the paper prints (one decimal).
        assert round(float(modes.natural_frequencies_hz[r]), 1) == f_hz
        assert round(float(100 * modes.damping_ratios[r]), 1) == zeta_pct


# Table 5: modal KE fractions [%] of the hydraulic system (Sec. 5.2); per cell (Method III, Method II
# right, Method II adjoint in the paper's form). Rows: dofs; columns: modes.
TABLE_5_FREQ = [9.7, 10.4, 13.0, 17.3, 23.8, 29.2, 44.1]
TABLE_5 = {
    "x": [(6, 6, 0), (99, 99, 93), (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 1)],
    "y": [(40, 40, 6), (0, 0, 1), (91, 91, 56), (5, 5, 1), (1, 1, 0), (0, 0, 0), (1, 1, 2)],
    "z": [(38, 38, 14), (0, 0, 1), (8, 8, 16), (82, 82, 29), (3, 3, 0), (1, 1, 0), (5, 5, 5)],
    "rx": [(8, 8, 16), (0, 0, 1), (1, 1, 6), (10, 10, 25), (80, 80, 48), (2, 2, 0), (8, 8, 3)],
    "ry": [(5, 5, 49), (0, 0, 3), (0, 0, 16), (2, 2, 33), (6, 6, 30), (22, 22, 38), (71, 71, 84)],
    "rz": [(3, 3, 16), (0, 0, 1), (0, 0, 5), (2, 2, 13), (9, 9, 21), (76, 76, 61), (14, 14, 5)],
}
# Cells where our value rounds one unit away from the print (each within 0.55 % of the paper's value):
# (dof, mode index, column): 10.4 Hz x adjoint 92.45 vs 93; 13.0 Hz rx III and right 0.48 vs 1;
# 13.0 Hz rz adjoint 5.52 vs 5. An independent reproduction (numpy script written apart from mountlab)
# gives the same four cells.
TABLE_5_ONE_UNIT = {("x", 1, 2), ("rx", 2, 0), ("rx", 2, 1), ("rz", 2, 2)}
# Frequencies: 12.944 Hz is printed 13.0 and 44.158 Hz is printed 44.1 (one unit in the last digit).
TABLE_5_FREQ_ONE_UNIT = {2, 6}


def test_table_5_all_three_columns() -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    mech = mountlab.modes(system, "mechanical")
    paper_form = mountlab.modes(system, "tf-paper")
    remainder = mountlab.modes(system, "tf")
    columns = (mech.ke_fractions, paper_form.ke_fractions, paper_form.ke_fractions_adjoint)
    assert mech.natural_frequencies_hz.size == 7
    for r, f_hz in enumerate(TABLE_5_FREQ):
        computed = round(float(mech.natural_frequencies_hz[r]), 1)
        if r in TABLE_5_FREQ_ONE_UNIT:
            assert abs(computed - f_hz) == pytest.approx(0.1)
        else:
            assert computed == f_hz
    for dof, cells in TABLE_5.items():
        i = mountlab.DOF_NAMES.index(dof)
        for r, printed in enumerate(cells):
            for col, expected in enumerate(printed):
                value = 100 * columns[col][r, i]
                if (dof, r, col) in TABLE_5_ONE_UNIT:
                    assert abs(round(value) - expected) == 1
                else:
                    assert round(value) == expected, (dof, r, col, value)
    # Paper notes item 20: with the remainder form the adjoint fractions equal the right ones.
    np.testing.assert_allclose(remainder.ke_fractions_adjoint, remainder.ke_fractions, atol=1e-9)
    np.testing.assert_allclose(remainder.ke_fractions, mech.ke_fractions, atol=1e-9)


def test_hydraulic_mount_adds_one_highly_damped_mount_mode() -> None:
    """Sec. 6: a seventh eigenvalue with a high damping ratio arises from the hydraulic mount."""
    for method in EXTENDED:
        modes = mountlab.modes(mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml"), method)
        assert modes.kinds.count("mount") == 1
        r = modes.kinds.index("mount")
        assert modes.damping_ratios[r] > 0.2 > np.max(np.delete(modes.damping_ratios, r))


def _cube_system(element_factory, angles) -> System:  # type: ignore[no-untyped-def]
    """Eight identical isotropic mounts at the corners of a cube, isotropic body: triple eigenvalues."""
    q_rot = rotation_xyz(np.asarray(angles))
    rng = np.random.default_rng(7)
    mounts = []
    for i, corner in enumerate(np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3) * 0.25):
        own = rotation_xyz(rng.uniform(-np.pi, np.pi, 3))  # orientation is irrelevant for isotropic mounts
        mounts.append(Mount(str(i), q_rot @ corner, q_rot @ own, (element_factory(),) * 3))
    body = Body(mass=150.0, inertia=np.eye(3) * 6.0)
    return System(
        body=body, mounts=tuple(mounts), excitation=Excitation(torque=q_rot @ np.array([1.0, 0, 0]))
    )


@pytest.mark.parametrize("angles", [(0.3, -1.1, 2.0), (1.234, 0.5, -0.77)])
@pytest.mark.parametrize("method", EXTENDED)
def test_biorthonormal_with_triple_repeated_eigenvalues(method: str, angles: tuple[float, ...]) -> None:
    system = _cube_system(lambda: Hydraulic(k_r=2.0e5, c_r=150.0, m_M=30.0, c_M=1500.0, k_M=1.5e5), angles)
    sol = eigensolution(extended_system(system, method))
    lam = sol.eigenvalues
    # Every eigenvalue is (at least) triple: translations and rotations are each isotropic.
    for value in lam:
        assert np.sum(np.abs(lam - value) <= 1e-8 * np.abs(value)) >= 3
    assert sol.biorthonormality < 1e-10
    assert sol.biorthonormality_b < 1e-10
    # The modal FRF is right only if the clusters were re-biorthogonalised.
    f_hz = np.linspace(0.5, 100, 300)
    q, _ = modal_response(sol, 2 * np.pi * f_hz, system.excitation.generalized)
    assert _energy_relative_error(system, q, mountlab.frf(system, f_hz).response) < 1e-9


def _four_mount_system(w_element) -> System:  # type: ignore[no-untyped-def]
    shear = KelvinVoigt(k=112e3, c=12.0)
    mounts = []
    for i, (x, y) in enumerate([(0.318, -0.198), (0.318, 0.198), (-0.318, -0.198), (-0.318, 0.198)]):
        element = w_element if i == 0 else KelvinVoigt(k=280e3, c=30.0)
        angle = np.deg2rad(-30.0 if y < 0 else 30.0)
        mounts.append(
            Mount(str(i + 1), [x, y, -0.094], rotation_xyz(np.array([angle, 0, 0])), (shear, shear, element))
        )
    body = Body(mass=100.5, inertia=np.diag([1.65, 2.43, 2.54]))
    return System(body=body, mounts=tuple(mounts), excitation=Excitation(torque=[1.0, 0.0, 0.0]))


def test_first_order_and_third_order_denominators_use_a_first_order_realisation() -> None:
    """Method II (remainder form) realises den orders 1 and 3 in first-order form; the paper's form refuses."""
    zener = TransferFunction.from_coefficients([280e3 * 2e-3, 280e3], [5e-4, 1.0])  # k (1+τ1 s)/(1+τ2 s)
    poles = np.poly([-300.0, -900.0, -2500.0])
    zeros = np.poly([-200.0, -700.0, -2000.0])
    third = TransferFunction.from_coefficients(
        280e3 * zeros / zeros[-1] * poles[-1] / poles[-1], poles / poles[-1]
    )
    f_hz = np.geomspace(0.5, 100, 400)
    for element in (zener, third):
        system = _four_mount_system(element)
        direct = mountlab.frf(system, f_hz).response
        modal = mountlab.frf(system, f_hz, "tf").response
        assert _energy_relative_error(system, modal, direct) < 1e-9
        with pytest.raises(MethodError, match="tf-paper"):
            mountlab.modes(system, "tf-paper")
        modes = mountlab.modes(system, "tf")
        assert modes.biorthonormality < 1e-10
    # A first-order element adds one real (overdamped) eigenvalue.
    assert mountlab.modes(_four_mount_system(zener), "tf").kinds.count("overdamped") == 1


def test_numerator_of_order_four_in_the_paper_form() -> None:
    """b = 4 (Eq. 15): x'''' is eliminated too and σ_fd gains an f̈ term; FRF still equals Method I."""
    hyd = Hydraulic(k_r=512.95e3, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=436.95e3).transfer_function()
    num4 = np.polymul(hyd.num, [2e-4, 1.0])  # an extra zero at 5000 rad/s
    element = TransferFunction.from_coefficients(num4, hyd.den)
    system = _four_mount_system(element)
    ext = extended_system(system, "tf-paper")
    assert len(ext.forcing) == 3
    f_hz = np.linspace(0.5, 100, 600)
    direct = mountlab.frf(system, f_hz).response
    for method in ("tf", "tf-paper"):
        assert _energy_relative_error(system, mountlab.frf(system, f_hz, method).response, direct) < 1e-9


def test_table_element_is_refused_by_methods_two_and_three() -> None:
    table = Table(np.array([1.0, 10.0, 100.0]), np.array([2.8e5, 3.0e5, 3.5e5]), np.array([30.0, 25.0, 20.0]))
    system = _four_mount_system(table)
    for method in EXTENDED:
        with pytest.raises(
            MethodError, match=r"mount '1' axis w.*methods that work for this element: direct"
        ):
            mountlab.modes(system, method)
    assert mountlab.analysis._modes.default_modes_method(system) == "real"


def test_default_modes_method_is_the_richest_supported() -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    assert mountlab.modes(system).method == "mechanical"
    tf_only = _four_mount_system(TransferFunction.from_coefficients([1e-3 * 280e3, 280e3], [1e-4, 1.0]))
    assert mountlab.modes(tf_only).method == "tf"
