"""Stacked assembly of Method II in the remainder form (``assembly._extended._remainder``) for a chunk.

K_j(s) = P_j(s) + E_j(s)/D_j(s) with deg P_j <= 2: P_j enters M, C, K of the body like an ordinary
element; a denominator of order 2 gives a scaled force coordinate r̃ (r = κ r̃), any other order a
controllable canonical realisation. A study scales an element's K_j(s) by f_j: P_j, E_j and κ_j scale
with it, D_j and the realisation's β_j do not (β = max |E| / κ), so each term below is the nominal
element's times f_j or unchanged, exactly as ``extended_system`` builds the scaled element.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mountlab.model.system import System

__all__ = ["TfTerm", "remainder_stack", "tf_terms"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class TfTerm:
    """One element's parts: ``poly`` [m, c, k] of P(s), ``den`` and ``rem`` (descending), ``kappa``."""

    element: int
    poly: FloatArray
    den: FloatArray
    rem: FloatArray
    kappa: float


def tf_terms(system: System) -> tuple[TfTerm, ...]:
    """The remainder-form parts of every element (the order of ``system.elements()``)."""
    from mountlab.assembly._extended import _static_scale

    out = []
    for j, (_, _, element) in enumerate(system.elements()):
        tf = element.transfer_function()
        assert tf is not None
        poly = np.zeros(3)
        poly[3 - tf.polynomial_part.size :] = tf.polynomial_part
        has_rest = tf.denominator_order > 0 and bool(np.any(tf.remainder))
        rem = np.asarray(tf.remainder, dtype=float) if has_rest else np.zeros(0)
        kappa = _static_scale(tf.remainder, tf.den) if has_rest else 1.0
        out.append(TfTerm(j, poly, np.asarray(tf.den, dtype=float), rem, kappa))
    return tuple(out)


def remainder_stack(
    terms: tuple[TfTerm, ...], t: FloatArray, factors: FloatArray, reduced_mass: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """A, B (Eq. 30) of the remainder form for a stack: t (n, n_el, n_body), factors (n, n_el)."""
    n, _, nb = t.shape
    second = [x for x in terms if x.rem.size and x.den.size == 3]
    first = [x for x in terms if x.rem.size and x.den.size != 3]
    size = nb + len(second)
    nw = sum(x.den.size - 1 for x in first)
    ns = 2 * size + nw
    m = np.zeros((n, size, size))
    c = np.zeros((n, size, size))
    k = np.zeros((n, size, size))
    m[:, :nb, :nb] = reduced_mass
    for i, target in enumerate((m, c, k)):
        weights = factors * np.array([x.poly[i] for x in terms])
        if np.any(weights):
            target[:, :nb, :nb] += np.matmul(np.swapaxes(t * weights[:, :, None], 1, 2), t)
    for i, x in enumerate(second):
        row = nb + i
        tj, f = t[:, x.element], factors[:, x.element]
        k[:, :nb, row] = (f * x.kappa)[:, None] * tj
        m[:, row, row] = x.den[0]
        c[:, row, row] = x.den[1]
        k[:, row, row] = x.den[2]
        c[:, row, :nb] = -(x.rem[0] / x.kappa) * tj
        k[:, row, :nb] = -(x.rem[1] / x.kappa) * tj
    a = np.zeros((n, ns, ns))
    b = np.zeros((n, ns, ns))
    a[:, :size, :size] = m
    a[:, size : 2 * size, size : 2 * size] = -k
    b[:, :size, :size] = c
    b[:, :size, size : 2 * size] = k
    b[:, size : 2 * size, :size] = k
    offset = 2 * size
    for x in first:
        order = x.den.size - 1
        idx = np.arange(offset, offset + order)
        companion = np.zeros((order, order))
        companion[:-1, 1:] = np.eye(order - 1)
        companion[-1, :] = -x.den[1:][::-1]
        out = x.rem[::-1].copy()
        beta = max(float(np.max(np.abs(out))), 1e-300) / x.kappa
        tj, f = t[:, x.element], factors[:, x.element]
        a[:, idx[:, None], idx[None, :]] = np.eye(order)
        b[:, :nb, idx] = (f[:, None, None] * tj[:, :, None]) * (out / beta)[None, None, :]
        b[:, idx[-1], size : size + nb] = -beta * tj
        b[:, idx[:, None], idx[None, :]] = -companion
        offset += order
    return a, b
