"""Frequency-based substructuring in the dual (Lagrange-multiplier) form, vectorised over frequency.

Subsystems with receptances Y_1(ω), …, Y_k(ω) are stacked block-diagonally into Y (n × n); a signed
Boolean matrix B (n_c × n) states compatibility B u = 0 (one row per coupled pair of dofs: +1 on one
side, −1 on the other). LM-FBS (de Klerk, Rixen and Voormeeren 2008, Eq. 24) gives the coupled
receptance

    Y_c = Y − Y Bᵀ (B Y Bᵀ)⁻¹ B Y,

and λ = (B Y Bᵀ)⁻¹ B Y f are the interface forces. For a load f only the load's response Y f and the
interface columns Y Bᵀ are needed (:func:`lm_fbs`): a receiver measured at its attachments and its
targets couples without its target-to-target data. Every frequency is one slice of stacked arrays, and
the interface problem is one batched ``numpy.linalg.solve`` (no Python loop per frequency).

:func:`interface_conditioning` reports cond(B Y Bᵀ) per frequency; the coupled result loses about
log10 of it in digits (the subtraction Y − Y Bᵀ λ cancels when the interface is stiff compared with the
subsystems).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.errors import NumericalError

__all__ = ["FbsResponse", "coupled_receptance", "interface_conditioning", "lm_fbs", "signed_boolean"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True, eq=False)
class FbsResponse:
    """The coupled response to a set of loads.

    Attributes
    ----------
    response : ndarray, shape (n_f, n, n_loads) complex
        u = Y f − Y Bᵀ λ on every dof of the uncoupled set [m per unit load].
    interface_forces : ndarray, shape (n_f, n_c, n_loads) complex
        λ = (B Y Bᵀ)⁻¹ B Y f [N per unit load]; −Bᵀ λ is the load the interface puts on the dofs, so
        a row with +1 on side 1 and −1 on side 2 carries the force +λ onto side 2 (and −λ onto side 1).
    """

    response: ComplexArray
    interface_forces: ComplexArray


def signed_boolean(n_dofs: int, pairs: ArrayLike) -> FloatArray:
    """B, shape (n_c, n_dofs): row c is +1 at ``pairs[c][0]`` and −1 at ``pairs[c][1]`` (u_a = u_b)."""
    index = np.asarray(pairs, dtype=int).reshape(-1, 2)
    if index.size and (index.min() < 0 or index.max() >= n_dofs or np.any(index[:, 0] == index[:, 1])):
        raise ValueError(f"coupled pairs must name two different dofs among 0..{n_dofs - 1}")
    out = np.zeros((index.shape[0], n_dofs))
    rows = np.arange(index.shape[0])
    out[rows, index[:, 0]] = 1.0
    out[rows, index[:, 1]] = -1.0
    return out


def _check_finite(values: ComplexArray, what: str, f_hz: FloatArray | None) -> None:
    if np.isfinite(np.sum(values)):
        return
    bad = ~np.isfinite(values).reshape(values.shape[0], -1).all(axis=1)
    i = int(np.argmax(bad))
    at = f"{f_hz[i]:.6g} Hz" if f_hz is not None else f"frequency index {i}"
    raise NumericalError(f"the {what} is not finite at {at}; leave that frequency out or add damping")


def lm_fbs(
    y_interface: ArrayLike,
    y_load: ArrayLike,
    b: ArrayLike,
    *,
    f_hz: ArrayLike | None = None,
) -> FbsResponse:
    """The coupled response u = Y f − Y Bᵀ (B Y Bᵀ)⁻¹ B Y f to loads f, for every frequency at once.

    Parameters
    ----------
    y_interface : array_like, shape (n_f, n, n_c) complex
        Y Bᵀ: the uncoupled receptance's columns of the interface (signed sums for B) [m/N].
    y_load : array_like, shape (n_f, n, n_loads) complex
        Y f: the uncoupled response to each load [m per unit load].
    b : array_like, shape (n_c, n)
        The signed Boolean compatibility matrix (:func:`signed_boolean`).
    f_hz : array_like, shape (n_f,), optional
        The frequencies, only to name one in a message.

    Raises
    ------
    NumericalError
        An input or the interface matrix B Y Bᵀ is not finite, or B Y Bᵀ is singular at some frequency
        (the two sides' receptances cancel: an undamped resonance of the coupled interface problem).
    """
    yb = np.asarray(y_interface, dtype=complex)
    yf = np.asarray(y_load, dtype=complex)
    bm = np.asarray(b, dtype=float)
    f = None if f_hz is None else np.asarray(f_hz, dtype=float)
    if yb.ndim != 3 or yf.ndim != 3 or yb.shape[:2] != yf.shape[:2] or bm.shape != (yb.shape[2], yb.shape[1]):
        raise ValueError(
            f"shapes do not match: Y Bᵀ {yb.shape}, Y f {yf.shape}, B {bm.shape}; want (n_f, n, n_c), "
            "(n_f, n, n_loads), (n_c, n)"
        )
    _check_finite(yb, "uncoupled receptance", f)
    _check_finite(yf, "uncoupled response", f)
    interface = bm @ yb  # B Y Bᵀ, (n_f, n_c, n_c): one broadcast product (B is real)
    gap = bm @ yf  # B Y f: the uncoupled incompatibility
    try:
        lam = np.linalg.solve(interface, gap)
    except np.linalg.LinAlgError:
        singular = np.linalg.matrix_rank(interface) < interface.shape[-1]
        i = int(np.argmax(singular))
        at = f"{f[i]:.6g} Hz" if f is not None else f"frequency index {i}"
        raise NumericalError(
            f"the interface matrix B Y Bᵀ is singular at {at} (the subsystems' receptances cancel at "
            "the interface); leave that frequency out or add damping"
        ) from None
    _check_finite(lam, "interface force", f)
    return FbsResponse(response=yf - yb @ lam, interface_forces=lam)


def coupled_receptance(y: ArrayLike, b: ArrayLike, *, f_hz: ArrayLike | None = None) -> ComplexArray:
    """Y_c = Y − Y Bᵀ (B Y Bᵀ)⁻¹ B Y, shape (n_f, n, n) complex [m/N], from the block-diagonal Y.

    Parameters
    ----------
    y : array_like, shape (n_f, n, n) complex
        The uncoupled receptance (the subsystems' blocks on its diagonal) [m/N].
    b : array_like, shape (n_c, n)
        Signed Boolean compatibility matrix.
    """
    ym = np.asarray(y, dtype=complex)
    bm = np.asarray(b, dtype=float)
    return lm_fbs(ym @ bm.T, ym, bm, f_hz=f_hz).response


def interface_conditioning(y_interface: ArrayLike, b: ArrayLike) -> FloatArray:
    """cond₂(B Y Bᵀ) per frequency, shape (n_f,): the digits the coupling loses are about its log10."""
    interface = np.asarray(b, dtype=float) @ np.asarray(y_interface, dtype=complex)
    return np.asarray(np.linalg.cond(interface), dtype=float)
