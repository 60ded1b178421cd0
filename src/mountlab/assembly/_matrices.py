"""Pure functions from a :class:`~mountlab.model.System` to matrices.

Method I: M and the complex dynamic stiffness D(ω) = Σ K_e(jω) t tᵀ over all elements, vectorised over ω.
Paper notes items 2-3: t = Tᵀ R e_a with T = [I, L] is the map from q to the deflection along axis a.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.assembly._bodies import assemble
from mountlab.model.body import skew_L
from mountlab.model.system import System

if TYPE_CHECKING:
    from mountlab.model._rational import RationalStiffness
    from mountlab.model.elements import Element

__all__ = [
    "FREQUENCY_BLOCK",
    "ElementMap",
    "ForceKernel",
    "ForceMaps",
    "StiffnessSplit",
    "axis_matrix",
    "block_matmul",
    "block_matmul_columns",
    "dynamic_stiffness_matrix",
    "element_stiffnesses",
    "force_maps",
    "general_stiffness_evaluator",
    "general_stiffnesses",
    "mass_matrix",
    "mount_forces",
    "point_displacements",
    "reference_stiffness_matrix",
    "stiffness_matrix",
    "stiffness_split",
    "transmitted_forces",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Frequencies per block in grid-wide computations: a block's temporaries stay in cache. OpenBLAS runs a
# matrix product on one thread while m·n·k <= 4 · 65536; the products here are thin, and extra threads
# only cost (a lot, on a shared machine), so block_matmul splits a block's product into row chunks that
# stay under that.
FREQUENCY_BLOCK = 4096
SINGLE_THREAD_PRODUCT = 4 * 65536
MIN_PRODUCT_ROWS = 128


def block_matmul(left: FloatArray, right: FloatArray, out: FloatArray) -> None:
    """out = left @ right in row chunks small enough for OpenBLAS to keep each on one thread."""
    rows = max(MIN_PRODUCT_ROWS, SINGLE_THREAD_PRODUCT // max(right.shape[0] * right.shape[1], 1))
    for lo in range(0, left.shape[0], rows):
        np.matmul(left[lo : lo + rows], right, out=out[lo : lo + rows])


def block_matmul_columns(left: FloatArray, right: FloatArray, out: FloatArray) -> None:
    """out = left @ right in column chunks small enough for OpenBLAS to keep each on one thread (for a
    short, wide ``right``: the transposed products of the modal kernel)."""
    cols = max(MIN_PRODUCT_ROWS, SINGLE_THREAD_PRODUCT // max(left.shape[0] * left.shape[1], 1))
    for lo in range(0, right.shape[1], cols):
        np.matmul(left, right[:, lo : lo + cols], out=out[:, lo : lo + cols])


@dataclass(frozen=True, eq=False)
class ElementMap:
    """All element axes of a system, stacked.

    Attributes
    ----------
    vectors : ndarray, shape (n_elements, 6)
        Row j maps q to the deflection of element j along its axis.
    directions : ndarray, shape (n_elements, 3)
        Unit axis of element j in global coordinates.
    mount_index : ndarray of int, shape (n_elements,)
    labels : tuple of str
        ``"<mount>.<axis>"`` per element.
    """

    vectors: FloatArray
    directions: FloatArray
    mount_index: NDArray[np.int_]
    labels: tuple[str, ...]


def axis_matrix(system: System) -> ElementMap:
    """Stack every element's axis vector (3 per mount), shape (n_elements, n_q)."""
    vectors = assemble(system).vectors
    directions = np.vstack([m.rotation.T for m in system.mounts])
    index = np.repeat(np.arange(len(system.mounts)), 3)
    labels = tuple(f"{m.name}.{a}" for m in system.mounts for a in ("u", "v", "w"))
    return ElementMap(vectors=vectors, directions=directions, mount_index=index, labels=labels)


def mass_matrix(system: System) -> FloatArray:
    """M, shape (n_q, n_q), block-diagonal (6 per body, then each receiver's diag(M_rb, I))."""
    return assemble(system).mass


def element_stiffnesses(system: System, omega: FloatArray) -> ComplexArray:
    """K_j(jω) of every element, shape (n_omega, n_elements) [N/m]."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    columns = [element.dynamic_stiffness(w) for _, _, element in system.elements()]
    return np.stack(columns, axis=-1)


def dynamic_stiffness_matrix(
    system: System, omega: FloatArray, *, element_k: ComplexArray | None = None
) -> ComplexArray:
    """K(ω) + jω C(ω), shape (n_omega, n_q, n_q): Σ_j K_j(jω) t_j t_jᵀ (Eq. 1), plus the receivers'
    K_r + jω C_r."""
    t = axis_matrix(system).vectors
    kj = element_stiffnesses(system, omega) if element_k is None else element_k
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    parts = assemble(system)
    structural = parts.structural_stiffness[None] + 1j * w[:, None, None] * parts.structural_damping[None]
    return np.asarray(np.einsum("ja,fj,jb->fab", t, kj, t, optimize=True) + structural, dtype=complex)


def _real_sum(system: System, kj: FloatArray) -> FloatArray:
    """Σ_j k_j t_j t_jᵀ for real element stiffnesses, symmetrised, plus the receivers' K_r."""
    t = axis_matrix(system).vectors
    k = np.einsum("ja,j,jb->ab", t, kj, t)
    return np.asarray(0.5 * (k + k.T) + assemble(system).structural_stiffness, dtype=float)


def stiffness_matrix(system: System, omega_ref: float = 0.0) -> FloatArray:
    """K = Σ Re K_j(jω_ref) t_j t_jᵀ, shape (6, 6) [N/m, N, N m]: the stiffness at a reference ω [rad/s]."""
    return _real_sum(system, element_stiffnesses(system, np.array([float(omega_ref)]))[0].real)


def reference_stiffness_matrix(system: System) -> FloatArray:
    """K from each element's representative stiffness (static value, or a table's lowest point)."""
    return _real_sum(system, np.array([element.reference_stiffness() for _, _, element in system.elements()]))


def _global_map(emap: ElementMap) -> FloatArray:
    """The block-diagonal real map (n_elements, 3 n_mounts) from element forces along their axes to the
    mounts' global force components."""
    n_el = emap.vectors.shape[0]
    to_global = np.zeros((n_el, n_el))
    for j in range(n_el):
        m = emap.mount_index[j]
        to_global[j, 3 * m : 3 * m + 3] = emap.directions[j]
    return to_global


def mount_forces(emap: ElementMap, element_forces: ComplexArray | FloatArray) -> ComplexArray:
    """Element forces along their axes, shape (..., n_elements), to each mount's global force (..., n_mounts, 3).

    A block-diagonal real map, applied to real and imaginary parts separately (a real matrix product
    is several times faster than a complex einsum over 100,000 frequencies).
    """
    n = emap.vectors.shape[0] // 3
    to_global = _global_map(emap)
    forces = np.asarray(element_forces)
    out = forces.real @ to_global
    if np.iscomplexobj(forces):
        out = out + 1j * (forces.imag @ to_global)
    return np.asarray(out.reshape(*forces.shape[:-1], n, 3))


def _interleaved(real_map: FloatArray) -> FloatArray:
    """A real map (a, b) as the map (2a, 2b) of complex vectors stored as interleaved (re, im) pairs."""
    return np.asarray(np.kron(real_map, np.eye(2)), dtype=float)


@dataclass(frozen=True, eq=False)
class StiffnessSplit:
    """The elements of a system split by how K_j(jω) is evaluated on a frequency grid.

    An element whose transfer function has no denominator (Kelvin-Voigt, or a polynomial transfer
    function) has K_j(jω) = k + jωc − ω²m exactly, so its share of K(ω) + jωC(ω) is three constant
    matrices; every other element is evaluated on the grid.

    Attributes
    ----------
    polynomial : ndarray of int, shape (n_poly,)
        Element indices (in ``system.elements()`` order) with K(s) = k + c s + m s².
    coefficients : ndarray, shape (n_poly, 3)
        [k, c, m] of each polynomial element [N/m, N s/m, kg].
    general : ndarray of int, shape (n_general,)
        The other elements.
    stiffness, damping, mass : ndarray, shape (n_q, n_q)
        Σ k t tᵀ, Σ c t tᵀ, Σ m t tᵀ over the polynomial elements; stiffness and damping also hold the
        receivers' constant K_r and C_r (modal viscous damping).
    """

    polynomial: NDArray[np.int_]
    coefficients: FloatArray
    general: NDArray[np.int_]
    stiffness: FloatArray
    damping: FloatArray
    mass: FloatArray


def stiffness_split(system: System) -> StiffnessSplit:
    """Split the elements into polynomial ones (constant matrices) and the rest."""
    t = axis_matrix(system).vectors
    poly: list[int] = []
    coefficients: list[FloatArray] = []
    general: list[int] = []
    for j, (_, _, element) in enumerate(system.elements()):
        tf = element.transfer_function()
        if tf is not None and tf.denominator_order == 0 and tf.num.size <= 3:
            descending = np.zeros(3)
            descending[3 - tf.num.size :] = tf.num / tf.den[0]
            poly.append(j)
            coefficients.append(descending[::-1].copy())  # [k, c, m]
        else:
            general.append(j)
    index = np.array(poly, dtype=int)
    coef = np.array(coefficients, dtype=float).reshape(-1, 3)
    tp = t[index]
    mats = [np.asarray(0.5 * (x + x.T)) for x in (tp.T @ (coef[:, i : i + 1] * tp) for i in range(3))]
    parts = assemble(system)
    return StiffnessSplit(
        polynomial=index,
        coefficients=coef,
        general=np.array(general, dtype=int),
        stiffness=mats[0] + parts.structural_stiffness,
        damping=mats[1] + parts.structural_damping,
        mass=mats[2],
    )


def general_stiffnesses(system: System, split: StiffnessSplit, omega: FloatArray) -> ComplexArray:
    """K_j(jω) of the non-polynomial elements only, shape (n_omega, n_general) [N/m]."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    elements = [element for _, _, element in system.elements()]
    if split.general.size == 0:
        return np.zeros((w.size, 0), dtype=complex)
    return np.stack([elements[j].dynamic_stiffness(w) for j in split.general], axis=-1).astype(complex)


@dataclass(frozen=True, eq=False)
class ForceMaps:
    """The mount forces F(ω) (n_mounts × 3, global axes) as linear maps of the CG response q(ω).

    F = Σ_k (jω)^k polynomial[k] q + Σ_g K_g(jω) (t_g q) ⊗ direction_g: the polynomial elements'
    share, K(s) = k + c s + m s², is three constant maps; each other element adds its own K_g(jω) times
    its deflection t_g q along its global axis.

    Attributes
    ----------
    polynomial : tuple of ndarray, shape (3 n_mounts, 6)
        Maps for the powers s^0, s^1, s^2 [N/m, N s/m, kg] (trailing all-zero maps left out).
    general : ndarray, shape (n_general, 6)
        Axis vectors t_g of the other elements.
    general_mount : ndarray of int, shape (n_general,)
    general_direction : ndarray, shape (n_general, 3)
        Unit global axis of each such element.
    """

    polynomial: tuple[FloatArray, ...]
    general: FloatArray
    general_mount: NDArray[np.int_]
    general_direction: FloatArray


def force_maps(system: System, split: StiffnessSplit | None = None) -> ForceMaps:
    """The maps from q to the mount forces (see :class:`ForceMaps`)."""
    emap = axis_matrix(system)
    split = stiffness_split(system) if split is None else split
    to_global = _global_map(emap)  # (n_el, 3 n_mounts)
    t = emap.vectors
    maps = [
        to_global[split.polynomial].T @ (split.coefficients[:, i : i + 1] * t[split.polynomial])
        for i in range(3)
    ]
    while len(maps) > 1 and not np.any(maps[-1]):
        maps.pop()
    return ForceMaps(
        polynomial=tuple(maps),
        general=t[split.general],
        general_mount=emap.mount_index[split.general],
        general_direction=emap.directions[split.general],
    )


def general_stiffness_evaluator(
    system: System, split: StiffnessSplit, block: int = FREQUENCY_BLOCK
) -> Callable[[FloatArray], ComplexArray]:
    """A function of a block of ω [rad/s] (at most ``block`` long) returning K_g(jω) of the
    non-polynomial elements, shape (n_block, n_general), in a buffer reused from call to call.

    For kernels that work block by block: the element's complex temporaries then stay in cache (about
    three times faster than :func:`general_stiffnesses` on a 10^5-point grid), and the values are the
    element's own.
    """
    elements = [element for _, _, element in system.elements()]
    general = [elements[j] for j in split.general]
    out = np.empty((block, len(general)), dtype=complex)

    def evaluate(omega: FloatArray) -> ComplexArray:
        values = out[: omega.size]
        for g, element in enumerate(general):
            values[:, g] = element.dynamic_stiffness(omega)
        return values

    return evaluate


def _even_odd(coefficients: FloatArray) -> tuple[FloatArray, FloatArray]:
    """A real polynomial a(s) (descending) at s = jω as a(jω) = e(ω²) + jω o(ω²): the coefficients
    (descending in ω²) of e and o, signs of j^k folded in."""
    ascending = np.asarray(coefficients, dtype=float)[::-1]
    even = np.array([ascending[k] * (-1.0) ** (k // 2) for k in range(0, ascending.size, 2)])
    odd = np.array([ascending[k] * (-1.0) ** (k // 2) for k in range(1, ascending.size, 2)])
    return even[::-1].copy(), (odd[::-1].copy() if odd.size else np.zeros(1))


def _horner(coefficients: FloatArray, x: FloatArray, out: FloatArray) -> FloatArray:
    """Σ c_i x^(n−i) (descending) into ``out``, real arithmetic without temporaries."""
    out.fill(coefficients[0])
    for c in coefficients[1:]:
        np.multiply(out, x, out=out)
        out += c
    return out


class _RationalOnGrid:
    """K(jω) = P(jω) + E(jω)/D(jω) of one rational element, on a block of ω in real arithmetic.

    The same decomposition the extended systems use (polynomial part plus strictly proper remainder; for
    the hydraulic mount it is its own formula k_r + k_M + c_r s − k_M²/(m_M s² + c_M s + k_M)); about
    five times faster than complex polynomial evaluation and division on the block (issue 10: mount
    forces on request within twice the CG response). A pole on the grid gives a non-finite value.
    """

    def __init__(self, tf: RationalStiffness, block: int) -> None:
        self._parts = [_even_odd(tf.polynomial_part), _even_odd(tf.remainder), _even_odd(tf.den)]
        self._proper = tf.denominator_order > 0 and bool(np.any(tf.remainder))
        self._buffers = np.empty((9, block))

    def __call__(self, omega: FloatArray, out: ComplexArray) -> None:
        n = omega.size
        w2, pe, po, ee, eo, de, do, den, tmp = (row[:n] for row in self._buffers)
        np.multiply(omega, omega, out=w2)
        (p_even, p_odd), (e_even, e_odd), (d_even, d_odd) = self._parts
        _horner(p_even, w2, pe)
        _horner(p_odd, w2, po)
        po *= omega
        if self._proper:
            _horner(e_even, w2, ee)
            _horner(e_odd, w2, eo)
            eo *= omega
            _horner(d_even, w2, de)
            _horner(d_odd, w2, do)
            do *= omega
            with np.errstate(divide="ignore", invalid="ignore"):
                np.multiply(de, de, out=den)
                np.multiply(do, do, out=tmp)
                den += tmp
                np.reciprocal(den, out=den)
                # (e_r + j e_i)/(d_r + j d_i) = ((e_r d_r + e_i d_i) + j (e_i d_r − e_r d_i)) / |d|²
                np.multiply(ee, de, out=tmp)
                tmp += eo * do
                tmp *= den
                pe += tmp
                np.multiply(eo, de, out=tmp)
                tmp -= ee * do
                tmp *= den
                po += tmp
        out.real = pe
        out.imag = po


class ForceKernel:
    """Mount forces from the CG response block by block, F = Σ_k (jω)^k A_k q + Σ_g K_g(jω) (t_g q) d_g.

    Built once per system (the maps of :class:`ForceMaps`, buffers for ``block`` frequencies); a
    block of q, (n_q, n) complex with any strides (n_q = 6 per body), gives its forces with one real product on the
    frequency-interleaved layout (columns alternate Re and Im of each frequency): rows [q; jω q;
    (jω)² q; element forces] against [A_0 | A_1 | A_2 | d_g], no zeros in it. K_g(jω) of the
    non-polynomial elements is evaluated on the block, in cache. A pole of K_g on the grid makes
    that frequency's forces non-finite (and nothing else).
    """

    def __init__(self, system: System, block: int = FREQUENCY_BLOCK) -> None:
        split = stiffness_split(system)
        maps = force_maps(system, split)
        self.block = block
        self.n_mounts = len(system.mounts)
        self.n_q = nq = maps.general.shape[1]  # coordinates: 6 per body
        self._powers = len(maps.polynomial)
        n_gen = maps.general.shape[0]
        to_mount = np.zeros((n_gen, self.n_mounts, 3))
        for g, (mount, direction) in enumerate(zip(maps.general_mount, maps.general_direction, strict=True)):
            to_mount[g, mount] = direction
        self._map = np.ascontiguousarray(
            np.hstack([*maps.polynomial, to_mount.reshape(n_gen, 3 * self.n_mounts).T])
        )
        self._general = np.ascontiguousarray(maps.general)  # (n_gen, n_q)
        elements = [element for _, _, element in system.elements()]
        self._evaluators: list[_RationalOnGrid | Element] = []
        for j in split.general:
            tf = elements[j].transfer_function()
            # Rational elements whose own formula is this decomposition (hydraulic) or num/den (tf); a
            # Maxwell chain keeps its sum of branches, better conditioned than the product polynomials.
            fast = tf is not None and elements[j].kind in ("hydraulic", "tf")
            self._evaluators.append(_RationalOnGrid(tf, block) if fast and tf is not None else elements[j])
        self._stiffness = np.empty((n_gen, block), dtype=complex)
        self._ones = np.ones(2 * block)  # row sums: a NaN or inf anywhere makes its row's sum non-finite
        self._rows = np.empty((nq * self._powers + n_gen, 2 * block))
        self._deflection = np.empty((n_gen, block), dtype=complex)
        self._minus_omega = np.empty(block)

    def forces_block(self, q: ComplexArray, omega: FloatArray, out: FloatArray) -> bool:
        """The forces of one block: q (n_q, n) complex, ω (n,) [rad/s], out (3 n_mounts, 2 n) real.

        Returns whether every element stiffness K_g(jω) of the block was finite: with a finite q the
        forces are then finite (sums of products of finite values far below the overflow bound), so a
        caller that checked q need not scan the forces."""
        n = omega.size
        rows = self._rows[:, : 2 * n]
        nq = self.n_q
        rows[:nq].view(complex)[...] = q
        if self._powers > 1:
            minus_omega = np.negative(omega, out=self._minus_omega[:n])
        for k in range(1, self._powers):  # (jω)^k q = jω (jω)^{k−1} q: (re, im) → (−ω im, ω re)
            previous, current = rows[nq * (k - 1) : nq * k], rows[nq * k : nq * k + nq]
            np.multiply(previous[:, 1::2], minus_omega, out=current[:, 0::2])
            np.multiply(previous[:, 0::2], omega, out=current[:, 1::2])
        if self._general.size:
            x = self._deflection[:, :n]
            np.matmul(self._general, rows[:nq], out=x.view(float))
            stiffness = self._stiffness[:, :n]
            for g, evaluate in enumerate(self._evaluators):
                if isinstance(evaluate, _RationalOnGrid):
                    evaluate(omega, stiffness[g])
                else:
                    stiffness[g] = evaluate.dynamic_stiffness(omega)
            with np.errstate(invalid="ignore", over="ignore"):  # [N] along each element's axis
                np.multiply(stiffness, x, out=rows[nq * self._powers :].view(complex))
            finite = bool(np.isfinite(stiffness.view(float) @ self._ones[: 2 * n]).all())
        else:
            finite = True
        with np.errstate(invalid="ignore"):
            block_matmul_columns(self._map, rows, out)
        return finite

    def forces(self, q: ComplexArray, omega: FloatArray) -> ComplexArray:
        """The forces for a whole grid, shape (n, n_mounts, 3) complex [N] (a view of a (3 n_mounts, n)
        array: each component's series is contiguous)."""
        w_all = np.asarray(omega, dtype=float)
        out = np.empty((3 * self.n_mounts, w_all.size), dtype=complex)
        flat = out.view(float)
        q_t = np.asarray(q).T
        for lo in range(0, w_all.size, self.block):
            w = w_all[lo : lo + self.block]
            self.forces_block(q_t[:, lo : lo + w.size], w, flat[:, 2 * lo : 2 * (lo + w.size)])
        return out.T.reshape(w_all.size, self.n_mounts, 3)


def transmitted_forces(
    system: System,
    omega: FloatArray,
    q: ComplexArray,
    general_k: ComplexArray | None = None,
    block: int = FREQUENCY_BLOCK,
) -> ComplexArray:
    """Force each mount transmits to the base, K_j(jω) (t_j q(ω)) mapped to global axes.

    Shape (n_omega, n_mounts, 3) complex [N]. A polynomial element's share is linear in q with constant
    maps, (A_k − ω² A_m + jω A_c) q, A_x = Gᵀ diag(x) T; the others' K_j(jω) come from ``general_k``
    (``general_stiffnesses``) when given. Per block of frequencies it is one real matrix product on
    interleaved (re, im) storage: [q, ω q, ω² q, K_g ⊙ T_g q] @ [A_k; A_c; −A_m; G_g].
    """
    emap = axis_matrix(system)
    split = stiffness_split(system)
    to_global = _global_map(emap)  # (n_el, 3 n_mounts)
    t = emap.vectors
    n_el, n_gen = t.shape[0], split.general.size
    width = 2 * t.shape[1]  # q as interleaved (re, im): 12 per body
    turn = np.array([[0.0, 1.0], [-1.0, 0.0]])  # (re, im) times j
    pieces = []
    for i, pairing in ((0, np.eye(2)), (1, turn), (2, -np.eye(2))):
        weights = split.coefficients[:, i]
        if i == 0 or np.any(weights):
            a = to_global[split.polynomial].T @ (weights[:, None] * t[split.polynomial])  # (3 n_mounts, n_q)
            pieces.append((i, np.kron(a.T, pairing)))
    to_defl = _interleaved(t[split.general].T)  # (2 n_q, 2 n_gen)
    maps = np.vstack([m for _, m in pieces] + [_interleaved(to_global[split.general])])
    powers = [i for i, _ in pieces]
    w_all = np.asarray(omega, dtype=float)
    kg = general_stiffnesses(system, split, w_all) if general_k is None else general_k
    qf = np.ascontiguousarray(q, dtype=complex).view(float)
    out = np.empty((w_all.size, n_el // 3, 3), dtype=complex)
    flat = out.reshape(w_all.size, n_el).view(float)
    terms = np.empty((min(block, max(w_all.size, 1)), maps.shape[0]))
    for lo in range(0, w_all.size, block):
        w = w_all[lo : lo + block]
        n = w.size
        x = terms[:n]
        qb = qf[lo : lo + n]
        for slot, power in enumerate(powers):
            target = x[:, width * slot : width * slot + width]
            if power == 0:
                target[...] = qb
            else:
                np.multiply(qb, (w**power)[:, None], out=target)
        if n_gen:
            general = x[:, width * len(powers) :]
            np.matmul(qb, to_defl, out=general)
            general.view(complex)[...] *= kg[lo : lo + n]
        block_matmul(x, maps, flat[lo : lo + n])
    return out


def point_displacements(
    points: Mapping[str, ArrayLike] | None, q: NDArray[Any]
) -> tuple[tuple[str, ...], NDArray[Any]]:
    """Displacements [I, L(r_p)] q of named body points (positions relative to the CG [m]).

    ``q`` has shape (n, 6) (frequencies or times); the result has shape (n, n_points, 3).
    """
    if not points:
        return (), np.zeros((q.shape[0], 0, 3), dtype=q.dtype)
    names = tuple(points)
    maps = np.vstack(
        [np.hstack([np.eye(3), skew_L(np.asarray(points[n], dtype=float).reshape(3))]) for n in names]
    )  # (3 n_points, 6)
    if np.iscomplexobj(q):
        # Complex q as interleaved (re, im) pairs: one real matrix product.
        flat = np.ascontiguousarray(q, dtype=complex).view(float) @ _interleaved(maps.T)
        return names, flat.view(complex).reshape(q.shape[0], len(names), 3)
    return names, np.asarray(q @ maps.T).reshape(q.shape[0], len(names), 3)
