"""Batched kernels: the matrices of a chunk of variants as stacked arrays, and their eigensolutions.

Two ways to assemble a chunk, both giving stacks of the same shapes:

* **stacked** (Methods III and II in the remainder form, and real modes, for parameters that scale elements, move mounts or change the
  body's mass and inertia): the element axis vectors t_j = [d_j, r_m × d_j] (paper notes item 2) and the
  extended matrices M_e, C_e, K_e (Eqs. 27-28) are built for the whole chunk with array arithmetic, no
  Python loop over variants;
* **per variant** (every other method or parameter): each variant is a new ``System``
  (``dataclasses.replace``) assembled by :func:`mountlab.assembly.extended_system`, then stacked.

The eigenproblems are then solved together with numpy's stacked LAPACK calls: for Methods II/III
C = −A⁻¹B, ``numpy.linalg.eig`` over the stack, adjoint vectors V = A⁻ᵀ (U⁻¹)ᵀ (so Vᵀ A U = I, also within
clusters, as :func:`mountlab.analysis._complex.eigensolution` does); for real modes Cholesky of M and
``numpy.linalg.eigh``. Every variant is independent of the others in the stack, so the results do not
depend on how the variants are chunked.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from mountlab.assembly import extended_system, mass_matrix, stiffness_matrix
from mountlab.design._batched_tf import TfTerm, remainder_stack, tf_terms
from mountlab.design._variants import apply_values
from mountlab.errors import NumericalError
from mountlab.model.study_spec import Parameter
from mountlab.model.system import System

__all__ = [
    "STACKED_METHODS",
    "STACKED_TARGETS",
    "AssemblyPlan",
    "Stack",
    "assemble",
    "assembly_plan",
    "solve",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

STACKED_METHODS = ("mechanical", "tf", "real")
STACKED_TARGETS = frozenset({"element", "position", "mass", "inertia"})
_INERTIA = {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


@dataclass(frozen=True, eq=False)
class AssemblyPlan:
    """What a chunk's assembly needs, built once per study from the nominal system (picklable).

    Attributes
    ----------
    system : System
        The nominal system.
    method : str
    reference_omega : float [rad/s]
        Real modes: the frequency of the mount stiffness.
    parameters : tuple of Parameter
    stacked : bool
        True: array assembly; False: one ``System`` per variant.
    n_states : int
        Size of the state vector (Methods II/III) or of the kept body dofs (real).
    body_rows, velocity_rows : ndarray of int
        State rows of the kept body displacements and velocities.
    basis : ndarray, shape (6, n_body)
    directions, positions : ndarray, shape (n_elements, 3), (n_mounts, 3)
        Element axes and mount positions of the nominal system [m].
    element_mount : ndarray of int, shape (n_elements,)
    local : tuple of ndarray, shape (n_elements, 3, n_local, n_local)
        Method III: each element's (mass, damping, stiffness) on [x, z_1 ...], zero padded.
    internal : tuple of ndarray of int
        Method III: extended coordinates of each element's internal dofs.
    real_k : ndarray, shape (n_elements,)
        Real modes: Re K_j(jω_ref) [N/m].
    n_second : int
        Method III: size of M_e.
    massless : ndarray of int
        Method III: massless internal coordinates (first-order rows).
    """

    system: System
    method: str
    reference_omega: float
    parameters: tuple[Parameter, ...]
    stacked: bool
    n_states: int
    body_rows: NDArray[np.int_]
    velocity_rows: NDArray[np.int_]
    basis: FloatArray
    directions: FloatArray
    positions: FloatArray
    element_mount: NDArray[np.int_]
    local: FloatArray
    internal: tuple[NDArray[np.int_], ...]
    real_k: FloatArray
    n_second: int
    massless: NDArray[np.int_]
    tf: tuple[TfTerm, ...] = ()


@dataclass(frozen=True, eq=False)
class Stack:
    """The assembled chunk.

    Attributes
    ----------
    forcing : ndarray, shape (n, n_orders, n_s)
        g(ω) = Σ_i (jω)^i forcing[:, i] for the file's excitation (Methods II/III).
    mass : ndarray, shape (n, 6, 6)
        Each variant's body mass matrix.
    pencil : (ndarray, ndarray), shape (n, n_s, n_s) each, or None
        A and B (Methods II/III; real modes: K and M over the kept dofs), or None when built from
        ``second_order``.
    second_order : (ndarray, ndarray, ndarray), shape (n, n_second, n_second) each, or None
        Method III without massless coordinates: M_e, C_e, K_e, which its solver uses directly; A and B
        (Eq. 30) are then built only if asked for.
    a, b : ndarray, shape (n, n_s, n_s)
        The pencil (properties).
    """

    forcing: FloatArray
    mass: FloatArray
    pencil: tuple[FloatArray, FloatArray] | None = None
    second_order: tuple[FloatArray, FloatArray, FloatArray] | None = None

    @cached_property
    def _pencil(self) -> tuple[FloatArray, FloatArray]:
        if self.pencil is not None:
            return self.pencil
        assert self.second_order is not None
        return _symmetric_state_space(*self.second_order)

    @property
    def a(self) -> FloatArray:
        return self._pencil[0]

    @property
    def b(self) -> FloatArray:
        return self._pencil[1]


def assembly_plan(
    system: System, method: str, parameters: tuple[Parameter, ...], reference_frequency_hz: float = 0.0
) -> AssemblyPlan:
    """Prepare the assembly of ``method`` for variants of ``system`` under ``parameters``."""
    kinds = {t.kind for p in parameters for t in p.targets}
    stacked = method in STACKED_METHODS and kinds <= STACKED_TARGETS
    elements = system.elements()
    n_el = len(elements)
    directions = np.vstack([m.rotation.T for m in system.mounts])
    positions = np.array([m.position for m in system.mounts], dtype=float).reshape(-1, 3)
    element_mount = np.repeat(np.arange(len(system.mounts)), 3)
    basis = system.body_basis
    nb = basis.shape[1]
    omega_ref = 2.0 * np.pi * reference_frequency_hz
    local = np.zeros((n_el, 3, 1, 1))
    internal: list[NDArray[np.int_]] = []
    real_k = np.zeros(n_el)
    n_second, massless = nb, np.zeros(0, dtype=int)
    if method == "real":
        n_states = nb
        body_rows = velocity_rows = np.arange(nb)
        real_k = np.array([e.dynamic_stiffness(np.array([omega_ref]))[0].real for _, _, e in elements])
    else:
        ext = extended_system(system, method)
        n_states = ext.n_states
        body_rows = ext.body_rows
        velocity_rows = body_rows - ext.n_second_order
        if method == "mechanical":
            models = [e.mechanical_model() for _, _, e in elements]
            size = 1 + max(mm.n_internal for mm in models if mm is not None)
            local = np.zeros((n_el, 3, size, size))
            offset = nb
            for j, mm in enumerate(models):
                assert mm is not None
                k = 1 + mm.n_internal
                for i, mat in enumerate((mm.mass, mm.damping, mm.stiffness)):
                    local[j, i, :k, :k] = mat
                internal.append(np.arange(offset, offset + mm.n_internal))
                offset += mm.n_internal
            n_second = offset
            m_nominal = _mechanical_matrices(
                local,
                internal,
                n_second,
                _axis_vectors(directions, positions[element_mount], basis)[None],
                np.ones((1, n_el)),
                (basis.T @ mass_matrix(system) @ basis)[None],
            )[0][0]
            massless = np.flatnonzero(~np.any(m_nominal[nb:] != 0, axis=1)) + nb
    return AssemblyPlan(
        system=system,
        method=method,
        reference_omega=omega_ref,
        parameters=parameters,
        stacked=stacked,
        n_states=int(n_states),
        body_rows=np.asarray(body_rows, dtype=int),
        velocity_rows=np.asarray(velocity_rows, dtype=int),
        basis=basis,
        directions=directions,
        positions=positions,
        element_mount=element_mount,
        local=local,
        internal=tuple(internal),
        real_k=real_k,
        n_second=n_second,
        massless=massless,
        tf=tf_terms(system) if method == "tf" and stacked else (),
    )


def _axis_vectors(directions: FloatArray, positions: FloatArray, basis: FloatArray) -> FloatArray:
    """t_j = [d_j, r_j × d_j] reduced to the kept dofs, shape (n, n_el, n_body): dᵀ L(r) = r × d."""
    d = np.broadcast_to(directions, positions.shape)
    t = np.concatenate([d, np.cross(positions, d)], axis=-1)
    return np.asarray(t @ basis, dtype=float)


def _chunk_inputs(
    plan: AssemblyPlan, values: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Per variant: element factors (n, n_el), mount positions (n, n_mounts, 3), mass (n,), inertia (n, 3, 3)."""
    return stacked_inputs(plan.system, plan.parameters, plan.positions, values)


def stacked_inputs(
    system: System, parameters: tuple[Parameter, ...], positions: FloatArray, values: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The element factors (n, 3 n_mounts), mount positions (n, n_mounts, 3; nominal ``positions``), body
    masses (n,) and inertias (n, 3, 3) of the variants ``values`` under parameters of the stacked kinds
    (element scales, positions, mass, inertia)."""
    n = values.shape[0]
    factors = np.ones((n, 3 * positions.shape[0]))
    positions = np.broadcast_to(positions, (n, *positions.shape)).copy()
    mass = np.full(n, system.body.mass)
    inertia = np.broadcast_to(system.body.inertia, (n, 3, 3)).copy()
    for p, x in zip(parameters, values.T, strict=True):
        scale = p.kind == "scale"
        for t in p.targets:
            if t.kind == "element":
                factors[:, 3 * t.mount + t.axis] *= x
            elif t.kind == "position":
                column = positions[:, t.mount, t.axis]
                positions[:, t.mount, t.axis] = column * x if scale else column + x
            elif t.kind == "mass":
                mass = mass * x if scale else mass + x
            else:
                i, j = _INERTIA[t.name]
                inertia[:, i, j] = inertia[:, i, j] * x if scale else inertia[:, i, j] + x
                inertia[:, j, i] = inertia[:, i, j]
    return factors, positions, mass, inertia


def _body_mass(mass: FloatArray, inertia: FloatArray) -> FloatArray:
    m = np.zeros((mass.size, 6, 6))
    for i in range(3):
        m[:, i, i] = mass
    m[:, 3:, 3:] = inertia
    return m


def _mechanical_matrices(
    local: FloatArray,
    internal: list[NDArray[np.int_]] | tuple[NDArray[np.int_], ...],
    n_second: int,
    t: FloatArray,
    factors: FloatArray,
    body_mass: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """M_e, C_e, K_e of Method III for a stack (Eqs. 27-28), each shape (n, n_second, n_second)."""
    n, n_el, nb = t.shape
    mats = [np.zeros((n, n_second, n_second)) for _ in range(3)]
    mats[0][:, :nb, :nb] = body_mass
    for i, target in enumerate(mats):
        # Body block Σ_j f_j k_j t_j t_jᵀ as one stacked product (tᵀ diag(f k) t).
        weights = factors * local[:, i, 0, 0]  # (n, n_el)
        if np.any(weights):
            target[:, :nb, :nb] += np.matmul(np.swapaxes(t * weights[:, :, None], 1, 2), t)
    for j in range(n_el):
        idx = internal[j]
        ni = idx.size
        if not ni:
            continue
        f = factors[:, j]
        for i, target in enumerate(mats):
            block = local[j, i]
            coupling = f[:, None, None] * t[:, j, :, None] * block[0, 1 : 1 + ni][None, None, :]
            target[:, :nb, idx] += coupling
            target[:, idx, :nb] += np.swapaxes(coupling, 1, 2)
            target[:, idx[:, None], idx[None, :]] += f[:, None, None] * block[1 : 1 + ni, 1 : 1 + ni]
    m, c, k = (0.5 * (x + np.swapaxes(x, 1, 2)) for x in mats)
    return m, c, k


def _symmetric_state_space(m: FloatArray, c: FloatArray, k: FloatArray) -> tuple[FloatArray, FloatArray]:
    """A = diag(M, −K), B = [[C, K], [K, 0]] (Eq. 30)."""
    n, size = m.shape[0], m.shape[1]
    ns = 2 * size
    a = np.zeros((n, ns, ns))
    b = np.zeros((n, ns, ns))
    a[:, :size, :size] = m
    a[:, size:, size:] = -k
    b[:, :size, :size] = c
    b[:, :size, size:] = k
    b[:, size:, :size] = k
    return a, b


def _state_space(
    plan: AssemblyPlan, m: FloatArray, c: FloatArray, k: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """A, B of Eq. 30 (or of the massless form, see ``assembly._extended._mechanical_massless``)."""
    n, size = m.shape[0], m.shape[1]
    if plan.massless.size == 0:
        return _symmetric_state_space(m, c, k)
    light = plan.massless
    heavy = np.setdiff1d(np.arange(size), light)
    n2, n1 = heavy.size, light.size
    ns = 2 * n2 + n1

    def part(x: FloatArray, rows: NDArray[np.int_], cols: NDArray[np.int_]) -> FloatArray:
        return x[:, rows[:, None], cols[None, :]]

    a = np.zeros((n, ns, ns))
    b = np.zeros((n, ns, ns))
    a[:, :n2, :n2] = part(m, heavy, heavy)
    a[:, :n2, 2 * n2 :] = part(c, heavy, light)
    a[:, n2 : 2 * n2, n2 : 2 * n2] = np.eye(n2)
    a[:, 2 * n2 :, 2 * n2 :] = part(c, light, light)
    b[:, :n2, :n2] = part(c, heavy, heavy)
    b[:, :n2, n2 : 2 * n2] = part(k, heavy, heavy)
    b[:, :n2, 2 * n2 :] = part(k, heavy, light)
    b[:, n2 : 2 * n2, :n2] = -np.eye(n2)
    b[:, 2 * n2 :, :n2] = part(c, light, heavy)
    b[:, 2 * n2 :, n2 : 2 * n2] = part(k, light, heavy)
    b[:, 2 * n2 :, 2 * n2 :] = part(k, light, light)
    return a, b


def assemble(plan: AssemblyPlan, values: FloatArray) -> Stack:
    """The stacked matrices of the variants with parameter values ``values``, shape (n, n_parameters)."""
    values = np.asarray(values, dtype=float).reshape(-1, len(plan.parameters))
    if not plan.stacked:
        return _assemble_each(plan, values)
    factors, positions, mass, inertia = _chunk_inputs(plan, values)
    body = _body_mass(mass, inertia)
    basis = plan.basis
    t = _axis_vectors(plan.directions, positions[:, plan.element_mount], basis)
    reduced_mass = basis.T @ body @ basis
    load = plan.system.excitation.generalized @ basis
    n = values.shape[0]
    if plan.method == "real":
        weights = factors * plan.real_k
        k = np.einsum("nj,nja,njb->nab", weights, t, t)
        k = 0.5 * (k + np.swapaxes(k, 1, 2))
        return Stack(forcing=np.zeros((n, 1, basis.shape[1])), mass=body, pencil=(k, reduced_mass))
    if plan.method == "tf":
        a, b = remainder_stack(plan.tf, t, factors, reduced_mass)
        forcing = np.zeros((n, 1, a.shape[1]))
        forcing[:, 0, : basis.shape[1]] = load
        return Stack(forcing=forcing, mass=body, pencil=(a, b))
    m, c, kk = _mechanical_matrices(plan.local, plan.internal, plan.n_second, t, factors, reduced_mass)
    forcing = np.zeros((n, 1, plan.n_states))
    forcing[:, 0, : basis.shape[1]] = load
    if plan.massless.size == 0:
        return Stack(forcing=forcing, mass=body, second_order=(m, c, kk))
    return Stack(forcing=forcing, mass=body, pencil=_state_space(plan, m, c, kk))


def _assemble_each(plan: AssemblyPlan, values: FloatArray) -> Stack:
    n, ns = values.shape[0], plan.n_states
    a = np.empty((n, ns, ns))
    b = np.empty((n, ns, ns))
    body = np.empty((n, 6, 6))
    forcing: FloatArray | None = None
    for i in range(n):
        variant = apply_values(plan.system, plan.parameters, values[i])
        body[i] = mass_matrix(variant)
        keep = variant.dof_indices
        if plan.method == "real":
            k = stiffness_matrix(variant, plan.reference_omega)
            a[i] = k[np.ix_(keep, keep)]
            b[i] = body[i][np.ix_(keep, keep)]
            continue
        ext = extended_system(variant, plan.method)
        if ext.n_states != ns:
            raise NumericalError(
                f"variant {i} of the chunk has {ext.n_states} states, the nominal system {ns}: a parameter "
                "changed the structure of the extended system (a mass or damping reached zero?)"
            )
        a[i], b[i] = ext.A, ext.B
        f = variant.excitation.generalized
        orders = np.stack([g @ f for g in ext.forcing])
        if forcing is None:
            forcing = np.zeros((n, orders.shape[0], ns))
        forcing[i] = orders
    if forcing is None:
        forcing = np.zeros((n, 1, ns))
    return Stack(forcing=forcing, mass=body, pencil=(a, b))


@dataclass(frozen=True, eq=False)
class Solution:
    """Eigensolutions of a stack.

    Attributes
    ----------
    eigenvalues : ndarray, shape (n, n_s) complex [rad/s]
        Real modes: ω_r (real, ascending).
    right : ndarray, shape (n, n_s, n_s) complex
        Columns U_r (real modes: mass-normalised φ over the kept dofs).
    left : ndarray, shape (n, n_s, n_s) complex or None
        Columns V_r with Vᵀ A U = I (Methods II/III).
    """

    eigenvalues: ComplexArray
    right: ComplexArray
    left: ComplexArray | None


def solve(plan: AssemblyPlan, stack: Stack, *, left: bool = True) -> Solution:
    """Solve every eigenproblem of the stack (``left=False``: Method III may skip the adjoint vectors).

    Raises
    ------
    NumericalError
        A singular A (or M), or eigenvalues that are not finite, naming the chunk-relative variant.
    """
    if plan.method == "real":
        try:
            lower = np.linalg.cholesky(stack.b)
        except np.linalg.LinAlgError:
            raise NumericalError(
                "a variant's mass matrix is not positive definite; check mass and inertia"
            ) from None
        inv = np.linalg.inv(lower)
        kt = inv @ stack.a @ np.swapaxes(inv, 1, 2)
        values, w = np.linalg.eigh(0.5 * (kt + np.swapaxes(kt, 1, 2)))
        omega = np.sqrt(np.clip(values, 0.0, None))
        return Solution(
            eigenvalues=omega.astype(complex), right=(np.swapaxes(inv, 1, 2) @ w).astype(complex), left=None
        )
    if plan.method == "mechanical" and plan.massless.size == 0:
        return _solve_symmetric(plan, stack, left=left)
    try:
        a_inv = np.linalg.inv(stack.a)
    except np.linalg.LinAlgError:
        a_inv = np.full_like(stack.a, np.nan)
    # 1-norm condition number from the inverse that is needed anyway (an SVD per variant costs as much
    # as the eigensolution); the same bound as mountlab.modes, 1/eps.
    cond = np.linalg.norm(stack.a, 1, axis=(1, 2)) * np.linalg.norm(a_inv, 1, axis=(1, 2))
    bad = np.flatnonzero(~(cond <= 1.0 / np.finfo(float).eps))
    if bad.size:
        raise NumericalError(
            f"variant {int(bad[0])} of the chunk: the extended system's A matrix is singular (a massless "
            "internal coordinate or a zero stiffness); modal analysis is not possible"
        )
    values, vr = np.linalg.eig(-(a_inv @ stack.b))
    if not np.all(np.isfinite(values)):
        bad = np.flatnonzero(~np.all(np.isfinite(values), axis=1))
        raise NumericalError(f"variant {int(bad[0])} of the chunk: eigenvalues are not finite")
    u = vr / np.linalg.norm(vr, axis=1, keepdims=True)
    w_inv = np.linalg.inv(u)
    v = np.swapaxes(a_inv, 1, 2) @ np.swapaxes(w_inv, 1, 2)
    return Solution(
        eigenvalues=np.asarray(values, dtype=complex),
        right=np.asarray(u, dtype=complex),
        left=np.asarray(v, dtype=complex),
    )


def _inverse(x: FloatArray, what: str) -> FloatArray:
    """x⁻¹ of a stack, refusing matrices with a 1-norm condition number above 1/eps (as mountlab.modes)."""
    try:
        inv = np.linalg.inv(x)
    except np.linalg.LinAlgError:
        inv = np.full_like(x, np.nan)
    cond = np.linalg.norm(x, 1, axis=(1, 2)) * np.linalg.norm(inv, 1, axis=(1, 2))
    bad = np.flatnonzero(~(cond <= 1.0 / np.finfo(float).eps))
    if bad.size:
        raise NumericalError(
            f"variant {int(bad[0])} of the chunk: {what} is singular, so the extended system's A matrix is; "
            "modal analysis is not possible"
        )
    return np.asarray(inv, dtype=float)


def _solve_symmetric(plan: AssemblyPlan, stack: Stack, *, left: bool = True) -> Solution:
    """Method III with A = diag(M_e, −K_e), B = [[C_e, K_e], [K_e, 0]] (symmetric).

    −A⁻¹B = [[−M⁻¹C, −M⁻¹K], [I, 0]] needs only M_e⁻¹. The pencil is symmetric, so the adjoint vectors are
    the right ones, V_r = U_r / (U_rᵀ A U_r) (Vᵀ A U = I for distinct eigenvalues); a variant with
    eigenvalues closer than ``CLUSTER_TOLERANCE`` takes V = A⁻ᵀ (U⁻¹)ᵀ instead, as mountlab.modes does.
    ``left=False`` returns no adjoint vectors (for outputs that use only U: frequencies, KE, MAC).
    """
    from mountlab.analysis._complex import CLUSTER_TOLERANCE

    size = plan.n_second
    if stack.second_order is not None:
        m, c, k = stack.second_order
    else:
        m, k, c = stack.a[:, :size, :size], -stack.a[:, size:, size:], stack.b[:, :size, :size]
    m_inv = _inverse(m, "the extended mass matrix M_e")
    _inverse(k, "the extended stiffness matrix K_e")
    n = m.shape[0]
    system = np.zeros((n, 2 * size, 2 * size))
    np.matmul(m_inv, np.concatenate([c, k], axis=2), out=system[:, :size, :])
    np.negative(system[:, :size, :], out=system[:, :size, :])
    system[:, size:, :size] = np.eye(size)
    values, vr = np.linalg.eig(system)
    if not np.all(np.isfinite(values)):
        bad = np.flatnonzero(~np.all(np.isfinite(values), axis=1))
        raise NumericalError(f"variant {int(bad[0])} of the chunk: eigenvalues are not finite")
    u = np.asarray(vr, dtype=complex)  # LAPACK's vectors have unit 2-norm already
    if not left:
        return Solution(eigenvalues=np.asarray(values, dtype=complex), right=u, left=None)
    au = np.concatenate([m @ u[:, :size], -(k @ u[:, size:])], axis=1)
    v = u / np.sum(u * au, axis=1, keepdims=True)
    # Two eigenvalues within the tolerance have |λ| within it too. Among the eigenvalues with Im λ >= 0
    # (one of each conjugate pair) look at neighbours in |λ|, and at pairs λ, λ̄ closer than the
    # tolerance (nearly real); the few candidates are checked in full, as mountlab.modes does.
    upper = values.imag >= 0
    magnitude = np.sort(np.where(upper, np.abs(values), np.inf), axis=1)
    tol = CLUSTER_TOLERANCE * np.max(np.abs(values), axis=1, keepdims=True)
    with np.errstate(invalid="ignore"):
        near = np.any(np.diff(magnitude, axis=1) <= tol, axis=1)
    near |= np.any(upper & (values.imag > 0) & (2.0 * values.imag <= tol), axis=1)
    candidates = np.flatnonzero(near)
    full = [
        np.count_nonzero(np.abs(values[i][:, None] - values[i][None, :]) <= tol[i, 0]) for i in candidates
    ]
    clustered = candidates[np.array(full, dtype=int) > values.shape[1]] if candidates.size else candidates
    if clustered.size:
        a_inv = np.linalg.inv(stack.a[clustered])
        v[clustered] = np.swapaxes(a_inv, 1, 2) @ np.swapaxes(np.linalg.inv(u[clustered]), 1, 2)
    return Solution(eigenvalues=np.asarray(values, dtype=complex), right=u, left=v)
