"""Modal frequency response of the extended systems (Methods II and III), near the machine's floor.

p(ω) = U (jωI − Λ)⁻¹ Vᵀ G(ω) (Eq. 33, paper notes item 10). For a load f e^{jωt} with
G(ω) = Σ_k (jω)^k G_k f and an output y = C p this is a pole-residue form

    y(ω) = Σ_r R_r / (jω − λ_r) + Σ_i D_i (jω)^i,   R_r = λ_r^k (C U)_r (Vᵀ G_k f)_r summed over k,

since s^k / (s − λ) = λ^k / (s − λ) + Σ_{i<k} λ^{k−1−i} s^i. The modal participation is folded into the
residues once; the grid only sees poles, residues and the few direct terms D_i (non-zero only for the
paper's form of Method II, whose forcing holds ḟ and f̈).

The pencil is real, so its eigenvalues come in conjugate pairs with conjugate residues. A pair folds into
one real second-order term,

    R/(jω − λ) + R̄/(jω − λ̄) = (α + jωβ) / (|λ|² − ω² − 2jωσ),  α = −2 Re(R λ̄), β = 2 Re R, σ = Re λ,

so that the real and imaginary parts of y are two real matrix products of a basis (grid block × pairs)
with one real coefficient matrix: half the arithmetic of the complex product, and no temporary of the
grid's size times the state count (the grid is processed in blocks that stay in cache). A pole without a
conjugate partner (a real, overdamped one) is kept as a single complex term with the same structure.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from mountlab.assembly import FREQUENCY_BLOCK, block_matmul

if TYPE_CHECKING:
    from mountlab.analysis._complex import Eigensolution

__all__ = ["PAIR_TOLERANCE", "PoleResidue", "body_response", "body_response_finite", "modal_response"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Two poles (and their residues) are a conjugate pair when they differ from exact conjugates by at most
# this much relative to the largest |λ| (|R|). LAPACK's real QZ returns exact conjugates; anything else
# is kept as two single poles, which is exact too, only slower.
PAIR_TOLERANCE = 1e-13


@dataclass(frozen=True, eq=False)
class PoleResidue:
    """y(ω) = Σ_r R_r/(jω − λ_r) + Σ_i D_i (jω)^i for ``n_out`` outputs, folded for evaluation.

    Evaluation builds, per block of frequencies, a real basis of ``n_basis`` functions of ω (rows) and
    multiplies it by ``coefficients`` in one real matrix product whose output is the complex result
    viewed as interleaved real and imaginary parts: no temporary of the grid's size times the state
    count, and no copy of the result.

    Attributes
    ----------
    pairs : ndarray, shape (n_pairs,) complex [rad/s]
        Upper member λ of each conjugate pair.
    singles : ndarray, shape (n_singles,) complex [rad/s]
        Poles evaluated on their own (real ones, or any without a partner).
    n_direct : int
        Direct terms D_0 .. D_{n_direct−1}.
    coefficients : ndarray, shape (n_basis, 2 n_out) real
        Column 2i gives Re y_i, column 2i + 1 gives Im y_i.
    """

    pairs: ComplexArray
    singles: ComplexArray
    n_direct: int
    coefficients: FloatArray

    @classmethod
    def build(cls, poles: ComplexArray, residues: ComplexArray, direct: list[ComplexArray]) -> PoleResidue:
        """From poles λ (n_s,), residues R (n_out, n_s) and direct terms D_i (n_out,) each."""
        upper, lower = _conjugate_pairs(poles, residues)
        single = np.setdiff1d(np.arange(poles.size), np.concatenate([upper, lower]))
        lam = poles[upper]
        r_pair = residues[:, upper].T  # (n_pairs, n_out)
        alpha = -2.0 * (r_pair * np.conj(lam)[:, None]).real
        beta = 2.0 * r_pair.real
        r_single = residues[:, single].T
        n_p, n_s, n_out = lam.size, single.size, residues.shape[0]
        coef = np.zeros((4 * n_p + 2 * n_s + 2 * len(direct), n_out, 2))
        # Pairs, basis rows [d/D, ω e/D, e/D, ω d/D] with d = |λ|² − ω², e = 2σω, D = d² + e²:
        # Re y = α d/D − β ω e/D, Im y = α e/D + β ω d/D.
        coef[:n_p, :, 0] = alpha
        coef[n_p : 2 * n_p, :, 0] = -beta
        coef[2 * n_p : 3 * n_p, :, 1] = alpha
        coef[3 * n_p : 4 * n_p, :, 1] = beta
        # Singles, 1/(jω − λ) = h1 + j h2 with basis rows [h1, h2]: Re y = a h1 − b h2, Im y = b h1 + a h2.
        o = 4 * n_p
        coef[o : o + n_s, :, 0] = r_single.real
        coef[o + n_s : o + 2 * n_s, :, 0] = -r_single.imag
        coef[o : o + n_s, :, 1] = r_single.imag
        coef[o + n_s : o + 2 * n_s, :, 1] = r_single.real
        # Direct terms, basis rows [Re (jω)^i, Im (jω)^i]: D (jω)^i = (Dr + j Di)(c + j s).
        o += 2 * n_s
        for i, term in enumerate(direct):
            coef[o + 2 * i, :, 0] = term.real
            coef[o + 2 * i, :, 1] = term.imag
            coef[o + 2 * i + 1, :, 0] = -term.imag
            coef[o + 2 * i + 1, :, 1] = term.real
        return cls(
            pairs=lam.astype(complex),
            singles=poles[single].astype(complex),
            n_direct=len(direct),
            coefficients=np.ascontiguousarray(coef.reshape(coef.shape[0], 2 * n_out)),
        )

    def evaluate(self, omega: FloatArray, block: int = FREQUENCY_BLOCK) -> ComplexArray:
        """y at angular frequencies ``omega`` [rad/s], shape (n_omega, n_out) complex, ``block`` at a time."""
        return self.evaluate_finite(omega, block)[0]

    def evaluate_finite(self, omega: FloatArray, block: int = FREQUENCY_BLOCK) -> tuple[ComplexArray, bool]:
        """:meth:`evaluate` and whether every value is finite (checked per block while it is in cache)."""
        finite = True
        w_all = np.asarray(omega, dtype=float)
        n_out = self.coefficients.shape[1] // 2
        out = np.empty((w_all.size, n_out), dtype=complex)
        flat = out.view(float)
        n_p, n_s = self.pairs.size, self.singles.size
        size = min(block, max(w_all.size, 1))
        basis = np.empty((self.coefficients.shape[0], size))
        mod2 = (np.abs(self.pairs) ** 2)[:, None]
        two_sigma = (2.0 * self.pairs.real)[:, None]
        minus_sigma, nu = -self.singles.real[:, None], self.singles.imag[:, None]
        work = np.empty((3, max(n_p, n_s, 1), size))
        with np.errstate(divide="ignore", invalid="ignore"):
            for lo in range(0, w_all.size, block):
                w = w_all[lo : lo + block]
                n = w.size
                b = basis[:, :n]
                if n_p:
                    d, e, inv = work[0, :n_p, :n], work[1, :n_p, :n], work[2, :n_p, :n]
                    np.multiply(w, w, out=inv[0])
                    np.subtract(mod2, inv[0], out=d)
                    np.multiply(two_sigma, w, out=e)
                    np.multiply(d, d, out=inv)
                    np.multiply(e, e, out=b[:n_p])
                    inv += b[:n_p]
                    np.divide(1.0, inv, out=inv)
                    g1 = np.multiply(d, inv, out=b[:n_p])
                    g3 = np.multiply(e, inv, out=b[2 * n_p : 3 * n_p])
                    np.multiply(w, g3, out=b[n_p : 2 * n_p])
                    np.multiply(w, g1, out=b[3 * n_p : 4 * n_p])
                if n_s:
                    o = 4 * n_p
                    x, inv = work[0, :n_s, :n], work[1, :n_s, :n]
                    np.subtract(w, nu, out=x)
                    np.multiply(x, x, out=inv)
                    inv += minus_sigma * minus_sigma
                    np.divide(1.0, inv, out=inv)
                    np.multiply(minus_sigma, inv, out=b[o : o + n_s])
                    np.multiply(x, inv, out=b[o + n_s : o + 2 * n_s])
                    np.negative(b[o + n_s : o + 2 * n_s], out=b[o + n_s : o + 2 * n_s])
                o = 4 * n_p + 2 * n_s
                for i in range(self.n_direct):
                    # (jω)^i is ±ω^i, real for even i and imaginary for odd i.
                    power = w**i * (1.0 if i % 4 in (0, 1) else -1.0)
                    b[o + 2 * i + (i % 2)] = power
                    b[o + 2 * i + 1 - (i % 2)] = 0.0
                block_matmul(b.T, self.coefficients, flat[lo : lo + n])
                # One pass; a NaN or inf anywhere in the block makes its sum non-finite.
                finite = finite and bool(np.isfinite(np.sum(flat[lo : lo + n])))
        return out, finite


def _conjugate_pairs(
    poles: ComplexArray, residues: ComplexArray
) -> tuple[NDArray[np.int_], NDArray[np.int_]]:
    """Indices (upper, lower) of poles that are conjugates of each other with conjugate residues."""
    upper = np.flatnonzero(poles.imag > 0)
    lower = [int(j) for j in np.flatnonzero(poles.imag < 0)]
    scale_l = PAIR_TOLERANCE * max(float(np.max(np.abs(poles), initial=0.0)), 1e-300)
    scale_r = PAIR_TOLERANCE * max(float(np.max(np.abs(residues), initial=0.0)), 1e-300)
    up: list[int] = []
    down: list[int] = []
    for i in upper:
        if not lower:
            break
        cand = np.asarray(lower)
        j = int(cand[np.argmin(np.abs(poles[cand] - np.conj(poles[i])))])
        if abs(poles[j] - np.conj(poles[i])) <= scale_l and np.all(
            np.abs(residues[:, j] - np.conj(residues[:, i])) <= scale_r
        ):
            up.append(int(i))
            down.append(j)
            lower.remove(j)
    return np.array(up, dtype=int), np.array(down, dtype=int)


def pole_residue(sol: Eigensolution, force: FloatArray, output: FloatArray) -> PoleResidue:
    """The pole-residue form of the output ``output @ p`` (output: (n_out, n_s)) for the load ``force``."""
    lam = sol.eigenvalues
    c = output @ sol.right  # (n_out, n_s)
    projected = [sol.left.T @ (g @ force) for g in sol.extended.forcing]  # (n_s,) per order k
    residues = np.zeros_like(c)
    for k, weight in enumerate(projected):
        residues += c * (lam**k * weight)[None, :]
    # s^k/(s − λ) = λ^k/(s − λ) + Σ_{i<k} λ^{k−1−i} s^i: the direct terms D_i.
    direct = []
    for i in range(len(projected) - 1):
        term = np.zeros(c.shape[0], dtype=complex)
        for k in range(i + 1, len(projected)):
            term += c @ (lam ** (k - 1 - i) * projected[k])
        direct.append(term)
    return PoleResidue.build(lam, residues, direct)


def body_response(sol: Eigensolution, omega: FloatArray, force: FloatArray) -> ComplexArray:
    """The body (CG) response q(ω), shape (n_omega, 6) complex [m, rad per unit load]."""
    return body_response_finite(sol, omega, force)[0]


def body_response_finite(
    sol: Eigensolution, omega: FloatArray, force: FloatArray
) -> tuple[ComplexArray, bool]:
    """:func:`body_response` and whether every value is finite."""
    return pole_residue(sol, force, sol.extended.body_output).evaluate_finite(omega)


def modal_response(
    sol: Eigensolution, omega: FloatArray, force: FloatArray
) -> tuple[ComplexArray, ComplexArray]:
    """p(ω) = U (jωI − Λ)⁻¹ Vᵀ G(ω) (Eq. 33, paper notes item 10) for a load f e^{jωt}.

    Returns the body response q (n_omega, 6 per body) and the internal coordinates (n_omega, n_internal),
    the latter in physical units.
    """
    ext = sol.extended
    n_int = ext.internal_rows.size
    scale = np.ones(n_int)
    n2 = ext.n_second_order - ext.n_body
    scale[:n2] = ext.internal_scale[:n2]
    output = np.vstack([ext.body_output, scale[:, None] * np.eye(ext.n_states)[ext.internal_rows]])
    both = pole_residue(sol, force, output).evaluate(omega)
    n_q = ext.n_coordinates
    return both[:, :n_q], both[:, n_q:]
