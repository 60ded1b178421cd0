"""Coupling: torque roll axis, elastic centre and axes, modal and response indices, Sec. 9 decoupling check.

Expected numbers come from the paper (Park and Singh, Tables 4 and 6, Eqs. 35, 39-41), from closed forms
(a layout with a centre of symmetry, the focalization condition), or from an independent method
(assembling the stiffness about the point directly; a general-purpose minimiser).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize

import mountlab
from mountlab.analysis._real import RealModes
from mountlab.assembly import extended_system, stiffness_matrix
from mountlab.design._coupling import (
    DECOUPLING_TOLERANCE,
    coupling,
    decoupling_check,
    elastic_centre,
    modal_coupling,
    response_coupling,
    roll_purity,
    torque_roll_axis,
)
from mountlab.design._focalize import elastic_centre_height, focalize
from mountlab.errors import InputError
from mountlab.model import Body, Excitation, Hydraulic, KelvinVoigt, Mount, System, rotation_xyz

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
Y, Z, RX, RZ = 1, 2, 3, 5

# --------------------------------------------------------------------------------------------------
# Table 4: the plane model of Fig. 10 (Sec. 8.1)
# --------------------------------------------------------------------------------------------------

# m = 70 kg, I_xx = 20 kg m^2 (I_yy, I_zz only make the body valid: with dofs [y, z, rx] they do not enter),
# k_a = 840 N/mm scaled, k_b = 840/5.8 N/mm fixed (paper notes item 19), phi = 22.5 deg, mounts at
# (±0.3, −0.3) m leaning inward going up (paper notes item 4: orientation +phi at +r_y).
PLANE = """
name: Park and Singh Fig. 10 plane model, k_a x {scale}
dofs: [y, z, rx]
body:
  mass: 70 kg
  inertia: {{xx: 20 kg*m^2, yy: 20 kg*m^2, zz: 20 kg*m^2}}
excitation:
  torque: [1 N*m, 0 N*m, 0 N*m]
mounts:
  - name: left
    position: [0 mm, -300 mm, -300 mm]
    orientation: [-22.5 deg, 0 deg, 0 deg]
    u: {{k: {kb} N/mm}}
    v: {{k: {kb} N/mm}}
    w: {{k: {ka} N/mm}}
  - name: right
    position: [0 mm, 300 mm, -300 mm]
    orientation: [22.5 deg, 0 deg, 0 deg]
    u: {{k: {kb} N/mm}}
    v: {{k: {kb} N/mm}}
    w: {{k: {ka} N/mm}}
"""
K_A_N_PER_MM = 840.0
L_K_NOMINAL = 5.8


def _plane(scale: float) -> mountlab.System:
    return mountlab.loads(PLANE.format(scale=scale, ka=K_A_N_PER_MM * scale, kb=K_A_N_PER_MM / L_K_NOMINAL))


# Paper Table 4: roll-mode KE fractions y, z, rx [%] and CE−CG [m].
TABLE_4 = {
    4.0: (31.9, 0.0, 68.1, 0.25),
    1.0: (0.0, 0.0, 100.0, 0.0),
    0.7: (10.1, 0.0, 89.9, 0.08),
    0.2: (33.5, 0.0, 66.5, 0.29),
}


@pytest.mark.parametrize("scale", list(TABLE_4))
def test_table_4_plane_model(scale: float) -> None:
    system = _plane(scale)
    assert system.dofs == ("y", "z", "rx")
    y, z, rx, distance = TABLE_4[scale]
    assert z == 0.0
    mc = modal_coupling(system, "real")
    xi = 100.0 * mc.ke_fractions[mc.roll_mode]
    ec = elastic_centre(system)
    # Eq. 35 in the library's signed form (paper notes item 4): z_e = r_z + r_y g(phi, L_k).
    lk = K_A_N_PER_MM * scale / (K_A_N_PER_MM / L_K_NOMINAL)
    z_e = elastic_centre_height(0.3, -0.3, math.radians(22.5), lk)
    # The plane model always has an exact elastic centre (two equations K_P,y-rx = K_P,z-rx = 0, two
    # unknowns p_y, p_z); it lies on the symmetry axis, and Eq. 35 is the same condition in closed form.
    assert ec.exact
    np.testing.assert_allclose(ec.position, [0.0, 0.0, z_e], atol=1e-12)
    # Dropped dofs carry nothing; z carries nothing by the left-right symmetry.
    assert np.all(xi[[0, 4, 5]] == 0.0) and abs(xi[Z]) < 1e-9
    assert mc.roll_purity == pytest.approx(xi[RX] / 100.0)
    if scale == 0.7:
        # This row differs from the print: y 10.3 % and rx 89.7 % (also found by an independent check)
        # against the printed 10.1 and 89.9, and CE−CG 0.076 m rounds to the printed 0.08. The printed
        # 10.1 % is what a scale of about 0.704 (not 0.7) gives; assert within the observed 0.2-point
        # difference (0.25 allowed), and the computed values at the printed digits.
        assert xi[Y] == pytest.approx(y, abs=0.25) and xi[RX] == pytest.approx(rx, abs=0.25)
        assert round(xi[Y], 1) == 10.3 and round(xi[RX], 1) == 89.7
        assert round(ec.distance_to_cg, 2) == distance
    elif scale == 0.2:
        # The fractions match the print; the distance is 0.283 m (an independent check agrees), printed
        # 0.29: assert within that 0.007 m difference, and 0.28 at the printed digits.
        assert round(xi[Y], 1) == y and round(xi[RX], 1) == rx
        assert ec.distance_to_cg == pytest.approx(distance, abs=0.008)
        assert round(ec.distance_to_cg, 2) == 0.28
    else:
        # Printed digits. At nominal k_a, L_k = 5.8 is 3 + 2√2 = 5.83 rounded, so the elastic centre is
        # 1.04 mm below the CG and y holds 0.003 %: 0 and 100.0 at the printed digits.
        assert round(xi[Y], 1) == y and round(xi[RX], 1) == rx
        assert round(ec.distance_to_cg, 2) == distance


def test_plane_elastic_centre_equals_the_direct_assembly_about_the_point() -> None:
    # Independent check of the change of reference point: move every mount by −p (positions relative to
    # the elastic centre) and assemble K again; the y-rx and z-rx couplings must vanish there.
    system = _plane(4.0)
    ec = elastic_centre(system)
    moved = replace(
        system,
        mounts=tuple(replace(m, position=m.position - ec.position) for m in system.mounts),
    )
    k = stiffness_matrix(moved)
    scale = np.sqrt(abs(k[Y, Y] * k[RX, RX]))
    assert abs(k[Y, RX]) / scale < 1e-13 and abs(k[Z, RX]) / scale < 1e-13
    np.testing.assert_allclose(ec.rotational_stiffness[0, 0], k[RX, RX], rtol=1e-12)


# --------------------------------------------------------------------------------------------------
# Elastic centre of 6-dof layouts
# --------------------------------------------------------------------------------------------------


def _symmetric_layout(centre: np.ndarray, seed: int = 7) -> System:
    """Three pairs of identical mounts at centre ± r_i with the same axes: centre is a centre of symmetry.

    For such a pair each element's coupling k e (r × e)ᵀ cancels that of its mirror, so K_P,tr = 0 at the
    centre exactly, whatever the orientations and rates.
    """
    rng = np.random.default_rng(seed)
    mounts = []
    for i in range(3):
        r = rng.uniform(-0.4, 0.4, 3)
        rot = rotation_xyz(rng.uniform(-np.pi, np.pi, 3))
        ks = rng.uniform(1e5, 8e5, 3)
        elements = (KelvinVoigt(ks[0], 20.0), KelvinVoigt(ks[1], 20.0), KelvinVoigt(ks[2], 50.0))
        mounts.append(Mount(f"{i}a", centre + r, rot, elements))
        mounts.append(Mount(f"{i}b", centre - r, rot, elements))
    body = Body(120.0, np.array([[6.0, 0.3, -0.2], [0.3, 9.0, 0.4], [-0.2, 0.4, 11.0]]))
    return System(body=body, mounts=tuple(mounts), excitation=Excitation(torque=np.array([1.0, 0.2, -0.1])))


def test_elastic_centre_found_at_a_known_point() -> None:
    centre = np.array([0.12, -0.05, 0.21])
    ec = elastic_centre(_symmetric_layout(centre))
    # 1e-9 m (the requirement); the solve is a 9x3 least squares on entries of size k|r| ≈ 1e5 N,
    # whose round-off is about 1e-16 relative, i.e. far below 1e-9 m.
    np.testing.assert_allclose(ec.position, centre, rtol=0, atol=1e-9)
    assert ec.exact and ec.coupling < 1e-12
    assert ec.distance_to_cg == pytest.approx(float(np.linalg.norm(centre)), abs=1e-9)


def test_principal_elastic_axes_are_rotation_eigenaxes_of_the_compliance() -> None:
    centre = np.array([0.12, -0.05, 0.21])
    system = _symmetric_layout(centre)
    ec = elastic_centre(system)
    compliance = np.linalg.inv(stiffness_matrix(system))[3:, 3:]
    for i in range(3):
        e = ec.principal_axes[:, i]
        # A moment about e rotates the body about e; the stiffness felt is the eigenvalue.
        np.testing.assert_allclose(compliance @ e, e / ec.principal_stiffnesses[i], rtol=1e-10)
    np.testing.assert_allclose(ec.principal_axes.T @ ec.principal_axes, np.eye(3), atol=1e-12)


def test_elastic_centre_and_axes_rotate_with_the_system() -> None:
    # Invariance: rotating the whole system (mount positions and axes, inertia, torque) by Q rotates the
    # elastic centre and the principal axes by Q and leaves distances, angles and the coupling unchanged.
    system = _symmetric_layout(np.array([0.12, -0.05, 0.21]))
    shifted = replace(
        system, mounts=(*system.mounts[:-1], replace(system.mounts[-1], position=np.array([0.3, 0.1, 0.0])))
    )
    q = rotation_xyz(np.array([0.3, -0.7, 1.1]))
    rotated = replace(
        shifted,
        body=Body(shifted.body.mass, q @ shifted.body.inertia @ q.T),
        mounts=tuple(replace(m, position=q @ m.position, rotation=q @ m.rotation) for m in shifted.mounts),
        excitation=Excitation(torque=q @ shifted.excitation.torque),
    )
    a, b = elastic_centre(shifted), elastic_centre(rotated)
    assert not a.exact  # the moved mount breaks the symmetry: a least-squares centre
    np.testing.assert_allclose(b.position, q @ a.position, atol=1e-12)
    np.testing.assert_allclose(np.abs(q @ a.principal_axes), np.abs(b.principal_axes), atol=1e-9)
    assert b.coupling == pytest.approx(a.coupling, rel=1e-10)
    np.testing.assert_allclose(b.axis_angles_to_tra, a.axis_angles_to_tra, atol=1e-9)
    np.testing.assert_allclose(b.axis_distances_to_tra, a.axis_distances_to_tra, atol=1e-12)


def test_least_squares_centre_agrees_with_a_general_minimiser() -> None:
    # Where no exact centre exists, the closed-form least-squares point minimises ‖K_P,tr‖_F; check it
    # against Nelder-Mead on the same objective (tolerance 1e-6 m: the minimiser's xatol).
    system = mountlab.load(EXAMPLES / "park_singh_sec52_rubber.yaml")
    ec = elastic_centre(system)
    k = stiffness_matrix(system)

    def objective(p: np.ndarray) -> float:
        skew = np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])
        return float(np.linalg.norm(k[:3, 3:] + k[:3, :3] @ skew) / 1e3)

    best = minimize(objective, np.zeros(3), method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-12})
    np.testing.assert_allclose(ec.position, best.x, atol=1e-6)
    assert not ec.exact and ec.coupling < ec.coupling_at_cg


def test_focalized_sec52_plane_elastic_centre_is_at_the_cg() -> None:
    # Sec. 5.2 rubber system with r_z from Eq. 38 (phi = 30 deg, L_k = 2.5, r_y = 198 mm: r_z = −93.53 mm,
    # paper notes item 16): the y-z-rx elastic centre is at the CG (round-off only).
    system = mountlab.load(EXAMPLES / "park_singh_sec52_rubber.yaml")
    r_z = focalize(0.198, phi=math.radians(30.0), stiffness_ratio=2.5).solutions[0].r_z
    assert r_z == pytest.approx(-0.09353, abs=5e-6)
    focal = replace(
        system,
        dofs=("y", "z", "rx"),
        mounts=tuple(
            replace(m, position=np.array([m.position[0], m.position[1], r_z])) for m in system.mounts
        ),
    )
    ec = elastic_centre(focal)
    assert ec.exact
    np.testing.assert_allclose(ec.position, 0.0, atol=1e-12)
    # With the printed r_z = −94 mm it is 0.47 mm below: Eq. 35.
    plane = replace(system, dofs=("y", "z", "rx"))
    expected = elastic_centre_height(0.198, -0.094, math.radians(30.0), 2.5)
    assert expected == pytest.approx(-0.00047, abs=1e-5)
    np.testing.assert_allclose(elastic_centre(plane).position, [0.0, 0.0, expected], atol=1e-12)


# --------------------------------------------------------------------------------------------------
# Torque roll axis
# --------------------------------------------------------------------------------------------------


def test_torque_roll_axis_of_a_tilted_body() -> None:
    # Inertia with principal axes rotated by 20 deg about z; a torque along the first principal axis
    # turns the body about that axis (I⁻¹T ∥ T for an eigenvector), 20 deg from x.
    q = rotation_xyz(np.array([0.0, 0.0, math.radians(20.0)]))
    inertia = q @ np.diag([8.0, 12.0, 14.0]) @ q.T
    system = _symmetric_layout(np.zeros(3))
    system = replace(system, body=Body(100.0, inertia), excitation=Excitation(torque=q[:, 0] * 50.0))
    tra = torque_roll_axis(system)
    np.testing.assert_allclose(np.abs(tra.direction), np.abs(q[:, 0]), atol=1e-14)
    assert tra.angle_to_x == pytest.approx(math.radians(20.0), abs=1e-12)
    assert tra.angles_to_principal_axes[0] == pytest.approx(0.0, abs=1e-7)
    np.testing.assert_allclose(tra.angles_to_principal_axes[1:], math.pi / 2, atol=1e-12)
    np.testing.assert_allclose(tra.vector[:3], 0.0, atol=1e-15)  # through the CG
    # A torque about x gives I⁻¹ e_x, not x: the TRA leans towards the soft principal axis.
    tra_x = torque_roll_axis(system, torque=[1.0, 0.0, 0.0])
    expected = np.linalg.solve(inertia, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(tra_x.direction, expected / np.linalg.norm(expected), atol=1e-14)


def test_torque_roll_axis_needs_a_torque() -> None:
    system = replace(_symmetric_layout(np.zeros(3)), excitation=Excitation())
    with pytest.raises(InputError, match="needs a torque"):
        torque_roll_axis(system)
    # The elastic centre relates to a unit torque about x then (paper notes item 1: x is the crankshaft).
    np.testing.assert_allclose(elastic_centre(system).tra.torque, [1.0, 0.0, 0.0])


# --------------------------------------------------------------------------------------------------
# Table 6 (Sec. 8.3): two hydraulic mounts, coupled and TRA-decoupled
# --------------------------------------------------------------------------------------------------


def _sec83() -> System:
    return mountlab.load(EXAMPLES / "park_singh_sec83_two_hydraulic.yaml")


def _tra_decoupled() -> System:
    # Paper notes item 15: the TRA-decoupled row has phi = 0 and r_z = 0 (at all four mounts here).
    system = _sec83()
    return replace(
        system,
        mounts=tuple(
            replace(m, position=np.array([m.position[0], m.position[1], 0.0]), rotation=np.eye(3))
            for m in system.mounts
        ),
    )


def _mode_near(frequencies: np.ndarray, f_hz: float) -> int:
    return int(np.argmin(np.abs(frequencies - f_hz)))


@pytest.mark.parametrize("method", ["mechanical", "tf", "tf-paper"])
def test_table_6_coupled_roll_mode(method: str) -> None:
    mc = modal_coupling(_sec83(), method)
    r = _mode_near(mc.natural_frequencies_hz, 9.3)
    assert mc.natural_frequencies_hz[r] == pytest.approx(9.3, abs=0.05)
    xi = 100.0 * mc.ke_fractions[r]
    # Paper: 0 / 88.5 / 0 / 11.3 / 0 / 0.2 %. Computed (and by an independent check) 0 / 88.3 / 0 / 11.5 /
    # 0 / 0.2: y and rx differ from the print by 0.2 points; assert within 0.3 points (right vectors, the
    # same for all three methods; paper notes item 20).
    np.testing.assert_allclose(xi, [0.0, 88.5, 0.0, 11.3, 0.0, 0.2], atol=0.3)
    np.testing.assert_allclose(np.round(xi, 1), [0.0, 88.3, 0.0, 11.5, 0.0, 0.2], atol=1e-9)
    # The paper's "roll mode" at 9.3 Hz is y-dominant here; the mode with the most roll is another one.
    assert mc.roll_mode != r and mc.roll_purity == pytest.approx(0.699, abs=0.001)


@pytest.mark.parametrize("method", ["mechanical", "tf", "tf-paper"])
def test_table_6_tra_decoupled(method: str) -> None:
    system = _tra_decoupled()
    mc = modal_coupling(system, method)
    r = _mode_near(mc.natural_frequencies_hz, 9.3)
    assert mc.natural_frequencies_hz[r] == pytest.approx(9.3, abs=0.05)
    # Paper: 0 / 0 / 0 / 100 / 0 / 0 %, right and adjoint vectors (round-off only: 1e-9 points).
    np.testing.assert_allclose(100.0 * mc.ke_fractions[r], [0, 0, 0, 100, 0, 0], atol=1e-9)
    np.testing.assert_allclose(100.0 * mc.ke_fractions_adjoint[r], [0, 0, 0, 100, 0, 0], atol=1e-9)
    check = decoupling_check(system, method)
    assert check.decoupled
    assert r in check.aligned_modes
    assert check.off_axis_energy < 1e-12 and check.off_axis_energy_adjoint < 1e-12
    assert check.roll_purity == pytest.approx(1.0, abs=1e-12)


def test_decoupling_check_of_the_coupled_case() -> None:
    check = decoupling_check(_sec83(), "mechanical")
    assert not check.decoupled and check.aligned_modes == ()
    # Best-aligned mode: 8.93 Hz, 69.9 % roll; cos² = roll purity for a TRA along x and diagonal M.
    assert check.frequency_hz == pytest.approx(8.93, abs=0.01)
    assert check.alignment**2 == pytest.approx(check.roll_purity, rel=1e-12)
    assert check.off_axis_energy > DECOUPLING_TOLERANCE


def test_response_index_under_torque() -> None:
    f = np.linspace(1.0, 40.0, 80)
    coupled = response_coupling(_sec83(), f)
    q = coupled.response.response
    m = np.diag(_sec83().body.mass_matrix)
    # For diagonal M and a torque about x the index is the brief's off-roll over roll response.
    off = np.sqrt(np.sum(np.delete(m * np.abs(q) ** 2, RX, axis=1), axis=1))
    np.testing.assert_allclose(coupled.index, off / np.sqrt(m[RX] * np.abs(q[:, RX]) ** 2), rtol=1e-12)
    assert coupled.peak_index > 1.0
    # Sec. 9: with a mode along the TRA the response stays on the TRA at every frequency, though the
    # hydraulic mounts' stiffness varies with frequency (index at round-off level).
    for method in ("direct", "mechanical"):
        decoupled = response_coupling(_tra_decoupled(), f, method)
        assert decoupled.peak_index < 1e-10


# --------------------------------------------------------------------------------------------------
# Eqs. 40-41: coupling terms of the roll equation with two hydraulic mounts (Method III)
# --------------------------------------------------------------------------------------------------


def _sec83_focalized() -> tuple[System, float]:
    # Eqs. 40-41 assume the rubber part focalized exactly (Eq. 38): r_z = −67.47 mm, not the printed −68.
    system = _sec83()
    r_z = focalize(0.198, phi=math.radians(15.0), stiffness_ratio=2.5).solutions[0].r_z
    mounts = tuple(replace(m, position=np.array([m.position[0], m.position[1], r_z])) for m in system.mounts)
    return replace(system, mounts=mounts), r_z


def _eq41(r_x: float, r_y: float) -> dict[str, float]:
    k_a, k_m, lk, phi = 512.95e3, 436.95e3, 2.5, math.radians(15.0)
    s, c = math.sin(phi), math.cos(phi)
    d = lk * s * s + c * c
    return {
        "k_rx_y": -2.0 * k_m * r_y * c * s / d,  # Eq. 41a
        "k_rx_rx": 4.0 * k_a * r_y**2 / d,  # Eq. 39 as corrected (paper notes item 11)
        "k_rx_rx_extra": 2.0 * k_m * r_y**2 * c * c / d**2,  # Eq. 41b with r_y -> r_y² (item 12)
        "k_rx_rz": -2.0 * k_m * r_x * r_y * c * s / d,  # Eq. 41c
        "k_rx_fd": k_m * r_y * c / d,  # Eq. 41d
    }


def test_eqs_40_41_equal_the_extended_stiffness_entries() -> None:
    # In Method III's K_Me the hydraulic mount's compressive axis carries k_r + k_M to the body and −k_M
    # to its inertia-track coordinate x_M. Row θx of K_Me is then Eq. 40's: K_Me[θx, y] = k_θxY,
    # K_Me[θx, θx] = k_θxθx + k'_θxθx, K_Me[θx, θz] = k_θxθz, K_Me[θx, x_M1] = +k_θx,fd,
    # K_Me[θx, x_M2] = −k_θx,fd (mount 1 at r_y = −198 mm, mount 2 at +198 mm; paper notes item 15).
    # The rubber part contributes nothing but 4 k_a r_y²/D to row θx because it is focalized (Eq. 38) and
    # symmetric fore and aft. Exact formulas on both sides: rtol 1e-12.
    system, _ = _sec83_focalized()
    ext = extended_system(system, "mechanical")
    k = ext.stiffness
    labels = list(ext.internal_labels)
    x_m1 = ext.n_body + labels.index("1.w.x_M")
    x_m2 = ext.n_body + labels.index("2.w.x_M")
    ref = _eq41(0.318, 0.198)
    assert k[RX, Y] == pytest.approx(ref["k_rx_y"], rel=1e-12)
    assert k[RX, RX] == pytest.approx(ref["k_rx_rx"] + ref["k_rx_rx_extra"], rel=1e-12)
    assert k[RX, RZ] == pytest.approx(ref["k_rx_rz"], rel=1e-12)
    assert k[RX, x_m1] == pytest.approx(ref["k_rx_fd"], rel=1e-12)
    assert k[RX, x_m2] == pytest.approx(-ref["k_rx_fd"], rel=1e-12)
    scale = math.sqrt(k[RX, RX] * k[Z, Z])
    assert abs(k[RX, Z]) / scale < 1e-14 and abs(k[RX, 0]) / scale < 1e-14 and abs(k[RX, 4]) / scale < 1e-14

    # All the coupling terms vanish with k_M → 0 (the paper's remark after Eq. 41): then row θx is Eq. 39.
    def weaken(mount: Mount) -> Mount:
        axial = mount.elements[2]
        if not isinstance(axial, Hydraulic):
            return mount
        return replace(mount, elements=(mount.elements[0], mount.elements[1], replace(axial, k_M=1e-6)))

    weak = replace(system, mounts=tuple(weaken(m) for m in system.mounts))
    kw = extended_system(weak, "mechanical").stiffness
    assert kw[RX, RX] == pytest.approx(ref["k_rx_rx"], rel=1e-9)
    assert abs(kw[RX, Y]) / scale < 1e-12


def test_eqs_40_41_in_the_plane_model() -> None:
    # The same entries with the plane model's kept dofs (y, z, rx) and two hydraulic mounts (no θz).
    system, _ = _sec83_focalized()
    plane = replace(
        system, dofs=("y", "z", "rx"), mounts=tuple(m for m in system.mounts if m.name in ("1", "2"))
    )
    ext = extended_system(plane, "mechanical")
    assert ext.n_body == 3
    k = ext.stiffness
    labels = list(ext.internal_labels)
    x_m1 = 3 + labels.index("1.w.x_M")
    x_m2 = 3 + labels.index("2.w.x_M")
    ref = _eq41(0.318, 0.198)
    i_y, i_rx = 0, 2
    assert k[i_rx, i_y] == pytest.approx(ref["k_rx_y"], rel=1e-12)
    assert k[i_rx, i_rx] == pytest.approx(ref["k_rx_rx"] / 2.0 + ref["k_rx_rx_extra"], rel=1e-12)
    assert k[i_rx, x_m1] == pytest.approx(ref["k_rx_fd"], rel=1e-12)
    assert k[i_rx, x_m2] == pytest.approx(-ref["k_rx_fd"], rel=1e-12)


# --------------------------------------------------------------------------------------------------
# Results and the combined report
# --------------------------------------------------------------------------------------------------


def test_roll_purity_and_real_alignment() -> None:
    system = _sec83()
    real = mountlab.modes(system, "real")
    assert isinstance(real, RealModes)
    mc = modal_coupling(system, "real")
    assert roll_purity(real) == pytest.approx(mc.roll_purity, rel=1e-14)
    # Real modes: the alignment is RealModes' own mass-weighted cosine; adjoint = right.
    np.testing.assert_allclose(mc.tra_alignment, real.tra_alignment, atol=1e-12)
    np.testing.assert_allclose(mc.tra_alignment_adjoint, mc.tra_alignment, atol=0)
    complex_modes = mountlab.modes(system, "mechanical")
    assert roll_purity(complex_modes) == pytest.approx(0.699, abs=0.001)


def test_coupling_report_to_dict() -> None:
    report = coupling(_sec83(), "mechanical", f_hz=np.array([5.0, 9.3, 20.0]))
    out = report.to_dict()
    assert set(out) == {"tra", "elastic_centre", "real", "modal", "decoupling", "response"}
    assert out["decoupling"]["decoupled"] is False
    assert len(out["response"]["index"]) == 3
    assert coupling(_sec83(), "real").response is None


def test_reduced_dofs_keep_the_tra_in_the_kept_rotations() -> None:
    # In the plane model only θx is kept: any torque with an x component turns the body about x, and a
    # torque with none starts no kept rotation.
    system = replace(_plane(1.0), excitation=Excitation(torque=np.array([2.0, 5.0, -1.0])))
    tra = torque_roll_axis(system)
    np.testing.assert_allclose(tra.vector, [0, 0, 0, 1, 0, 0], atol=0)
    with pytest.raises(InputError, match="kept rotations"):
        torque_roll_axis(system, torque=[0.0, 1.0, 0.0])
    ec = elastic_centre(system)
    assert ec.principal_axes.shape == (3, 1) and ec.distance_to_tra == pytest.approx(
        ec.distance_to_cg, abs=1e-15
    )
