"""The Kramers-Kronig transform of a piecewise-linear Im K, in O(n) memory (issue 9).

(T y)(ω) = (2/π) P∫₀^∞ ω' y(ω')/(ω'² − ω²) dω' for y piecewise linear on increasing nodes. The dense
matrix T (n × n_nodes, 5.6 GB at 10^4 rows with its temporaries) is never formed:

* :func:`transform_exact` evaluates the closed form of each linear piece (the logarithms of
  :func:`piece_matrix`) in blocks of :data:`BLOCK_ROWS` rows: the same arithmetic as the dense formula,
  O(n · n_nodes) time, O(BLOCK_ROWS · n_nodes) memory.
* :func:`transform` uses it up to :data:`FAST_MIN_POINTS` points; above, the pieces between the data
  nodes go through the node form (summation by parts of the piecewise closed form; Δβ_k the change of
  slope at node x_k, y_0 and y_N the end values)

      (T y)(ω) = (1/π) [2(y_N − y_0) + Φ(ω) + Φ(−ω) + y_N (ln|x_N − ω| + ln(x_N + ω))
                        − y_0 (ln|x_0 − ω| + ln(x_0 + ω))],   Φ(s) = Σ_k Δβ_k (x_k − s) ln|x_k − s|,

  and Φ is summed fast (:func:`kernel_sum`): the sources in blocks of :data:`SOURCE_BLOCK` nodes, each
  block's far field a multipole series in its centred moments, (x − s) ln|x − s| with t = x − c,
  d = s − c, u = r/d, M̂_q = Σ c (t/r)^q:

      Σ c (x − s) ln|x − s| = (r M̂_1 − d M̂_0) ln|d| + r M̂_1 − r Σ_{q≥1} M̂_{q+1} u^q / (q (q + 1)),

  evaluated at :data:`CHEBYSHEV_POINTS` Chebyshev points of each block of targets and interpolated
  (barycentric), near blocks summed directly. Time O(n · SOURCE_BLOCK) plus O((n/SOURCE_BLOCK)² ·
  CHEBYSHEV_POINTS · MULTIPOLE_TERMS); memory O(n).

Accuracy: blocks are far when the gap between them is at least twice the sum of their radii
(:data:`SEPARATION`), so |u| <= 1/3 and the series truncated after 30 terms errs by 3^-30 ≈ 5e-15 of the
block's weight; the far field is analytic on a Bernstein ellipse of parameter 5.8 around each target
block, so 20 Chebyshev points err by about 1e-15. The node form loses about log10(ω_max/ω_min) digits to
cancellation: the tests compare it with the exact form to 1e-10 of max |T y|.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "BLOCK_ROWS",
    "CHEBYSHEV_POINTS",
    "FAST_MIN_POINTS",
    "MULTIPOLE_TERMS",
    "SEPARATION",
    "SOURCE_BLOCK",
    "kernel_sum",
    "piece_matrix",
    "transform",
    "transform_exact",
]

FloatArray = NDArray[np.float64]

#: Rows of the exact transform evaluated at a time (memory ~ 10 · BLOCK_ROWS · n_nodes · 8 bytes).
BLOCK_ROWS = 256
#: From this many data points on, the pieces between data nodes use the fast node form.
FAST_MIN_POINTS = 2000
#: Sources (and targets) per block of the fast summation.
SOURCE_BLOCK = 128
#: Terms of the multipole series of a source block.
MULTIPOLE_TERMS = 30
#: Chebyshev points per target block.
CHEBYSHEV_POINTS = 20
#: Blocks are far apart when the gap between their centres is at least SEPARATION × the sum of radii.
SEPARATION = 3.0


def piece_matrix(omega: FloatArray, nodes: FloatArray) -> FloatArray:
    """Matrix T with (T y)(ω_i) = (2/π) P∫ ω' y(ω')/(ω'² − ω_i²) dω' for y piecewise linear on ``nodes``.

    For a piece y = α + βω' on [a, b] the integral is
    (1/π)[2β(b − a) + (α + βω) ln|(b − ω)/(a − ω)| + (α − βω) ln((b + ω)/(a + ω))]; the ln 0 of a node that
    coincides with ω cancels between the two pieces that meet there (y is continuous), so it is set to 0.
    Shape (omega.size, nodes.size): use it on a block of rows (:func:`transform_exact`).
    """
    a = nodes[:-1][None, :]
    b = nodes[1:][None, :]
    w = omega[:, None]
    h = b - a

    def safe_log(x: FloatArray) -> FloatArray:
        out = np.zeros_like(x)
        nz = x > 0
        out[nz] = np.log(x[nz])
        return out

    l1 = safe_log(np.abs(b - w)) - safe_log(np.abs(a - w))
    l2 = np.log(b + w) - np.log(a + w)
    # y on the piece: α = (y_a b − y_b a)/h, β = (y_b − y_a)/h. Collect the coefficients of y_a and y_b.
    ca_alpha, cb_alpha = b / h, -a / h
    ca_beta, cb_beta = -1.0 / h, 1.0 / h
    coef_alpha = (l1 + l2) / np.pi
    coef_beta = (2.0 * h + w * (l1 - l2)) / np.pi
    ta = coef_alpha * ca_alpha + coef_beta * ca_beta
    tb = coef_alpha * cb_alpha + coef_beta * cb_beta
    T = np.zeros((omega.size, nodes.size))
    T[:, :-1] += ta
    T[:, 1:] += tb
    return T


def transform_exact(omega: FloatArray, nodes: FloatArray, y: FloatArray) -> FloatArray:
    """T y by the closed form of each piece, :data:`BLOCK_ROWS` rows at a time."""
    out = np.empty(omega.size)
    for start in range(0, omega.size, BLOCK_ROWS):
        stop = min(start + BLOCK_ROWS, omega.size)
        out[start:stop] = piece_matrix(omega[start:stop], nodes) @ y
    return out


def _safe_log_abs(x: FloatArray) -> FloatArray:
    out = np.zeros_like(x)
    nz = x != 0
    out[nz] = np.log(np.abs(x[nz]))
    return out


def _direct(x: FloatArray, c: FloatArray, s: FloatArray) -> FloatArray:
    """Σ_k c_k (x_k − s) ln|x_k − s| for each s, with 0 ln 0 = 0 (small blocks only)."""
    d = x[None, :] - s[:, None]
    term = np.abs(d)
    term += d == 0  # ln 1 = 0 where d = 0, without a masked copy
    np.log(term, out=term)
    term *= d
    return np.asarray(term @ c, dtype=float)


def _blocks(values: FloatArray, size: int) -> tuple[FloatArray, FloatArray, list[slice]]:
    """Contiguous blocks of a sorted array: centres, radii and slices."""
    slices = [slice(i, min(i + size, values.size)) for i in range(0, values.size, size)]
    lo = np.array([values[sl.start] for sl in slices])
    hi = np.array([values[sl.stop - 1] for sl in slices])
    return 0.5 * (lo + hi), 0.5 * (hi - lo), slices


def kernel_sum(x: FloatArray, c: FloatArray, s: FloatArray) -> FloatArray:
    """Φ(s) = Σ_k c_k (x_k − s) ln|x_k − s| (0 ln 0 = 0) for sorted sources ``x`` and any targets ``s``.

    Fast multipole-and-interpolation summation described in the module docstring.
    """
    x = np.asarray(x, dtype=float)
    c = np.asarray(c, dtype=float)
    order = np.argsort(s, kind="stable")
    targets = np.asarray(s, dtype=float)[order]
    sc, sr, s_slices = _blocks(x, SOURCE_BLOCK)
    tc, tr, t_slices = _blocks(targets, SOURCE_BLOCK)
    # Centred, scaled moments M̂_q = Σ c t̂^q, q = 0 ... P + 1, per source block.
    n_terms = MULTIPOLE_TERMS
    scale = np.where(sr > 0, sr, 1.0)
    moments = np.zeros((len(s_slices), n_terms + 2))
    for b, sl in enumerate(s_slices):
        t_hat = (x[sl] - sc[b]) / scale[b]
        moments[b] = np.vander(t_hat, n_terms + 2, increasing=True).T @ c[sl]
    q = np.arange(1, n_terms + 1)
    series = moments[:, 2:] / (q * (q + 1))[None, :]  # coefficient of u^q, q = 1 ... P
    # Chebyshev points (second kind) on [-1, 1] and their barycentric weights.
    m = CHEBYSHEV_POINTS
    cheb = np.cos(np.pi * np.arange(m) / (m - 1))
    bary = np.where(np.arange(m) % 2 == 0, 1.0, -1.0)
    bary[0] *= 0.5
    bary[-1] *= 0.5
    out = np.zeros(targets.size)
    for t, tsl in enumerate(t_slices):
        gap = np.abs(tc[t] - sc)
        far = gap >= SEPARATION * (sr + tr[t])
        near = np.flatnonzero(~far)
        for run in np.split(near, np.flatnonzero(np.diff(near) > 1) + 1) if near.size else ():
            sl = slice(s_slices[run[0]].start, s_slices[run[-1]].stop)  # contiguous near blocks at once
            out[tsl] += _direct(x[sl], c[sl], targets[tsl])
        idx = np.flatnonzero(far)
        if idx.size == 0:
            continue
        points = tc[t] + tr[t] * cheb if tr[t] > 0 else np.array([tc[t]])
        d = points[:, None] - sc[None, idx]  # (m, n_far)
        u = scale[None, idx] / d
        acc = np.zeros_like(d)
        for k in range(n_terms - 1, -1, -1):  # Horner: Σ_q series_q u^q
            acc = (acc + series[None, idx, k]) * u
        r = scale[None, idx]
        m0 = moments[None, idx, 0]
        m1 = moments[None, idx, 1]
        field = ((r * m1 - d * m0) * np.log(np.abs(d)) + r * m1 - r * acc).sum(axis=1)
        if tr[t] == 0:
            out[tsl] += field[0]
            continue
        xi = (targets[tsl] - tc[t]) / tr[t]
        diff = xi[:, None] - cheb[None, :]
        exact = np.isclose(diff, 0.0, atol=1e-15)
        diff[exact] = 1.0
        weights = bary[None, :] / diff
        value = (weights @ field) / weights.sum(axis=1)
        hit = exact.any(axis=1)
        if hit.any():
            value[hit] = field[np.argmax(exact[hit], axis=1)]
        out[tsl] += value
    result = np.empty_like(out)
    result[order] = out
    return result


def _node_form(omega: FloatArray, x: FloatArray, y: FloatArray) -> FloatArray:
    """T y for y piecewise linear on the nodes x (zero outside [x_0, x_N]), by the node form."""
    beta = np.diff(y) / np.diff(x)
    jump = np.empty(x.size)
    jump[0] = beta[0]
    jump[1:-1] = np.diff(beta)
    jump[-1] = -beta[-1]
    phi = kernel_sum(x, jump, np.concatenate([omega, -omega]))
    n = omega.size
    ends = y[-1] * (_safe_log_abs(x[-1] - omega) + np.log(x[-1] + omega)) - y[0] * (
        _safe_log_abs(x[0] - omega) + np.log(x[0] + omega)
    )
    return np.asarray((2.0 * (y[-1] - y[0]) + phi[:n] + phi[n:] + ends) / np.pi, dtype=float)


def transform(omega: FloatArray, nodes: FloatArray, y: FloatArray, first: int, last: int) -> FloatArray:
    """T y for y piecewise linear on ``nodes``; ``nodes[first:last + 1]`` are the data nodes (= ``omega``).

    Exact blocked form below :data:`FAST_MIN_POINTS` points; above, the data pieces use the fast node
    form and the tail pieces (below ``nodes[first]`` and above ``nodes[last]``) the exact form.
    """
    if omega.size < FAST_MIN_POINTS:
        return transform_exact(omega, nodes, y)
    low = transform_exact(omega, nodes[: first + 1], y[: first + 1])
    high = transform_exact(omega, nodes[last:], y[last:])
    return low + high + _node_form(omega, nodes[first : last + 1], y[first : last + 1])
