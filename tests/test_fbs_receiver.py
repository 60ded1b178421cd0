"""LM-FBS of a mounting system with a receiver given by FRFs (analysis/_receiver_fbs.py): against the
same masses and springs assembled directly, with noisy FRFs against first-order perturbation theory, and
the refusals (missing pairs, reciprocity, a node without stiffness, 0 Hz on a floating source)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import _receiver_systems as rs
from mountlab.analysis._receiver_fbs import couple_by_fbs
from mountlab.analysis._tpa import paths
from mountlab.errors import InputError
from mountlab.model.body import skew_L
from mountlab.model.elements import KelvinVoigt
from mountlab.model.measured_receiver import MeasuredReceiver

F_HZ = np.geomspace(1.0, 150.0, 240)


@pytest.fixture(scope="module")
def fe() -> rs.FeVehicle:
    return rs.fe_vehicle()


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    """max over frequency and columns of |a − b| / max_f |b| (per column)."""
    return float(np.max(np.abs(a - b) / np.max(np.abs(b), axis=0)))


def test_fbs_with_synthesised_frfs_equals_the_directly_assembled_coupling(fe: rs.FeVehicle) -> None:
    q_ref, x_ref, forces_ref = rs.direct_coupled(fe, F_HZ)
    receiver, _ = rs.measured_receiver(fe, F_HZ)
    coupled = couple_by_fbs(rs.measured_system(receiver), F_HZ)
    # Tolerance 1e-9 (the issue's): both are double-precision solves; the FBS subtraction Y − Y Bᵀ λ
    # loses about log10 cond(B Y Bᵀ) <= 4 digits on this grid, leaving ~1e-12.
    assert _rel(coupled.q, q_ref) < 1e-9
    assert _rel(coupled.targets, rs.target_values(x_ref)) < 1e-9
    assert _rel(coupled.node_displacement.reshape(F_HZ.size, -1), x_ref[:, :3].reshape(F_HZ.size, -1)) < 1e-9
    assert _rel(coupled.element_force, forces_ref) < 1e-9
    # The interface forces (Lagrange multipliers) are the mounts' forces on each node, Σ_j d_j F_j.
    g = np.zeros((F_HZ.size, 3, 3), dtype=complex)
    for j, mount in enumerate(rs.mounts()):
        g[:, j] = forces_ref[:, 3 * j : 3 * j + 3] @ mount.rotation.T
    assert _rel(coupled.interface_force.reshape(F_HZ.size, -1), g.reshape(F_HZ.size, -1)) < 1e-9
    # The same with the modal receiver's own synthesis in place of the 'measured' data.
    modal = couple_by_fbs(rs.modal_system(fe), F_HZ)
    assert _rel(modal.targets, rs.target_values(x_ref)) < 1e-9


def _source_node_receptance(f_hz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Y_s at the 9 node coordinates and the source's uncoupled node displacement Y_s,n f, from the
    source's Z_s over [q (6); x (9, massless)] written out here."""
    body = rs.powertrain()
    omega = 2 * np.pi * f_hz
    n = 15
    z = np.zeros((omega.size, n, n), dtype=complex)
    z[:, :6, :6] = -(omega**2)[:, None, None] * body.mass_matrix
    for node, mount in enumerate(rs.mounts()):
        lever = np.hstack([np.eye(3), skew_L(mount.position)])
        for a in range(3):
            e = mount.rotation[:, a]
            t = np.zeros(n)
            t[:6] = e @ lever
            t[6 + 3 * node : 9 + 3 * node] = -e
            z += mount.elements[a].dynamic_stiffness(omega)[:, None, None] * np.outer(t, t)
    rhs = np.zeros((n, 10))
    rhs[:6, 0] = rs.EXCITATION.generalized
    rhs[6:, 1:] = np.eye(9)
    y = np.linalg.solve(z, np.broadcast_to(rhs, (omega.size, n, 10)))
    return y[:, 6:, 1:], y[:, 6:, 0]


def test_noisy_frfs_stay_within_the_first_order_perturbation_bound(fe: rs.FeVehicle) -> None:
    rows, cols = rs.synthesised_pairs()
    rng = np.random.default_rng(20261216)
    # 0.5 % multiplicative complex noise (each part normal with σ = 0.5 %/√2) on every measured pair.
    eps = (rng.normal(size=(F_HZ.size, len(rows))) + 1j * rng.normal(size=(F_HZ.size, len(rows)))) * (
        0.005 / np.sqrt(2.0)
    )
    noisy, clean = rs.measured_receiver(fe, F_HZ, noise=eps)
    exact = couple_by_fbs(rs.measured_system(rs.measured_receiver(fe, F_HZ)[0]), F_HZ)
    got = couple_by_fbs(rs.measured_system(noisy), F_HZ)
    error = got.targets - exact.targets
    # Derivation. y = H_tn λ with λ = A⁻¹ x₀, A = Y_s,nn + H_nn, x₀ the source's uncoupled node
    # displacement. With H → H + ΔH (ΔH_ij = ε_ij H_ij) and to first order,
    #   δλ = −A⁻¹ ΔH_nn λ,   δy = ΔH_tn λ + H_tn δλ = ΔH_tn λ − w ΔH_nn λ,   w = H_tn A⁻¹,
    # so |δy| <= Σ_j |ΔH_tj| |λ_j| + Σ_ij |w_i| |ΔH_ij| |λ_j| =: B (the triangle inequality), and the
    # remainder is of the order κ = ‖A⁻¹ ΔH_nn‖₂ relative to B.
    y_s, x0 = _source_node_receptance(F_HZ)
    n9 = len(rs.ATTACHMENT_DOFS)
    index = {d: k for k, d in enumerate(rs.ATTACHMENT_DOFS)}
    h_nn = np.zeros((F_HZ.size, n9, n9), dtype=complex)
    d_nn = np.zeros_like(h_nn)
    n_t = len(rs.TARGETS)
    h_tn = np.zeros((F_HZ.size, n_t, n9), dtype=complex)
    d_tn = np.zeros_like(h_tn)
    targets = [f"{node}.{axis}" for _, node, axis in rs.TARGETS]
    for p, (r, c) in enumerate(zip(rows, cols, strict=True)):
        if r in index and c in index:
            for i, j in ((index[r], index[c]), (index[c], index[r])):  # one direction measured: reciprocity
                h_nn[:, i, j] = clean[:, p]
                d_nn[:, i, j] = clean[:, p] * eps[:, p]
        else:
            h_tn[:, targets.index(r), index[c]] = clean[:, p]
            d_tn[:, targets.index(r), index[c]] = clean[:, p] * eps[:, p]
    for t, dof in enumerate(targets):
        if dof in index:  # a target at an attachment: its row of the attachment block
            h_tn[:, t] = h_nn[:, index[dof]]
            d_tn[:, t] = d_nn[:, index[dof]]
    a = y_s + h_nn
    lam = np.linalg.solve(a, x0[..., None])[..., 0]
    # The derivation's λ is the coupled interface force; check that against the FBS first.
    assert _rel(exact.interface_force.reshape(F_HZ.size, -1), lam) < 1e-9
    w = np.linalg.solve(np.swapaxes(a, 1, 2), np.swapaxes(h_tn, 1, 2)).swapaxes(1, 2)  # H_tn A⁻¹
    linear = np.einsum("ftj,fj->ft", d_tn, lam) - np.einsum("fti,fij,fj->ft", w, d_nn, lam)
    bound = np.einsum("ftj,fj->ft", np.abs(d_tn), np.abs(lam)) + np.einsum(
        "fti,fij,fj->ft", np.abs(w), np.abs(d_nn), np.abs(lam)
    )
    kappa = np.linalg.norm(np.linalg.solve(a, d_nn), ord=2, axis=(1, 2))
    assert kappa.max() < 0.2  # the expansion holds: the noise is small against the interface problem
    slack = 1.0 + 3.0 * kappa / (1.0 - kappa)  # the remainder, O(κ) relative to B
    assert np.all(np.abs(error) <= bound * slack[:, None])
    # And the first-order prediction is the error, up to the second-order remainder.
    assert np.all(np.abs(error - linear) <= 3.0 * kappa[:, None] / (1.0 - kappa[:, None]) * bound)
    # The noise shows: the error is not negligible against the bound (the test could fail).
    assert np.median(np.abs(error) / bound) > 0.05


def test_sum_of_paths_equals_the_total_at_every_frequency(fe: rs.FeVehicle) -> None:
    receiver, _ = rs.measured_receiver(fe, F_HZ)
    result = paths(rs.measured_system(receiver), F_HZ)
    assert result.via == "fbs"
    assert result.paths == tuple(f"{m}.{a}" for m in ("front_left", "front_right", "rear") for a in "uvw")
    # Tolerance 1e-12 (the issue's) relative to the largest term at each frequency: the paths and the
    # total come from the same coupled solution, nine terms summed.
    scale = np.maximum(np.abs(result.total), np.abs(result.contributions).max(axis=2))
    assert np.max(np.abs(result.path_sum() - result.total) / scale) < 1e-12


def test_a_what_if_equals_a_full_recomputation(fe: rs.FeVehicle) -> None:
    receiver, _ = rs.measured_receiver(fe, F_HZ)
    system = rs.measured_system(receiver)
    doubled = paths(system, F_HZ, scale={"front_left.w": 2.0})
    mounts = list(system.mounts)
    u, v, _ = mounts[0].elements
    mounts[0] = dataclasses.replace(mounts[0], elements=(u, v, KelvinVoigt(8.0e5, 520.0)))
    again = paths(dataclasses.replace(system, mounts=tuple(mounts)), F_HZ)
    # Tolerance 1e-12: the same solve of the same matrices (scaled element equal to the one written).
    assert np.max(np.abs(doubled.contributions - again.contributions)) <= 1e-12 * np.max(
        np.abs(again.contributions)
    )
    assert doubled.scale == (("front_left.w", 2.0),)
    # And against the direct assembly with that element doubled.
    _, x_ref, _ = rs.direct_coupled(fe, F_HZ, element_scale={(0, 2): 2.0})
    assert _rel(doubled.total, rs.target_values(x_ref)) < 1e-9
    base = paths(system, F_HZ)
    assert _rel(base.total, doubled.total) > 1e-3  # the what-if changes something


def test_missing_pairs_and_non_reciprocal_data_are_refused(fe: rs.FeVehicle) -> None:
    receiver, clean = rs.measured_receiver(fe, F_HZ)
    keep = [k for k, p in enumerate(receiver.pairs) if p not in ("fl.x/rear.z", "seat.z/fr.y")]
    short = MeasuredReceiver(
        "vehicle",
        rs.NODES,
        rs.POSITIONS,
        F_HZ,
        tuple(receiver.responses[k] for k in keep),
        tuple(receiver.references[k] for k in keep),
        clean[:, keep],
    )
    with pytest.raises(InputError, match=r"lacks 2 FRF pair\(s\).*fl\.x/rear\.z, seat\.z/fr\.y"):
        paths(rs.measured_system(short), F_HZ)
    # Add fl.y/fl.x measured 10 % off its reciprocal fl.x/fl.y.
    k = receiver.pairs.index("fl.x/fl.y")
    skewed = MeasuredReceiver(
        "vehicle",
        rs.NODES,
        rs.POSITIONS,
        F_HZ,
        (*receiver.responses, "fl.y"),
        (*receiver.references, "fl.x"),
        np.column_stack([clean, 1.1 * clean[:, k]]),
    )
    with pytest.raises(InputError, match=r"not reciprocal within 5 %.*fl\.x/fl\.y 9\.1 %"):
        paths(rs.measured_system(skewed), F_HZ)


def test_frequencies_outside_the_measurement_and_0_hz_are_refused(fe: rs.FeVehicle) -> None:
    receiver, _ = rs.measured_receiver(fe, F_HZ)
    system = rs.measured_system(receiver)
    with pytest.raises(InputError, match=r"measured from 1 to 150 Hz"):
        paths(system, [0.5, 2.0])
    with pytest.raises(InputError, match=r"above 0 Hz: without its receivers the mounting system floats"):
        paths(system, [0.0, 2.0])


def test_a_node_without_stiffness_in_a_direction_is_refused(fe: rs.FeVehicle) -> None:
    receiver, _ = rs.measured_receiver(fe, F_HZ)
    system = rs.measured_system(receiver)
    mounts = list(system.mounts)
    u, _, w = mounts[2].elements
    mounts[2] = dataclasses.replace(mounts[2], elements=(u, KelvinVoigt(0.0, 0.0), w))
    with pytest.raises(
        InputError, match=r"vehicle\.rear \(rear\) leave a direction.*rear\.v have zero stiffness"
    ):
        paths(dataclasses.replace(system, mounts=tuple(mounts)), F_HZ)


def test_bad_what_ifs_and_targets_are_refused(fe: rs.FeVehicle) -> None:
    receiver, _ = rs.measured_receiver(fe, F_HZ)
    system = rs.measured_system(receiver)
    with pytest.raises(InputError, match=r"no element 'front_left\.q'"):
        paths(system, F_HZ, scale={"front_left.q": 2.0})
    with pytest.raises(InputError, match=r"from 0\.001 to 1000"):
        paths(system, F_HZ, scale={"front_left.u": 0.0})
    with pytest.raises(InputError, match=r"no target 'roof'"):
        paths(system, F_HZ, targets=["roof"])
    with pytest.raises(Exception, match="FBS only"):
        paths(system, F_HZ, via="modal")
