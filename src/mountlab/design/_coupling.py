"""Coupling of the body motions: modal and response coupling indices, the TRA decoupling check and the
coupling report (Secs. 8-9). The torque roll axis and the elastic centre are in :mod:`._axes` (re-exported).

Coordinates q = [x, y, z, θx, θy, θz] at the CG (paper notes item 1); x is the crankshaft (roll) axis.
For a system that keeps only some dofs (``System.dofs``) every quantity is computed in the kept subspace
and reported with zeros in the dropped dofs. For several bodies each function takes ``body=`` (default the
first) and works on that body with the other bodies held fixed (:func:`~mountlab.analysis._blocked.
blocked_system`); :mod:`._body_coupling` adds the system's own modes seen from each body.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._axes import (
    EXACT_CENTRE_TOLERANCE,
    ElasticCentre,
    TorqueRollAxis,
    _system_torque,
    elastic_centre,
    torque_roll_axis,
)
from mountlab.analysis._blocked import body_system
from mountlab.analysis._common import (
    dof_dict,
    mass_weighted_cosine,
    refuse_base,
    warn_if_active,
)
from mountlab.analysis._complex import BODY_KINDS, ComplexModes
from mountlab.analysis._finite import checked
from mountlab.analysis._frf import FrequencyResponse, FrfMethod, frf
from mountlab.analysis._modes import ModesMethod, modes
from mountlab.analysis._real import RealModes
from mountlab.assembly import mass_matrix
from mountlab.errors import InputError
from mountlab.model.system import DOF_NAMES, Excitation, System

__all__ = [
    "DECOUPLING_TOLERANCE",
    "EXACT_CENTRE_TOLERANCE",
    "ROLL_DOF",
    "CouplingReport",
    "DecouplingCheck",
    "ElasticCentre",
    "ModalCoupling",
    "ResponseCoupling",
    "TorqueRollAxis",
    "coupling",
    "decoupling_check",
    "elastic_centre",
    "modal_coupling",
    "response_coupling",
    "roll_purity",
    "torque_roll_axis",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# The roll dof: rotation about the crankshaft axis x (paper notes item 1).
ROLL_DOF = "rx"
# A mode lies along the TRA when its kinetic energy off the TRA, 1 − cos² of its mass-weighted angle to
# the TRA, is at most this; 1e-4 is the "KE fraction > 99.99 % in the TRA" of a decoupled design.
DECOUPLING_TOLERANCE = 1e-4
# Response-index fields that are infinite where the TRA part of the response vanishes (null in JSON).
_INFINITE_BY_DESIGN = ("index", "peak_index")
# A dimensionless coupling ‖K_P,tr‖ / sqrt(‖K_tt‖ ‖K_P,rr‖) at most this makes the elastic centre exact


@dataclass(frozen=True, eq=False)
class ModalCoupling:
    """Kinetic-energy and TRA coupling indices of every mode.

    Attributes
    ----------
    method : str
        ``"real"`` or the complex-modes method.
    natural_frequencies_hz : ndarray, shape (n,) [Hz]
    damping_ratios : ndarray, shape (n,)
    kinds : tuple of str
        ``"body"``, ``"body+mount"``, ``"mount"`` or ``"overdamped"`` (all ``"body"`` for real modes).
    ke_fractions : ndarray, shape (n, 6)
        Kinetic-energy fraction of each dof in each mode, from the right vectors (rows sum to 1).
    ke_fractions_adjoint : ndarray, shape (n, 6)
        The same from the adjoint vectors (equal to ``ke_fractions`` for real modes).
    tra : TorqueRollAxis
    tra_alignment : ndarray, shape (n,)
        |uᴴ M d| / sqrt(uᴴ M u · dᵀ M d) for the right body vector u and the TRA vector d. For complex u
        this is the complex Cauchy-Schwarz cosine: it is 1 exactly when u = ρ d for a complex ρ, which is
        Sec. 9's condition U_s = ρ P_e,TRA (Eq. 46). |u| alone would call a mode aligned whose components
        are out of phase, and Re u or Im u alone depend on the arbitrary phase of u.
    tra_alignment_adjoint : ndarray, shape (n,)
        The same for the adjoint body vector v.
    roll_mode : int
        The body mode with the largest KE fraction in roll (``ROLL_DOF``).
    roll_purity : float
        ``ke_fractions[roll_mode, rx]``.
    roll_purity_adjoint : float
        ``ke_fractions_adjoint[roll_mode, rx]``.
    """

    method: str
    natural_frequencies_hz: FloatArray
    damping_ratios: FloatArray
    kinds: tuple[str, ...]
    ke_fractions: FloatArray
    ke_fractions_adjoint: FloatArray
    tra: TorqueRollAxis
    tra_alignment: FloatArray
    tra_alignment_adjoint: FloatArray
    roll_mode: int
    roll_purity: float
    roll_purity_adjoint: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "modes": [
                {
                    "frequency_hz": float(self.natural_frequencies_hz[r]),
                    "damping_ratio": float(self.damping_ratios[r]),
                    "kind": self.kinds[r],
                    "ke_fraction": dof_dict(self.ke_fractions[r]),
                    "ke_fraction_adjoint": dof_dict(self.ke_fractions_adjoint[r]),
                    "tra_alignment": float(self.tra_alignment[r]),
                    "tra_alignment_adjoint": float(self.tra_alignment_adjoint[r]),
                }
                for r in range(self.natural_frequencies_hz.size)
            ],
            "roll_mode": self.roll_mode,
            "roll_purity": self.roll_purity,
            "roll_purity_adjoint": self.roll_purity_adjoint,
            "tra": self.tra.to_dict(),
        }


def _roll_mode(fractions: FloatArray, kinds: tuple[str, ...]) -> int:
    roll = DOF_NAMES.index(ROLL_DOF)
    body = [r for r, kind in enumerate(kinds) if kind in BODY_KINDS] or list(range(len(kinds)))
    return int(body[int(np.argmax(fractions[body, roll]))])


def roll_purity(result: RealModes | ComplexModes) -> float:
    """KE fraction in roll of the roll-dominant body mode (the largest roll fraction of any body mode).

    Parameters
    ----------
    result : RealModes or ComplexModes
        From :func:`mountlab.modes`; for complex modes the right-vector fractions are used.
    """
    kinds = ("body",) * result.natural_frequencies_hz.size if isinstance(result, RealModes) else result.kinds
    r = _roll_mode(result.ke_fractions, kinds)
    return float(result.ke_fractions[r, DOF_NAMES.index(ROLL_DOF)])


@checked("modal coupling")
def modal_coupling(
    system: System,
    method: ModesMethod | str = "auto",
    *,
    reference_frequency_hz: float = 0.0,
    torque: ArrayLike | None = None,
    body: str | None = None,
) -> ModalCoupling:
    """Coupling indices of the modes of ``method`` (see :func:`mountlab.modes`).

    Parameters
    ----------
    system : System
    method : str
        ``"real"``, ``"mechanical"``, ``"tf"``, ``"tf-paper"``, an alias, or ``"auto"``.
    reference_frequency_hz : float [Hz]
        Only for ``"real"``.
    torque : array_like, shape (3,) [N m], optional
        Torque defining the TRA; defaults to the system's.
    body : str, optional
        For several bodies: that body (default the first) with the other bodies held fixed.

    Raises
    ------
    InputError
        No torque, an unknown body or a torque rod.
    """
    system = body_system(system, body)
    tra = torque_roll_axis(system, torque)
    result = modes(system, method, reference_frequency_hz=reference_frequency_hz)
    m = mass_matrix(system)
    d = tra.vector
    roll = DOF_NAMES.index(ROLL_DOF)
    if isinstance(result, RealModes):
        n = result.natural_frequencies_hz.size
        kinds: tuple[str, ...] = ("body",) * n
        right = result.mode_shapes.astype(complex)
        left = right
        adjoint_fractions = result.ke_fractions
    else:
        kinds = result.kinds
        right = result.mode_shapes
        left = result.adjoint_shapes
        adjoint_fractions = result.ke_fractions_adjoint
    n = right.shape[1]
    align = np.array([mass_weighted_cosine(m, right[:, r], d) for r in range(n)])
    align_adj = np.array([mass_weighted_cosine(m, left[:, r], d) for r in range(n)])
    r_roll = _roll_mode(result.ke_fractions, kinds)
    return ModalCoupling(
        method=result.method,
        natural_frequencies_hz=np.asarray(result.natural_frequencies_hz, dtype=float),
        damping_ratios=np.asarray(result.damping_ratios, dtype=float),
        kinds=kinds,
        ke_fractions=np.asarray(result.ke_fractions, dtype=float),
        ke_fractions_adjoint=np.asarray(adjoint_fractions, dtype=float),
        tra=tra,
        tra_alignment=align,
        tra_alignment_adjoint=align_adj,
        roll_mode=r_roll,
        roll_purity=float(result.ke_fractions[r_roll, roll]),
        roll_purity_adjoint=float(adjoint_fractions[r_roll, roll]),
    )


# --------------------------------------------------------------------------------------------------
# Decoupling check (Sec. 9)
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DecouplingCheck:
    """Whether a mode of the (frequency-dependent) system lies along the TRA (Sec. 9, Eqs. 45-47).

    When a mode u_s is parallel to the TRA, Eqs. 44 and 47c leave only b_s ≠ 0: the torque then moves
    the body about the TRA alone at every frequency, frequency-dependent mounts notwithstanding.

    Attributes
    ----------
    method : str
    decoupled : bool
        Both ``off_axis_energy`` and ``off_axis_energy_adjoint`` are at most ``tolerance``.
    tolerance : float
        ``DECOUPLING_TOLERANCE`` unless given.
    mode : int
        Index (into the modes of ``method``) of the body mode best aligned with the TRA (right vector).
    frequency_hz : float [Hz]
    damping_ratio : float
    alignment, alignment_adjoint : float
        Complex mass-weighted cosine of the right and adjoint body vectors with the TRA
        (see :class:`ModalCoupling`).
    off_axis_energy, off_axis_energy_adjoint : float
        1 − cos²: the mode's kinetic-energy fraction off the TRA.
    roll_purity, roll_purity_adjoint : float
        KE fraction of that mode in roll, from the right and adjoint vectors.
    aligned_modes : tuple of int
        Every body mode within the tolerance (right and adjoint).
    tra : TorqueRollAxis
    """

    method: str
    decoupled: bool
    tolerance: float
    mode: int
    frequency_hz: float
    damping_ratio: float
    alignment: float
    alignment_adjoint: float
    off_axis_energy: float
    off_axis_energy_adjoint: float
    roll_purity: float
    roll_purity_adjoint: float
    aligned_modes: tuple[int, ...]
    tra: TorqueRollAxis

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "decoupled": self.decoupled,
            "tolerance": self.tolerance,
            "mode": self.mode,
            "frequency_hz": self.frequency_hz,
            "damping_ratio": self.damping_ratio,
            "alignment": self.alignment,
            "alignment_adjoint": self.alignment_adjoint,
            "off_axis_energy": self.off_axis_energy,
            "off_axis_energy_adjoint": self.off_axis_energy_adjoint,
            "roll_purity": self.roll_purity,
            "roll_purity_adjoint": self.roll_purity_adjoint,
            "aligned_modes": list(self.aligned_modes),
            "tra": self.tra.to_dict(),
        }


def _decoupling_from(mc: ModalCoupling, tolerance: float) -> DecouplingCheck:
    body = [r for r, kind in enumerate(mc.kinds) if kind in BODY_KINDS] or list(range(len(mc.kinds)))
    off = 1.0 - np.clip(mc.tra_alignment, 0.0, 1.0) ** 2
    off_adj = 1.0 - np.clip(mc.tra_alignment_adjoint, 0.0, 1.0) ** 2
    best = int(body[int(np.argmin(off[body]))])
    aligned = tuple(r for r in body if off[r] <= tolerance and off_adj[r] <= tolerance)
    roll = DOF_NAMES.index(ROLL_DOF)
    return DecouplingCheck(
        method=mc.method,
        decoupled=bool(off[best] <= tolerance and off_adj[best] <= tolerance),
        tolerance=float(tolerance),
        mode=best,
        frequency_hz=float(mc.natural_frequencies_hz[best]),
        damping_ratio=float(mc.damping_ratios[best]),
        alignment=float(mc.tra_alignment[best]),
        alignment_adjoint=float(mc.tra_alignment_adjoint[best]),
        off_axis_energy=float(off[best]),
        off_axis_energy_adjoint=float(off_adj[best]),
        roll_purity=float(mc.ke_fractions[best, roll]),
        roll_purity_adjoint=float(mc.ke_fractions_adjoint[best, roll]),
        aligned_modes=aligned,
        tra=mc.tra,
    )


@checked("decoupling check")
def decoupling_check(
    system: System,
    method: ModesMethod | str = "auto",
    *,
    tolerance: float = DECOUPLING_TOLERANCE,
    torque: ArrayLike | None = None,
    body: str | None = None,
) -> DecouplingCheck:
    """Check whether a mode of ``system`` lies along its TRA (paper Sec. 9), right and adjoint vectors.

    Parameters
    ----------
    system : System
    method : str
        Modes method (``"auto"``: the richest complex method every element supports).
    tolerance : float
        Largest off-TRA kinetic-energy fraction 1 − cos² accepted as "along the TRA".
    torque : array_like, shape (3,) [N m], optional
        Defaults to the system's excitation torque.
    body : str, optional
        For several bodies: that body (default the first) with the other bodies held fixed.

    Raises
    ------
    InputError
        No torque, a tolerance outside [0, 1), an unknown body or a torque rod.
    """
    if not 0.0 <= tolerance < 1.0:
        raise InputError(f"the decoupling tolerance is {tolerance:g}; give an energy fraction in [0, 1)")
    return _decoupling_from(modal_coupling(system, method, torque=torque, body=body), tolerance)


# --------------------------------------------------------------------------------------------------
# Response-based index
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ResponseCoupling:
    """Off-TRA over TRA response under the torque, frequency by frequency.

    Attributes
    ----------
    method : str
        Frequency-response method.
    f_hz : ndarray, shape (n,) [Hz]
    index : ndarray, shape (n,)
        sqrt(q_⊥ᴴ M q_⊥ / q_∥ᴴ M q_∥) with q_∥ = d (dᵀMq)/(dᵀMd) the part of q(ω) along the TRA vector d
        and q_⊥ = q − q_∥ (inf where the TRA part vanishes). For a diagonal M and a torque about x (d = e_θx)
        this is sqrt(Σ_{i≠θx} M_ii |q_i|²) / sqrt(M_θxθx |q_θx|²), the off-roll over roll response.
    peak_index : float
        Largest index on the grid.
    peak_f_hz : float [Hz]
        Where it occurs.
    tra : TorqueRollAxis
    response : FrequencyResponse
        The response the index was computed from.
    """

    method: str
    f_hz: FloatArray
    index: FloatArray
    peak_index: float
    peak_f_hz: float
    tra: TorqueRollAxis
    response: FrequencyResponse

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "frequency_hz": self.f_hz.tolist(),
            "index": [float(v) if np.isfinite(v) else None for v in self.index],
            "peak_index": self.peak_index if np.isfinite(self.peak_index) else None,
            "peak_f_hz": self.peak_f_hz,
            "tra": self.tra.to_dict(),
        }


def off_axis_ratio(mass: FloatArray, q: ComplexArray, d: FloatArray) -> FloatArray:
    """sqrt(q_⊥ᴴ M q_⊥ / q_∥ᴴ M q_∥) for each row of q (n, 6) about the direction d (6,)."""
    q = np.atleast_2d(np.asarray(q, dtype=complex))
    along = (q @ (mass @ d)) / float(d @ mass @ d)  # (n,) complex: dᵀ M q / dᵀ M d
    par = along[:, None] * d[None, :]
    perp = q - par
    e_par = np.einsum("fi,ij,fj->f", par.conj(), mass, par).real
    e_perp = np.clip(np.einsum("fi,ij,fj->f", perp.conj(), mass, perp).real, 0.0, None)
    out = np.full(q.shape[0], np.inf)
    ok = e_par > 0
    out[ok] = np.sqrt(e_perp[ok] / e_par[ok])
    out[~ok & (e_perp == 0)] = 0.0
    return out


@checked("response coupling", skip=_INFINITE_BY_DESIGN)
def response_coupling(
    system: System,
    f_hz: ArrayLike,
    method: FrfMethod = "direct",
    *,
    torque: ArrayLike | None = None,
    body: str | None = None,
) -> ResponseCoupling:
    """Response-based coupling index under a torque alone (any force in the file is left out).

    Parameters
    ----------
    system : System
    f_hz : array_like, shape (n,) [Hz]
        Strictly increasing, non-negative.
    method : {"direct", "mechanical", "tf", "tf-paper"} or an alias
        Frequency-response method (see :func:`mountlab.frf`).
    torque : array_like, shape (3,) [N m], optional
        Defaults to the system's excitation torque.
    body : str, optional
        For several bodies: that body (default the first) with the other bodies held fixed.

    Raises
    ------
    InputError
        No torque, a bad frequency grid, an unknown body or a torque rod.
    """
    system = body_system(system, body)
    t = _system_torque(system, torque)
    tra = torque_roll_axis(system, t)
    response = frf(replace(system, excitation=Excitation(torque=t)), f_hz, method)
    index = off_axis_ratio(mass_matrix(system), response.response, tra.vector)
    finite = np.where(np.isfinite(index), index, np.inf)
    peak = int(np.argmax(finite))
    return ResponseCoupling(
        method=response.method,
        f_hz=response.f_hz,
        index=index,
        peak_index=float(index[peak]),
        peak_f_hz=float(response.f_hz[peak]),
        tra=tra,
        response=response,
    )


# --------------------------------------------------------------------------------------------------
# Everything at once (for ``mountlab coupling FILE``)
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class CouplingReport:
    """TRA, elastic centre, modal indices (real and ``method``), decoupling check and, if asked, the response.

    Attributes
    ----------
    tra : TorqueRollAxis
    elastic_centre : ElasticCentre
    real : ModalCoupling
        Indices of the real modes (static stiffness).
    modal : ModalCoupling
        Indices of the modes of ``method`` (the real ones again when ``method`` is ``"real"``).
    decoupling : DecouplingCheck
        For the modes of ``method``.
    response : ResponseCoupling or None
        None when no frequency grid was given.
    """

    tra: TorqueRollAxis
    elastic_centre: ElasticCentre
    real: ModalCoupling
    modal: ModalCoupling
    decoupling: DecouplingCheck
    response: ResponseCoupling | None

    def to_dict(self) -> dict[str, Any]:
        return {
            "tra": self.tra.to_dict(),
            "elastic_centre": self.elastic_centre.to_dict(),
            "real": self.real.to_dict(),
            "modal": self.modal.to_dict(),
            "decoupling": self.decoupling.to_dict(),
            "response": None if self.response is None else self.response.to_dict(),
        }


@checked("coupling report", skip=_INFINITE_BY_DESIGN)
def coupling(
    system: System,
    method: ModesMethod | str = "auto",
    *,
    f_hz: ArrayLike | None = None,
    frf_method: FrfMethod = "direct",
    tolerance: float = DECOUPLING_TOLERANCE,
    body: str | None = None,
) -> CouplingReport:
    """All coupling measures of a system under its excitation torque.

    Parameters
    ----------
    system : System
    method : str
        Modes method for the complex indices and the decoupling check.
    f_hz : array_like, shape (n,) [Hz], optional
        Frequency grid for the response-based index; none computed when omitted.
    frf_method : str
        Frequency-response method for that index.
    tolerance : float
        See :func:`decoupling_check`.
    body : str, optional
        For several bodies: that body (default the first) on its own mounts with the other bodies held
        fixed; :func:`~mountlab.design._body_coupling.body_coupling` gives every body and the system's
        modes seen from each.

    Raises
    ------
    InputError
        No torque, an unknown body or a torque rod.
    UnrestrainedError
        The mounts leave a kept translation free.
    """
    refuse_base(system, "the coupling indices")
    system = body_system(system, body)
    warn_if_active(system)
    if not 0.0 <= tolerance < 1.0:
        raise InputError(f"the decoupling tolerance is {tolerance:g}; give an energy fraction in [0, 1)")
    tra = torque_roll_axis(system)
    real = modal_coupling(system, "real")
    modal = real if method == "real" else modal_coupling(system, method)
    return CouplingReport(
        tra=tra,
        elastic_centre=elastic_centre(system),
        real=real,
        modal=modal,
        decoupling=_decoupling_from(modal, tolerance),
        response=None if f_hz is None else response_coupling(system, f_hz, frf_method),
    )
