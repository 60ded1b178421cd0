"""Complex modes of the extended systems (Methods II and III): right and adjoint eigenproblems.

λ A U + B U = 0 and λ Aᵀ V + Bᵀ V = 0 (Eq. 31), biorthonormalised so that Vᵀ A U = I and
Vᵀ B U = −Λ (paper notes item 8), also within clusters of repeated or nearly repeated eigenvalues,
where LAPACK's vectors are not biorthogonal.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._common import (
    bodies_dict,
    dof_dict,
    dominant_labels,
    receiver_labels,
    receiver_shares,
    split_fractions,
    warn_if_active,
)
from mountlab.analysis._finite import MAGNITUDE_HINT, checked
from mountlab.analysis._modal_frf import modal_response as modal_response  # moved: modal FRF kernel
from mountlab.assembly import ExtendedSystem, extended_system, mass_matrix
from mountlab.errors import NumericalError
from mountlab.model.system import System

__all__ = [
    "BODY_KINDS",
    "CLUSTER_TOLERANCE",
    "DEFECTIVE_CONDITION",
    "MOUNT_MODE_PARTICIPATION",
    "REAL_EIGENVALUE_TOLERANCE",
    "SHARED_MODE_PARTICIPATION",
    "UNSTABLE_DAMPING_TOLERANCE",
    "ComplexModes",
    "Eigensolution",
    "complex_modes",
    "eigensolution",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Eigenvalues closer than this (relative to max |λ|) form a cluster and are re-biorthogonalised together.
CLUSTER_TOLERANCE = 1e-6
# A cluster whose Vᵀ A U block has a condition number above this is treated as defective.
DEFECTIVE_CONDITION = 1e10
# |Im λ| below this fraction of |λ| makes an eigenvalue real (an overdamped mode).
REAL_EIGENVALUE_TOLERANCE = 1e-9
# Mode labels from the body participation p = 2|λ² vᵀMu| (1 for an undamped pure body mode; for
# undamped modes it is the body's share of the modal kinetic energy). Two modes that share the body
# participation between them (a hydraulic mount's inertia track tuned near a body mode) have p₁ + p₂ ≈ 1,
# so the band of "body+mount" is symmetric about 1/2: both members of a split pair get the same label.
# p below MOUNT_MODE_PARTICIPATION: "mount" (the mount's internal dynamics dominate);
MOUNT_MODE_PARTICIPATION = 0.25
# p in [MOUNT_MODE_PARTICIPATION, SHARED_MODE_PARTICIPATION): "body+mount"; above: "body".
SHARED_MODE_PARTICIPATION = 0.75
# Kinds that count as body modes (mode identification, purity, design).
BODY_KINDS: tuple[str, ...] = ("body", "body+mount")
# A mode with damping ratio below −UNSTABLE_DAMPING_TOLERANCE (Re λ > 0: it grows) is unstable; the
# tolerance keeps the round-off of an undamped mode's Re λ (about 1e-16 |λ|) from being called unstable.
UNSTABLE_DAMPING_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class Eigensolution:
    """All 2n eigenpairs of the pencil, biorthonormal: Vᵀ A U = I, Vᵀ B U = −Λ.

    Attributes
    ----------
    extended : ExtendedSystem
    eigenvalues : ndarray, shape (n_s,) complex [rad/s]
    right, left : ndarray, shape (n_s, n_s) complex
        Columns U_r and V_r (scaled state coordinates).
    residual_right, residual_left : float
        max_r ‖(λ_r A + B) U_r‖ / ((|λ_r| ‖A‖ + ‖B‖) ‖U_r‖), likewise for V with Aᵀ, Bᵀ.
    biorthonormality : float
        max |Vᵀ A U − I|_rs / (‖A‖ ‖V_r‖ ‖U_s‖) (LAPACK-style scaling).
    biorthonormality_b : float
        max |Vᵀ B U + Λ|_rs / (‖B‖ ‖V_r‖ ‖U_s‖).
    """

    extended: ExtendedSystem
    eigenvalues: ComplexArray
    right: ComplexArray
    left: ComplexArray
    residual_right: float
    residual_left: float
    biorthonormality: float
    biorthonormality_b: float


def _clusters(values: ComplexArray, tol: float) -> list[NDArray[np.int_]]:
    scale = max(float(np.max(np.abs(values))), 1e-300)
    remaining = list(np.argsort(values.imag * 0 + np.abs(values)))
    groups: list[NDArray[np.int_]] = []
    assigned = np.zeros(values.size, dtype=bool)
    for i in remaining:
        if assigned[i]:
            continue
        close = np.flatnonzero((np.abs(values - values[i]) <= tol * scale) & ~assigned)
        # Grow transitively so that chains of close eigenvalues land in one cluster.
        while True:
            grown = np.flatnonzero(
                (np.min(np.abs(values[:, None] - values[None, close]), axis=1) <= tol * scale) & ~assigned
            )
            if grown.size == close.size:
                break
            close = grown
        assigned[close] = True
        groups.append(close)
    return groups


def eigensolution(ext: ExtendedSystem, cluster_tolerance: float = CLUSTER_TOLERANCE) -> Eigensolution:
    """Solve the right and adjoint problems of ``ext`` and biorthonormalise.

    Raises
    ------
    NumericalError
        Singular pencil (infinite or undefined eigenvalues) or defective eigenvalue cluster.
    """
    a, b = ext.A, ext.B
    if np.linalg.cond(a) > 1.0 / np.finfo(float).eps:
        raise NumericalError(
            "the extended system's A matrix is singular (massless internal coordinate or singular "
            f"stiffness): the pencil has infinite eigenvalues and modal analysis is not possible; {MAGNITUDE_HINT}"
        )
    # A is non-singular (checked above), so λ A U + B U = 0 is the standard problem C U = U Λ with
    # C = −A⁻¹B (numpy's LAPACK geev: no scipy import on the modes path). The rows of W = U⁻¹ are the left
    # eigenvectors of C (W C = Λ W), and Vᵀ (λA + B) = Vᵀ A (λI − C) = 0 for Vᵀ = W A⁻¹, so V = A⁻ᵀ Wᵀ
    # is the adjoint solution with Vᵀ A U = W U = I, also within clusters of repeated eigenvalues.
    values, vr = np.linalg.eig(-np.linalg.solve(a, b))
    if not np.all(np.isfinite(values)):
        raise NumericalError(
            f"the pencil (A, B) is singular: some eigenvalues are infinite or undefined; {MAGNITUDE_HINT}"
        )
    u = vr / np.linalg.norm(vr, axis=0)
    # Clusters only where two eigenvalues are close (the loop of _clusters is most of the fixed cost).
    top = max(float(np.max(np.abs(values))), 1e-300)
    close = np.abs(values[:, None] - values[None, :]) <= cluster_tolerance * top
    groups = _clusters(values, cluster_tolerance) if np.count_nonzero(close) > values.size else []
    for group in groups:
        # A defective cluster has (nearly) parallel right eigenvectors: no basis of its invariant subspace.
        if group.size > 1 and np.linalg.cond(u[:, group]) > DEFECTIVE_CONDITION:
            raise NumericalError(
                f"eigenvalue {values[group[0]]:.6g} rad/s is defective (or nearly so): its eigenvectors "
                "are nearly parallel, so no modal expansion exists"
            )
    v = np.linalg.solve(a.T, np.linalg.inv(u).T)
    norm_a = np.linalg.norm(a, 2)
    norm_b = np.linalg.norm(b, 2)
    nu = np.linalg.norm(u, axis=0)
    nv = np.linalg.norm(v, axis=0)
    res_r = np.linalg.norm(a @ u * values + b @ u, axis=0) / ((np.abs(values) * norm_a + norm_b) * nu)
    res_l = np.linalg.norm(a.T @ v * values + b.T @ v, axis=0) / ((np.abs(values) * norm_a + norm_b) * nv)
    scale = np.outer(nv, nu)
    bio = np.abs(v.T @ a @ u - np.eye(values.size)) / (norm_a * scale)
    bio_b = np.abs(v.T @ b @ u + np.diag(values)) / (norm_b * scale)
    return Eigensolution(
        extended=ext,
        eigenvalues=values.astype(complex),
        right=u.astype(complex),
        left=v.astype(complex),
        residual_right=float(np.max(res_r)),
        residual_left=float(np.max(res_l)),
        biorthonormality=float(np.max(bio)),
        biorthonormality_b=float(np.max(bio_b)),
    )


@dataclass(frozen=True, eq=False)
class ComplexModes:
    """Complex modes of a system with frequency-dependent mounts, one per conjugate pair or real eigenvalue.

    Attributes
    ----------
    method : str
        ``"mechanical"`` (Method III), ``"tf"`` or ``"tf-paper"`` (Method II).
    eigenvalues : ndarray, shape (n,) complex [rad/s]
        λ_r with Im λ_r > 0 (or real), sorted by |λ|.
    natural_frequencies_hz : ndarray, shape (n,) [Hz]
        |λ_r| / 2π (paper notes item 6).
    damping_ratios : ndarray, shape (n,)
        −Re λ_r / |λ_r|.
    mode_shapes : ndarray, shape (n_q, n) complex
        Body part u of the right eigenvector U = [λu; u] (every body's coordinates), scaled so its largest
        component is 1.
    internal_shapes : ndarray, shape (n_internal, n) complex
        Internal coordinates on the same scale, physical units ([m] for x_M, [N] for forces).
    internal_labels : tuple of str
    adjoint_shapes : ndarray, shape (n_q, n) complex
        Body part v of the adjoint eigenvector, largest component 1.
    ke_fractions, ke_fractions_adjoint : ndarray, shape (n, 6)
        ξ_ri = M_ii |u_i|² / Σ_k M_kk |u_k|² over the first body's dofs (paper notes item 7), from u and
        from v; internal coordinates excluded.
    dominant : tuple of str
        Dof with the largest right-vector fraction (``"BODY.DOF"`` for several bodies).
    body_participation : ndarray, shape (n,)
        2 |λ² vᵀ M u| with Vᵀ A U = 1: the sensitivity −2 (dλ/λ)/(dm/m) of the eigenvalue to a scaling of
        the body inertia; 1 for an undamped body mode, near 0 for a mode of the mounts' internal dynamics.
    kinds : tuple of str
        ``"body"``, ``"body+mount"`` (participation in [``MOUNT_MODE_PARTICIPATION``,
        ``SHARED_MODE_PARTICIPATION``): a body mode that shares its participation with a mount's internal
        mode), ``"mount"`` (participation below ``MOUNT_MODE_PARTICIPATION``) or ``"overdamped"``.
    unstable : ndarray of bool, shape (n,)
        ζ < −``UNSTABLE_DAMPING_TOLERANCE``: the mode grows (negative damping, e.g. an active element).
    residual_right, residual_left, biorthonormality, biorthonormality_b : float
        See :class:`Eigensolution`.
    body_names : tuple of str
    ke_fractions_bodies : ndarray, shape (n, n_bodies, 6)
        ξ over every body's dofs as fractions of the mode's total body kinetic energy (sum 1 per mode).
    receiver_names : tuple of str
    receiver_share : ndarray, shape (n, n_receivers)
        Each flexible receiver's share of the mode's kinetic energy (its rigid and modal coordinates:
        the modal kinetic energy η̇ᵀη̇/2 of mass-normalised modes); with ``body_share`` it sums to 1.
    body_share : ndarray, shape (n, n_bodies)
        Each body's share of that energy.
    """

    method: str
    eigenvalues: ComplexArray
    natural_frequencies_hz: FloatArray
    damping_ratios: FloatArray
    mode_shapes: ComplexArray
    internal_shapes: ComplexArray
    internal_labels: tuple[str, ...]
    adjoint_shapes: ComplexArray
    ke_fractions: FloatArray
    ke_fractions_adjoint: FloatArray
    dominant: tuple[str, ...]
    body_participation: FloatArray
    kinds: tuple[str, ...]
    unstable: NDArray[np.bool_]
    residual_right: float
    residual_left: float
    biorthonormality: float
    biorthonormality_b: float
    body_names: tuple[str, ...]
    ke_fractions_bodies: FloatArray
    body_share: FloatArray
    receiver_names: tuple[str, ...] = ()
    receiver_share: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))

    def to_dict(self) -> dict[str, Any]:
        several = len(self.body_names) > 1 or bool(self.receiver_names)
        return {
            "method": self.method,
            "modes": [
                {
                    "frequency_hz": float(self.natural_frequencies_hz[r]),
                    "damping_ratio": float(self.damping_ratios[r]),
                    "eigenvalue": {
                        "re": float(self.eigenvalues[r].real),
                        "im": float(self.eigenvalues[r].imag),
                    },
                    "ke_fraction": dof_dict(self.ke_fractions[r]),
                    "ke_fraction_adjoint": dof_dict(self.ke_fractions_adjoint[r]),
                    "dominant": self.dominant[r],
                    "kind": self.kinds[r],
                    "unstable": bool(self.unstable[r]),
                    "body_participation": float(self.body_participation[r]),
                }
                | (
                    {
                        "ke_fraction_bodies": bodies_dict(self.ke_fractions_bodies[r], self.body_names),
                        "body_share": dict(zip(self.body_names, self.body_share[r].tolist(), strict=True)),
                        "receiver_share": dict(
                            zip(self.receiver_names, self.receiver_share[r].tolist(), strict=True)
                        ),
                    }
                    if several
                    else {}
                )
                for r in range(self.eigenvalues.size)
            ],
            "residuals": {
                "right": self.residual_right,
                "left": self.residual_left,
                "biorthonormality": self.biorthonormality,
                "biorthonormality_b": self.biorthonormality_b,
            },
        }


def _fractions(mass_diag: FloatArray, shapes: ComplexArray) -> FloatArray:
    energy = mass_diag[:, None] * np.abs(shapes) ** 2
    return np.asarray((energy / energy.sum(axis=0, keepdims=True)).T, dtype=float)


def _unit_largest(shapes: ComplexArray, rows: NDArray[np.int_] | None = None) -> ComplexArray:
    ref = shapes if rows is None else shapes[rows]
    idx = np.argmax(np.abs(ref), axis=0)
    pivot = ref[idx, np.arange(ref.shape[1])]
    return np.asarray(shapes / pivot, dtype=complex)


def _participation(sol: Eigensolution, mass: FloatArray) -> FloatArray:
    """2|dλ/λ| per unit relative change of the body inertia: −Vᵀ(λ dA)U with dA = ε M in the body-velocity
    block of A (so it needs M only there: true for Method III and the remainder form). In the paper's
    pencil the velocity parts are λv and λu, which gives 2|λ² vᵀ M u|."""
    out = sol.extended.velocity_output
    u = out @ sol.right
    v = out @ sol.left
    return np.asarray(2.0 * np.abs(np.einsum("ir,ij,jr->r", v, mass, u)), dtype=float)


def mode_kind(real: bool, participation: float) -> str:
    """Label of a mode from its eigenvalue (real: overdamped) and its body participation."""
    if real:
        return "overdamped"
    if participation < MOUNT_MODE_PARTICIPATION:
        return "mount"
    return "body+mount" if participation < SHARED_MODE_PARTICIPATION else "body"


@checked("complex modes")
def complex_modes(system: System, method: str = "mechanical") -> ComplexModes:
    """Complex eigensolution of the extended system of ``method`` (Method III or II)."""
    warn_if_active(system)
    ext = extended_system(system, method)
    sol = eigensolution(ext)
    mass = mass_matrix(system)  # every body's 6x6 block: dropped dofs have zero shape components
    lam = sol.eigenvalues
    real = np.abs(lam.imag) <= REAL_EIGENVALUE_TOLERANCE * np.abs(lam)
    keep = np.flatnonzero(real | (lam.imag > 0))
    keep = keep[np.argsort(np.abs(lam[keep]), kind="stable")]
    if ext.method == "tf-paper":
        # M also enters the r rows through M⁻¹; the eigenvalues and right vectors equal the remainder
        # form's, so take the participation from there (paper notes item 20).
        ref = eigensolution(extended_system(system, "tf"))
        part_all = _participation(ref, mass)
        match = np.array([int(np.argmin(np.abs(ref.eigenvalues - value))) for value in lam])
        participation = part_all[match][keep]
    else:
        participation = _participation(sol, mass)[keep]
    u = sol.right[:, keep]
    v = sol.left[:, keep]
    u_body = ext.body_output @ u
    v_body = ext.body_output @ v
    body = _unit_largest(u_body)
    scale_u = u_body[np.argmax(np.abs(u_body), axis=0), np.arange(keep.size)]
    internal = u[ext.internal_rows] / scale_u
    n2 = ext.n_second_order - ext.n_body
    internal[:n2] *= ext.internal_scale[:n2, None]
    adjoint = _unit_largest(v_body)
    mass_diag = np.diag(mass)
    all_fractions = _fractions(mass_diag, u_body)
    fractions, per_body, share = split_fractions(all_fractions, system.n_bodies)
    fractions_adj = split_fractions(_fractions(mass_diag, v_body), system.n_bodies)[0]
    values = lam[keep]
    kinds = tuple(mode_kind(bool(real[i]), float(p)) for i, p in zip(keep, participation, strict=True))
    damping = -values.real / np.abs(values)
    return ComplexModes(
        method=ext.method,
        eigenvalues=values,
        natural_frequencies_hz=np.abs(values) / (2.0 * np.pi),
        damping_ratios=damping,
        mode_shapes=body,
        internal_shapes=internal,
        internal_labels=ext.internal_labels,
        adjoint_shapes=adjoint,
        ke_fractions=fractions,
        ke_fractions_adjoint=fractions_adj,
        dominant=dominant_labels(all_fractions, system.body_names, receiver_labels(system)),
        body_participation=participation,
        kinds=kinds,
        unstable=np.asarray(damping < -UNSTABLE_DAMPING_TOLERANCE, dtype=bool),
        residual_right=sol.residual_right,
        residual_left=sol.residual_left,
        biorthonormality=sol.biorthonormality,
        biorthonormality_b=sol.biorthonormality_b,
        body_names=system.body_names,
        ke_fractions_bodies=per_body,
        body_share=share,
        receiver_names=system.receiver_names,
        receiver_share=receiver_shares(all_fractions, system),
    )


def direct_state_response(ext: ExtendedSystem, omega: FloatArray, force: FloatArray) -> ComplexArray:
    """(jωA + B)⁻¹ G(ω) by an LU solve per frequency: an independent check of :func:`modal_response`."""
    out = np.zeros((len(omega), ext.n_coordinates), dtype=complex)
    for i, w in enumerate(np.asarray(omega, dtype=float)):
        g = sum(((1j * w) ** p) * (gi @ force) for p, gi in enumerate(ext.forcing))
        out[i] = ext.body_output @ np.linalg.solve(1j * w * ext.A + ext.B, g)
    return out
