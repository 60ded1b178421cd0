"""Coupling of each body of a set (issue 12): the body on its own mounts, and the system's modes seen from it.

For one body, :func:`~mountlab.design._coupling.coupling` reads the kinetic-energy fractions of the modes
and their alignment with the torque roll axis (TRA). For several bodies, each body (not the torque rods,
which are links) gets two views:

- ``blocked``: the one-body coupling report of the body on its own mounts with every other body held fixed
  (:func:`~mountlab.analysis._blocked.blocked_system`, the body's block K_ii of the stiffness). It holds
  its TRA (its own inertia), its elastic centre, the KE fractions and TRA alignment of its six blocked
  modes, and the decoupling check. It depends only on the body and its mounts.
- ``real`` and ``modal``: the modes of the whole system seen from the body. For each mode this gives the
  body's share of the mode's body kinetic energy, the KE fractions within the body (normalised within it,
  as ``ke_fraction`` of ``modes --json`` is for the first body), and the mass-weighted cosine of the body's
  part of the mode with the body's TRA (M_i-weighted, the one-body measure applied to the body's
  block). The body's roll mode is the body mode with the largest roll energy of the body as a fraction of
  the mode's total body kinetic energy (share × within-body fraction). That picks the mode in which this
  body rolls, not one where it barely moves but what motion it has is roll.

Where the other bodies are much heavier and stiffer than the mounts between them and this body, the two
views agree. The complex in-system indices use the right vectors (the per-body fractions of
:class:`~mountlab.analysis._complex.ComplexModes` are from them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._blocked import analysed_bodies, body_system
from mountlab.analysis._common import dof_dict, mass_weighted_cosine, refuse_base, warn_if_active
from mountlab.analysis._complex import BODY_KINDS, ComplexModes
from mountlab.analysis._finite import checked
from mountlab.analysis._frf import FrfMethod
from mountlab.analysis._modes import ModesMethod, modes
from mountlab.analysis._real import RealModes
from mountlab.design._coupling import (
    _INFINITE_BY_DESIGN,
    DECOUPLING_TOLERANCE,
    ROLL_DOF,
    CouplingReport,
    coupling,
)
from mountlab.errors import InputError, SourceLocation
from mountlab.model.system import DOF_NAMES, System

__all__ = ["BLOCKED_DEFINITION", "BodiesCoupling", "BodyCoupling", "ModesInBody", "body_coupling"]

FloatArray = NDArray[np.float64]

#: What ``blocked`` means, for the JSON output and the report.
BLOCKED_DEFINITION = (
    "each body on its own mounts with every other body (torque rods included) held fixed: its block of "
    "the stiffness, positions from its CG"
)


@dataclass(frozen=True, eq=False)
class ModesInBody:
    """The modes of the whole system seen from one body.

    Attributes
    ----------
    body : str
    method : str
        ``"real"`` or the complex-modes method.
    natural_frequencies_hz : ndarray, shape (n,) [Hz]
    damping_ratios : ndarray, shape (n,)
    kinds : tuple of str
        As in :class:`~mountlab.design._coupling.ModalCoupling`.
    body_share : ndarray, shape (n,)
        The body's share of each mode's total body kinetic energy.
    ke_fractions : ndarray, shape (n, 6)
        KE fraction of each of the body's dofs, normalised within the body (rows sum to 1; zeros in a mode
        where the body does not move).
    tra_alignment : ndarray, shape (n,)
        |u_iᴴ M_i d_i| / sqrt(u_iᴴ M_i u_i · d_iᵀ M_i d_i) for the body's part u_i of the mode and its TRA
        vector d_i (0 where the body does not move).
    roll_mode : int
        The body mode with the largest ``body_share × ke_fractions[:, rx]``.
    roll_purity : float
        ``ke_fractions[roll_mode, rx]``: roll within the body.
    roll_share : float
        ``body_share[roll_mode]``: how much of that mode is this body.
    """

    body: str
    method: str
    natural_frequencies_hz: FloatArray
    damping_ratios: FloatArray
    kinds: tuple[str, ...]
    body_share: FloatArray
    ke_fractions: FloatArray
    tra_alignment: FloatArray
    roll_mode: int
    roll_purity: float
    roll_share: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "modes": [
                {
                    "frequency_hz": float(self.natural_frequencies_hz[r]),
                    "damping_ratio": float(self.damping_ratios[r]),
                    "kind": self.kinds[r],
                    "body_share": float(self.body_share[r]),
                    "ke_fraction": dof_dict(self.ke_fractions[r]),
                    "tra_alignment": float(self.tra_alignment[r]),
                }
                for r in range(self.natural_frequencies_hz.size)
            ],
            "roll_mode": self.roll_mode,
            "roll_purity": self.roll_purity,
            "roll_share": self.roll_share,
        }


@dataclass(frozen=True, eq=False)
class BodyCoupling:
    """Coupling of one body of a set.

    Attributes
    ----------
    body : str
    blocked : CouplingReport
        The body on its own mounts, the other bodies held fixed (TRA, elastic centre, its modes' indices,
        the decoupling check and, when a grid was given, the response index).
    real : ModesInBody
        The system's real modes (static stiffness) seen from the body.
    modal : ModesInBody
        The system's modes of ``method`` seen from the body (``real`` again for ``"real"``).
    """

    body: str
    blocked: CouplingReport
    real: ModesInBody
    modal: ModesInBody

    def to_dict(self) -> dict[str, Any]:
        """The one-body coupling keys of the blocked body, plus ``in_system`` (``real``, ``modal``)."""
        return self.blocked.to_dict() | {
            "in_system": {"real": self.real.to_dict(), "modal": self.modal.to_dict()}
        }


@dataclass(frozen=True, eq=False)
class BodiesCoupling:
    """Coupling of every body of a set (torque rods left out: they are links).

    Attributes
    ----------
    bodies : tuple of BodyCoupling
        In the system's body order.
    """

    bodies: tuple[BodyCoupling, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(b.body for b in self.bodies)

    def __getitem__(self, name: str) -> BodyCoupling:
        for entry in self.bodies:
            if entry.body == name:
                return entry
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        return {"blocked": BLOCKED_DEFINITION, "bodies": {b.body: b.to_dict() for b in self.bodies}}


def _in_body(result: RealModes | ComplexModes, system: System, index: int, tra: FloatArray) -> ModesInBody:
    n = result.natural_frequencies_hz.size
    kinds = ("body",) * n if isinstance(result, RealModes) else result.kinds
    share = np.asarray(result.body_share[:, index], dtype=float)
    total = result.ke_fractions_bodies[:, index, :]
    within = np.divide(total, share[:, None], out=np.zeros_like(total), where=share[:, None] > 0)
    block = slice(6 * index, 6 * index + 6)
    m = system.bodies[index].mass_matrix
    shapes = np.asarray(result.mode_shapes[block], dtype=complex)
    align = np.array([mass_weighted_cosine(m, shapes[:, r], tra) for r in range(n)])
    roll = DOF_NAMES.index(ROLL_DOF)
    candidates = [r for r, kind in enumerate(kinds) if kind in BODY_KINDS] or list(range(n))
    r_roll = int(candidates[int(np.argmax(total[candidates, roll]))])
    return ModesInBody(
        body=system.body_names[index],
        method=result.method,
        natural_frequencies_hz=np.asarray(result.natural_frequencies_hz, dtype=float),
        damping_ratios=np.asarray(result.damping_ratios, dtype=float),
        kinds=tuple(kinds),
        body_share=share,
        ke_fractions=np.asarray(within, dtype=float),
        tra_alignment=align,
        roll_mode=r_roll,
        roll_purity=float(within[r_roll, roll]),
        roll_share=float(share[r_roll]),
    )


@checked("body coupling", skip=_INFINITE_BY_DESIGN)
def body_coupling(
    system: System,
    method: ModesMethod | str = "auto",
    *,
    bodies: tuple[str, ...] | None = None,
    f_hz: ArrayLike | None = None,
    frf_method: FrfMethod = "direct",
    tolerance: float = DECOUPLING_TOLERANCE,
) -> BodiesCoupling:
    """Coupling of each body: blocked on its own mounts, and the system's modes seen from it.

    Parameters
    ----------
    system : System
        One body or several.
    method : str
        Modes method (see :func:`mountlab.modes`), for the blocked body and the system alike.
    bodies : tuple of str, optional
        The bodies to report (default every body but the torque rods).
    f_hz : array_like, shape (n,) [Hz], optional
        Frequency grid for each blocked body's response index; none computed when omitted.
    frf_method : str
        Frequency-response method for that index.
    tolerance : float
        See :func:`~mountlab.design._coupling.decoupling_check`.

    Raises
    ------
    InputError
        No torque, an unknown body, a torque rod, or a tolerance outside [0, 1).
    UnrestrainedError
        A body's mounts leave one of its kept translations free.
    """
    refuse_base(system, "the coupling indices")
    warn_if_active(system)
    if not 0.0 <= tolerance < 1.0:
        raise InputError(f"the decoupling tolerance is {tolerance:g}; give an energy fraction in [0, 1)")
    names = analysed_bodies(system) if bodies is None else tuple(bodies)
    if not names:
        raise InputError(
            "no body keeps a rotation (see dofs:), so none has a torque roll axis or coupling; keep rx, ry "
            "or rz of a body",
            SourceLocation(file=system.source, field="dofs"),
        )
    reports = [
        coupling(body_system(system, name), method, f_hz=f_hz, frf_method=frf_method, tolerance=tolerance)
        for name in names
    ]
    real = modes(system, "real")
    modal = real if method == "real" else modes(system, method)
    out = []
    for name, report in zip(names, reports, strict=True):
        index = system.body_index(name)
        seen = _in_body(real, system, index, report.tra.vector)
        out.append(
            BodyCoupling(
                body=name,
                blocked=report,
                real=seen,
                modal=seen if modal is real else _in_body(modal, system, index, report.tra.vector),
            )
        )
    return BodiesCoupling(bodies=tuple(out))
