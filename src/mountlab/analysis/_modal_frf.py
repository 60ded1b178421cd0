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

so that y is one real matrix product of a basis (pairs × grid block, its columns alternating the values
for Re y and Im y of each frequency, see :class:`PoleResidue`) with one real coefficient matrix: half the
arithmetic of the complex product, and no temporary of the grid's size times the state count (the grid is
processed in blocks that stay in cache). A pole without a conjugate partner (a real, overdamped one) is
kept as a single complex term with the same structure.

Outputs on request (issue 10): :func:`response_and_forces` computes the CG response and the mount forces
in one pass, each block of q turned into its forces while it is in cache.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from itertools import pairwise
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from mountlab.assembly import ForceKernel, axis_matrix, block_matmul_columns, mount_forces
from mountlab.model.system import System

if TYPE_CHECKING:
    from mountlab.analysis._complex import Eigensolution

__all__ = [
    "MODAL_BLOCK",
    "PAIR_TOLERANCE",
    "PoleResidue",
    "body_response",
    "body_response_finite",
    "modal_response",
    "response_and_forces",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Two poles (and their residues) are a conjugate pair when they differ from exact conjugates by at most
# this much relative to the largest |λ| (|R|). LAPACK's real QZ returns exact conjugates; anything else
# is kept as two single poles, which is exact too, only slower.
PAIR_TOLERANCE = 1e-13
# Frequencies per block of the kernel: the basis (2 × 4096 columns), its work arrays and the block's
# outputs stay in the 2 MB L2 cache. Measured with benchmarks/frf.py-like runs: flat from 2048 to 8192
# (CG only and with the mount forces), a quarter slower at 16384 (spills) and at 512 (per-block overhead).
MODAL_BLOCK = 4096


def _row_sums(values: FloatArray, ones: FloatArray) -> bool:
    """Whether every value of a (rows, columns) block is finite: its row sums, one BLAS matrix-vector
    product (a NaN or inf anywhere makes its row's sum non-finite; finite values of a response do not
    come near the 1.8e308 where a sum of them could overflow)."""
    with np.errstate(invalid="ignore", over="ignore"):
        return bool(np.all(np.isfinite(values @ ones[: values.shape[1]])))


@dataclass(frozen=True, eq=False)
class PoleResidue:
    """y(ω) = Σ_r R_r/(jω − λ_r) + Σ_i D_i (jω)^i for ``n_out`` outputs, folded for evaluation.

    Evaluation builds, per block of frequencies, a real basis of ``n_basis`` functions of ω whose
    columns alternate, per frequency, the values that make Re y and those that make Im y, each row with
    one coefficient per output for both parts. One real product ``coefficients.T @ basis`` then has no
    zeros in it (half the arithmetic of the complex product, and a quarter less than a real basis
    feeding Re and Im separately) and writes y transposed, (n_out, n_omega) complex, straight into the
    result: no temporary of the grid's size times the state count, and no copy of the result.

    Basis rows, with d = |λ|² − ω², D = d² + (2σω)² per pair and 1/(jω − λ) = h1 + j h2 per single:

    ========================  =====================  =====================  ===========
    rows                      value for Re y         value for Im y         coefficient
    ========================  =====================  =====================  ===========
    pairs                     d/D                    2σω/D                  α
    pairs                     −2σω²/D                ωd/D                   β
    singles                   h1                     h2                     Re R
    singles                   −h2                    h1                     Im R
    direct term i, even       ±ω^i                   0                      Re D_i
    direct term i, even       0                      ±ω^i                   Im D_i
    direct term i, odd        0                      ±ω^i                   Re D_i
    direct term i, odd        ∓ω^i                   0                      Im D_i
    ========================  =====================  =====================  ===========

    (±ω^i is (jω)^i for even i and (jω)^i / j for odd i.)

    Attributes
    ----------
    pairs : ndarray, shape (n_pairs,) complex [rad/s]
        Upper member λ of each conjugate pair.
    singles : ndarray, shape (n_singles,) complex [rad/s]
        Poles evaluated on their own (real ones, or any without a partner).
    n_direct : int
        Direct terms D_0 .. D_{n_direct−1}.
    coefficients : ndarray, shape (n_basis, n_out) real
        n_basis = 2 n_pairs + 2 n_singles + 2 n_direct.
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
        # Re y = (α d − 2σβ ω²)/D and Im y = (2σα ω + β ω d)/D for the pair (module docstring).
        alpha = -2.0 * (r_pair * np.conj(lam)[:, None]).real
        beta = 2.0 * r_pair.real
        r_single = residues[:, single].T
        rows = [alpha, beta, r_single.real, r_single.imag]
        rows += [part[None, :] for term in direct for part in (term.real, term.imag)]
        return cls(
            pairs=lam.astype(complex),
            singles=poles[single].astype(complex),
            n_direct=len(direct),
            coefficients=np.ascontiguousarray(np.vstack(rows).reshape(-1, residues.shape[0])),
        )

    def evaluate(self, omega: FloatArray, block: int = MODAL_BLOCK) -> ComplexArray:
        """y at angular frequencies ``omega`` [rad/s], shape (n_omega, n_out) complex, ``block`` at a time.

        The array is the transpose of a C-ordered (n_out, n_omega) one: each output's series is
        contiguous.
        """
        return self.evaluate_finite(omega, block)[0]

    def evaluate_finite(self, omega: FloatArray, block: int = MODAL_BLOCK) -> tuple[ComplexArray, bool]:
        """:meth:`evaluate` and whether every value is finite (checked per block while it is in cache)."""
        (out,), finite = self.evaluate_groups(omega, (self.coefficients.shape[1],), block)
        return out, finite

    def evaluate_groups(
        self, omega: FloatArray, sizes: tuple[int, ...], block: int = MODAL_BLOCK
    ) -> tuple[list[ComplexArray], bool]:
        """:meth:`evaluate_finite` with the outputs split into consecutive groups of ``sizes`` outputs,
        each its own (n_omega, size) array: one basis per block, one product per group."""
        finite = True
        w_all = np.asarray(omega, dtype=float)
        outs = [np.empty((size, w_all.size), dtype=complex) for size in sizes]
        flats = [out.view(float) for out in outs]
        coefs = self.column_groups(sizes)
        ones = np.ones(2 * min(block, max(w_all.size, 1)))
        for lo, b in self.basis_blocks(w_all, block):
            hi = lo + b.shape[1] // 2
            for coef, flat in zip(coefs, flats, strict=True):
                target = flat[:, 2 * lo : 2 * hi]
                block_matmul_columns(coef, b, target)
                finite = finite and _row_sums(target, ones)  # checked while the block is in cache
        return [out.T for out in outs], finite

    def column_groups(self, sizes: tuple[int, ...]) -> list[FloatArray]:
        """The transposed coefficients of consecutive groups of ``sizes`` outputs, each (size, n_basis)."""
        if sum(sizes) != self.coefficients.shape[1]:
            raise ValueError(f"output groups {sizes} do not add up to {self.coefficients.shape[1]} outputs")
        bounds = np.cumsum((0, *sizes))
        return [np.ascontiguousarray(self.coefficients[:, a:b].T) for a, b in pairwise(bounds)]

    def basis_blocks(
        self, omega: FloatArray, block: int = MODAL_BLOCK, extra_rows: int = 0
    ) -> Iterator[tuple[int, FloatArray]]:
        """Per block of ``omega``: (first index, basis (n_basis + extra_rows, 2 n_block)).

        Columns 2m and 2m + 1 belong to the block's m-th frequency (see the class docstring). The
        ``extra_rows`` after the basis are the caller's, to fill before a product of its own. The
        array is reused from block to block and valid until the next one.
        """
        w_all = np.asarray(omega, dtype=float)
        n_basis = self.coefficients.shape[0]
        n_p, n_s = self.pairs.size, self.singles.size
        size = min(block, max(w_all.size, 1))
        basis = np.empty((n_basis + extra_rows, 2 * size))
        mod2 = (np.abs(self.pairs) ** 2)[:, None]
        two_sigma = (2.0 * self.pairs.real)[:, None]
        minus_sigma, nu = -self.singles.real[:, None], self.singles.imag[:, None]
        work = np.empty((3, max(n_p, n_s, 1), size))
        scalars = np.empty((2, size))
        o_direct = 2 * n_p + 2 * n_s
        for lo in range(0, w_all.size, block):
            w = w_all[lo : lo + block]
            n = w.size
            b = basis[:, : 2 * n]
            re, im = b[:, 0::2], b[:, 1::2]
            with np.errstate(divide="ignore", invalid="ignore"):
                if n_p:
                    # Nine passes over (pairs × block), all in cache (two divisions cost less than a
                    # reciprocal and two more products); D = 0 (a pole on the grid) gives inf or NaN,
                    # which the callers' finiteness checks catch.
                    d, big_d, e = work[0, :n_p, :n], work[1, :n_p, :n], work[2, :n_p, :n]
                    w2, minus_w = scalars[0, :n], scalars[1, :n]
                    np.multiply(w, w, out=w2)
                    np.negative(w, out=minus_w)
                    np.subtract(mod2, w2, out=d)
                    np.multiply(two_sigma, w, out=e)  # 2σω
                    np.multiply(d, d, out=big_d)
                    np.multiply(e, e, out=re[n_p : 2 * n_p])  # scratch, overwritten below
                    big_d += re[n_p : 2 * n_p]
                    np.divide(d, big_d, out=re[:n_p])  # d/D
                    np.divide(e, big_d, out=im[:n_p])  # 2σω/D
                    np.multiply(minus_w, im[:n_p], out=re[n_p : 2 * n_p])  # −2σω²/D
                    np.multiply(w, re[:n_p], out=im[n_p : 2 * n_p])  # ωd/D
                if n_s:
                    o = 2 * n_p
                    x, inv = work[0, :n_s, :n], work[1, :n_s, :n]
                    np.subtract(w, nu, out=x)
                    np.multiply(x, x, out=inv)
                    inv += minus_sigma * minus_sigma
                    np.divide(1.0, inv, out=inv)
                    np.multiply(minus_sigma, inv, out=re[o : o + n_s])  # h1
                    np.multiply(x, inv, out=re[o + n_s : o + 2 * n_s])  # −h2
                    im[o : o + n_s] = -re[o + n_s : o + 2 * n_s]  # h2
                    im[o + n_s : o + 2 * n_s] = re[o : o + n_s]  # h1
            for i in range(self.n_direct):
                first, second = o_direct + 2 * i, o_direct + 2 * i + 1
                power = work[0, 0, :n]
                np.power(w, i, out=power)
                if i % 4 in (2, 3):  # (jω)^i = −ω^i or −j ω^i
                    np.negative(power, out=power)
                if i % 2 == 0:  # D (jω)^i = Dr p + j Di p
                    re[first], im[first], re[second], im[second] = power, 0.0, 0.0, power
                else:  # D (jω)^i = −Di p + j Dr p
                    re[first], im[first], im[second] = 0.0, power, 0.0
                    np.negative(power, out=re[second])
            yield lo, b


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


def _modal_terms(
    sol: Eigensolution, force: FloatArray, output: FloatArray
) -> tuple[ComplexArray, ComplexArray, list[ComplexArray]]:
    """Poles λ (n_s,), residues R (n_out, n_s) and direct terms D_i (n_out,) of ``output @ p``."""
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
    return lam, residues, direct


def pole_residue(sol: Eigensolution, force: FloatArray, output: FloatArray) -> PoleResidue:
    """The pole-residue form of the output ``output @ p`` (output: (n_out, n_s)) for the load ``force``."""
    return PoleResidue.build(*_modal_terms(sol, force, output))


def _mount_force_modes(sol: Eigensolution, system: System) -> ComplexArray | None:
    """The mount forces' modal output rows (3 n_mounts, n_s), or None where they do not form a pure
    pole-residue sum.

    In mode r every coordinate, an element's internal ones included, moves as e^{λ_r t}, so the element
    carries F_j = K_j(λ_r) δ_{j,r} (δ_{j,r} = t_j · q_r its deflection in the mode): the element force of
    the response is Σ_r K_j(λ_r) R_{δ,r}/(s − λ_r) plus a direct part P₂ Σ_r λ_r R_{δ,r} from a mass-like
    s² term of K_j's polynomial part (Σ_r R_{δ,r} = 0: a displacement under a load without derivatives).
    Exact, then, for the methods whose forcing is the load alone (mechanical, tf) and elements without an
    s² term, where K_j(λ_r) is finite and K_j has no pole on the imaginary axis; the callers use the force
    kernel otherwise.
    """
    ext = sol.extended
    if len(ext.forcing) != 1:
        return None
    emap = axis_matrix(system)
    lam = sol.eigenvalues
    deflection = emap.vectors @ (ext.body_output @ sol.right)  # (n_el, n_s)
    stiffness = np.empty_like(deflection)
    for j, (_, _, element) in enumerate(system.elements()):
        tf = element.transfer_function()
        if tf is None or (tf.polynomial_part.size == 3 and tf.polynomial_part[0] != 0.0):
            return None
        poles = tf.poles()
        if np.any(np.abs(poles.real) <= PAIR_TOLERANCE * np.abs(poles)):
            # An undamped inner resonance: K_j(jω) is infinite on the axis, where the force kernel's
            # K_j δ_j names the frequency as undefined; keep that one behaviour for both paths.
            return None
        stiffness[j] = tf(lam)
    if not np.all(np.isfinite(stiffness)):
        return None
    per_mode = mount_forces(emap, (stiffness * deflection).T)  # (n_s, n_mounts, 3)
    return np.ascontiguousarray(per_mode.reshape(lam.size, -1).T)


def modal_response_and_forces(
    sol: Eigensolution, system: System, omega: FloatArray, force: FloatArray, block: int = MODAL_BLOCK
) -> tuple[ComplexArray, ComplexArray, bool] | None:
    """The CG response and the mount forces as one pole-residue form of n_q + 3 n_mounts outputs: one
    basis per block and one product (:func:`_mount_force_modes`); None where that form does not apply.

    Returns q (n_omega, n_q), the forces (n_omega, n_mounts, 3) and whether every value is finite.
    """
    rows = _mount_force_modes(sol, system)
    if rows is None:
        return None
    lam, residues, direct = _modal_terms(sol, force, sol.extended.body_output)
    weight = sol.left.T @ (sol.extended.forcing[0] @ force)  # (n_s,): one forcing order (checked above)
    form = PoleResidue.build(lam, np.vstack([residues, rows * weight[None, :]]), direct)
    n_q = residues.shape[0]
    (q, forces), finite = form.evaluate_groups(np.asarray(omega, dtype=float), (n_q, rows.shape[0]), block)
    return q, forces.reshape(forces.shape[0], -1, 3), finite


def response_and_forces(
    sol: Eigensolution, omega: FloatArray, force: FloatArray, forces: ForceKernel, block: int = MODAL_BLOCK
) -> tuple[ComplexArray, ComplexArray, bool, bool]:
    """The CG response and the mount forces in one pass of the kernel, every step on a block in cache.

    Per block of frequencies: one basis, one product for q (as :meth:`PoleResidue.evaluate`), and
    ``forces`` turns that block of q into its forces while it is in cache (:class:`ForceKernel`:
    [q; jω q; element forces] against the mounts' maps, one product without zeros).

    Returns
    -------
    q : ndarray, shape (n_omega, n_q) complex [m, rad per unit load]
    forces : ndarray, shape (n_omega, n_mounts, 3) complex [N]
        Both are views of (outputs, n_omega) arrays: each output's series is contiguous.
    q_finite, forces_finite : bool
    """
    form = pole_residue(sol, force, sol.extended.body_output)
    n_q = sol.extended.n_coordinates  # 6 per body, then the receivers' coordinates
    (coef_q,) = form.column_groups((n_q,))
    w_all = np.asarray(omega, dtype=float)
    q_t = np.empty((n_q, w_all.size), dtype=complex)
    forces_t = np.empty((3 * forces.n_mounts, w_all.size), dtype=complex)
    q_flat, f_flat = q_t.view(float), forces_t.view(float)
    ones = np.ones(2 * min(block, max(w_all.size, 1)))
    q_finite = forces_finite = True
    for lo, b in form.basis_blocks(w_all, block):
        hi = lo + b.shape[1] // 2
        target = q_flat[:, 2 * lo : 2 * hi]
        block_matmul_columns(coef_q, b, target)
        block_finite = _row_sums(target, ones)
        q_finite = q_finite and block_finite
        target = f_flat[:, 2 * lo : 2 * hi]
        # Forces of a finite q block are finite where every element stiffness is (ForceKernel).
        stiffness_finite = forces.forces_block(q_t[:, lo:hi], w_all[lo:hi], target)
        forces_finite = forces_finite and block_finite and stiffness_finite
    return q_t.T, forces_t.T.reshape(w_all.size, forces.n_mounts, 3), q_finite, forces_finite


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
