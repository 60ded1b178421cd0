"""Focalized plane mounting (Sec. 8.1): Eqs. 35 and 38 and their inverse problems.

Expected numbers come from the paper (Sec. 5.2's r_z, paper notes item 16; Table 4's geometry), from
closed forms (L_k = 3 + 2√2 for Table 4's geometry, the product of the two tan φ roots), or from the
assembled stiffness and modes of mountings built from the solutions.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import mountlab
from mountlab.assembly import stiffness_matrix
from mountlab.design._coupling import elastic_centre, modal_coupling
from mountlab.design._focalize import Focalization, elastic_centre_height, focal_ratio, focalize
from mountlab.errors import InputError
from mountlab.model import Body, Excitation, KelvinVoigt, Mount, System, rotation_xyz

Y, RX = 1, 3
K_A = 280e3  # N/m, Sec. 5.2
C_A = 30.0  # N s/m


def _four_mounts(r_y: float, r_z: float, phi: float, lk: float, r_x: float = 0.318) -> System:
    """Sec. 5.2's body on four mounts at (±r_x, ±r_y, r_z), axes leaning inward by phi (paper notes item 4).

    L_c = L_k (proportional damping), so the complex modes have the real modes' shapes.
    """
    mounts = []
    for i, (x, y) in enumerate([(r_x, -r_y), (r_x, r_y), (-r_x, -r_y), (-r_x, r_y)]):
        rot = rotation_xyz(np.array([phi * math.copysign(1.0, y), 0.0, 0.0]))
        shear = KelvinVoigt(K_A / lk, C_A / lk)
        mounts.append(Mount(str(i + 1), np.array([x, y, r_z]), rot, (shear, shear, KelvinVoigt(K_A, C_A))))
    body = Body(100.5, np.diag([1.65, 2.43, 2.54]))
    return System(body=body, mounts=tuple(mounts), excitation=Excitation(torque=np.array([1.0, 0.0, 0.0])))


def test_sec52_height_from_eq38() -> None:
    # Paper notes item 16: Sec. 5.2's r_z = −94 mm is Eq. 38's −93.53 mm (phi = 30 deg, L_k = 2.5).
    result = focalize(0.198, phi=math.radians(30.0), stiffness_ratio=2.5)
    assert result.solved_for == "r_z" and len(result.solutions) == 1
    assert result.solutions[0].r_z * 1e3 == pytest.approx(-93.53, abs=0.005)
    assert result.solutions[0].elastic_centre_z == pytest.approx(0.0, abs=1e-15)
    # Eq. 35 for the printed −94 mm: the elastic centre is 0.47 mm below the CG.
    assert elastic_centre_height(0.198, -0.094, math.radians(30.0), 2.5) * 1e3 == pytest.approx(
        -0.47, abs=0.005
    )


def test_sec52_printed_height_cannot_be_focalized() -> None:
    # −94 mm is beyond the highest lift L_k = 2.5 allows, r_y (L_k − 1)/(2√L_k) = 93.92 mm: no phi exists.
    with pytest.raises(InputError, match="no inclination focalizes the pair"):
        focalize(0.198, r_z=-0.094, stiffness_ratio=2.5)
    assert 0.198 * 1.5 / (2 * math.sqrt(2.5)) * 1e3 == pytest.approx(93.92, abs=0.005)


def test_phi_solver_returns_both_roots() -> None:
    r_z = -0.198 * focal_ratio(math.radians(30.0), 2.5)
    result = focalize(0.198, r_z=r_z, stiffness_ratio=2.5)
    assert result.solved_for == "phi" and len(result.solutions) == 2
    tans = [math.tan(s.phi) for s in result.solutions]
    # Vieta: the roots of ρ L t² − (L − 1) t + ρ = 0 multiply to 1/L_k; 30 deg is one of them.
    assert tans[0] * tans[1] == pytest.approx(1 / 2.5, rel=1e-12)
    assert result.solutions[0].phi_deg == pytest.approx(30.0, abs=1e-9)
    assert result.solutions[1].phi_deg == pytest.approx(
        math.degrees(math.atan(1 / (2.5 * tans[0]))), abs=1e-9
    )
    for s in result.solutions:
        assert s.elastic_centre_z == pytest.approx(0.0, abs=1e-15)
    # Mounts at the CG height: phi = 0 (one root).
    at_cg = focalize(0.198, r_z=0.0, stiffness_ratio=2.5)
    assert [s.phi for s in at_cg.solutions] == [0.0]


def test_stiffness_ratio_solver_on_table_4_geometry() -> None:
    # r_y = |r_z| = 0.3 m, phi = 22.5 deg (tan = √2 − 1): L_k = (t + 1)/(t (1 − t)) = 3 + 2√2 = 5.83;
    # the paper's 5.8 is it rounded, which leaves Table 4's nominal CE 1.04 mm below the CG.
    result = focalize(0.3, r_z=-0.3, phi=math.radians(22.5))
    assert result.solved_for == "stiffness_ratio"
    assert result.solutions[0].stiffness_ratio == pytest.approx(3 + 2 * math.sqrt(2), rel=1e-12)
    assert elastic_centre_height(0.3, -0.3, math.radians(22.5), 5.8) * 1e3 == pytest.approx(-1.04, abs=0.005)


@pytest.mark.parametrize("root", [0, 1])
def test_mounting_designed_by_the_phi_solver_has_a_pure_roll_mode(root: int) -> None:
    # The check: a four-mount layout with phi from the solver has a real roll mode with more than
    # 99.99 % of its kinetic energy in rx. Focalization cancels K_y,θx exactly and the fore-aft and
    # left-right symmetry the rest of row θx, so the fraction is 1 to round-off (asserted to 1e-12).
    r_y, r_z, lk = 0.198, -0.080, 2.5
    phi = focalize(r_y, r_z=r_z, stiffness_ratio=lk).solutions[root].phi
    system = _four_mounts(r_y, r_z, phi, lk)
    real = modal_coupling(system, "real")
    assert real.roll_purity > 0.9999
    assert real.roll_purity == pytest.approx(1.0, abs=1e-12)
    # Kelvin-Voigt mounts with L_c = L_k: the complex (Method III) roll mode is as pure.
    assert modal_coupling(system, "mechanical").roll_purity == pytest.approx(1.0, abs=1e-12)
    # And the plane elastic centre is at the CG.
    ec = elastic_centre(replace(system, dofs=("y", "z", "rx")))
    np.testing.assert_allclose(ec.position, 0.0, atol=1e-12)
    # Without the solver (phi off by 5 deg) the roll mode couples with y and fails the 99.99 % criterion.
    off = _four_mounts(r_y, r_z, phi + math.radians(5.0), lk)
    assert modal_coupling(off, "real").roll_purity < 0.9999


def test_the_inclination_sense_of_paper_notes_item_4() -> None:
    # +phi at +r_y (compressive axis (0, −sin φ, cos φ)) makes Eq. 38 exactly K_y,θx = 0; the opposite
    # sense (axes leaning outward) does not.
    r_y, lk, phi = 0.198, 2.5, math.radians(30.0)
    r_z = focalize(r_y, phi=phi, stiffness_ratio=lk).solutions[0].r_z
    system = _four_mounts(r_y, r_z, phi, lk)
    k = stiffness_matrix(system)
    w = system.mounts[1].rotation[:, 2]
    np.testing.assert_allclose(w, [0.0, -math.sin(phi), math.cos(phi)], atol=1e-15)
    assert abs(k[Y, RX]) / math.sqrt(k[Y, Y] * k[RX, RX]) < 1e-14
    outward = _four_mounts(r_y, r_z, -phi, lk)
    k_out = stiffness_matrix(outward)
    assert abs(k_out[Y, RX]) / math.sqrt(k_out[Y, Y] * k_out[RX, RX]) > 0.1


def test_roll_stiffness_per_rate_matches_the_assembly() -> None:
    # k_θxθx of four mounts = 4 k_a × roll_stiffness_per_rate, focalized or not; focalized it is
    # r_y²/(L_k sin²φ + cos²φ) (Eq. 39 as corrected in paper notes item 11).
    r_y, lk, phi = 0.198, 2.5, math.radians(30.0)
    focal = focalize(r_y, phi=phi, stiffness_ratio=lk).solutions[0]
    d = lk * math.sin(phi) ** 2 + math.cos(phi) ** 2
    assert focal.roll_stiffness_per_rate == pytest.approx(r_y**2 / d, rel=1e-12)
    for r_z in (focal.r_z, -0.12):
        checked = focalize(r_y, r_z=r_z, phi=phi, stiffness_ratio=lk)
        assert checked.solved_for == "elastic_centre"
        k = stiffness_matrix(_four_mounts(r_y, r_z, phi, lk))
        assert k[RX, RX] == pytest.approx(4 * K_A * checked.solutions[0].roll_stiffness_per_rate, rel=1e-12)


def test_eq35_equals_the_elastic_centre_of_the_assembled_pair() -> None:
    # Eq. 35 against the elastic centre found from the assembled plane stiffness, over a range of L_k
    # and phi (Fig. 11's sweep); exact formulas both: 1e-12 m.
    for lk in (0.5, 1.16, 2.5, 4.06, 5.8, 23.2):
        for phi_deg in (5.0, 22.5, 40.0):
            phi = math.radians(phi_deg)
            system = replace(_four_mounts(0.3, -0.3, phi, lk), dofs=("y", "z", "rx"))
            z_e = elastic_centre_height(0.3, -0.3, phi, lk)
            np.testing.assert_allclose(elastic_centre(system).position, [0.0, 0.0, z_e], atol=1e-12)


def test_no_solution_and_bad_input_raise() -> None:
    with pytest.raises(InputError, match="L_k = 1"):
        focalize(0.2, r_z=-0.05, stiffness_ratio=1.0)
    with pytest.raises(InputError, match="arbitrary"):
        focalize(0.2, r_z=0.0, stiffness_ratio=1.0)
    with pytest.raises(InputError, match="phi = 0"):
        focalize(0.2, r_z=-0.05, phi=0.0)
    # −r_z/r_y must lie between −tan φ and 1/tan φ for some L_k > 0: 2.0 > 1/tan 30° = 1.73.
    with pytest.raises(InputError, match="no positive stiffness ratio"):
        focalize(0.1, r_z=-0.2, phi=math.radians(30.0))
    with pytest.raises(InputError, match="give two of"):
        focalize(0.2, r_z=-0.05)
    with pytest.raises(InputError, match="r_y"):
        focalize(-0.2, r_z=-0.05, stiffness_ratio=2.0)
    with pytest.raises(InputError, match="between -90 and 90"):
        focalize(0.2, r_z=-0.05, phi=math.pi / 2)
    with pytest.raises(InputError, match="must be positive"):
        focalize(0.2, phi=0.3, stiffness_ratio=0.0)


def test_result_to_dict() -> None:
    result = focalize(0.198, r_z=-0.08, stiffness_ratio=2.5)
    assert isinstance(result, Focalization)
    out = result.to_dict()
    assert out["solved_for"] == "phi" and len(out["solutions"]) == 2
    assert set(out["solutions"][0]) == {
        "r_y_m",
        "r_z_m",
        "phi_rad",
        "stiffness_ratio",
        "elastic_centre_z_m",
        "roll_stiffness_per_rate_m2",
    }
    # Frozen.
    with pytest.raises(AttributeError):
        result.solutions[0].phi = 0.0  # type: ignore[misc]


def test_loaded_file_matches_the_built_system() -> None:
    # The system-file sense: orientation [+phi, 0, 0] at +r_y is the builder's (paper notes item 4).
    text = f"""
name: focal pair
dofs: [y, z, rx]
body:
  mass: 70 kg
  inertia: {{xx: 20 kg*m^2, yy: 20 kg*m^2, zz: 20 kg*m^2}}
mounts:
  - name: left
    position: [0 mm, -300 mm, -300 mm]
    orientation: [-22.5 deg, 0 deg, 0 deg]
    u: {{k: {840 / 5.8} N/mm}}
    v: {{k: {840 / 5.8} N/mm}}
    w: {{k: 840 N/mm}}
  - name: right
    position: [0 mm, 300 mm, -300 mm]
    orientation: [22.5 deg, 0 deg, 0 deg]
    u: {{k: {840 / 5.8} N/mm}}
    v: {{k: {840 / 5.8} N/mm}}
    w: {{k: 840 N/mm}}
"""
    ec = elastic_centre(mountlab.loads(text))
    expected = elastic_centre_height(0.3, -0.3, math.radians(22.5), 5.8)
    np.testing.assert_allclose(ec.position, [0.0, 0.0, expected], atol=1e-12)
