"""Extended systems for Methods II and III (pure functions from a System to matrices).

Method III (Sec. 4): every element with an analogous mechanical model contributes its internal dofs;
M_Me, C_Me, K_Me are symmetric (Eqs. 27-28).

Method II (Sec. 3), two exact second-order forms (paper notes, item 20):

* ``"tf"`` (remainder form, default): K(s) = P(s) + E(s)/D(s) with deg P <= 2. P(s) is an ordinary
  element along the axis; the strictly proper part gets a force coordinate r with D(d/dt) r = E(d/dt) x
  when D is of order 2, or a first-order (controllable canonical) realisation of order n for any other
  denominator order n >= 1. No forcing on the extra coordinates.
* ``"tf-paper"`` (the paper's form, Eqs. 20-22): r is the total axial force, D r = N x with N of order up
  to 4; x'', x''' and x'''' are removed with the body equation, which brings the forcing σ_fd (f, ḟ, f̈).

State space (Eqs. 29-31, paper notes item 8): p = [q̇_e; q_e; w], A = [[M_e, 0, 0], [0, −K_e, 0],
[0, 0, I]], B = [[C_e, K_e, B_qw], [K_e, 0, 0], [0, B_wq, −F]], A ṗ + B p = g = Σ_i G_i f^(i).

Force coordinates are scaled, r = κ r̃ with κ the element's static stiffness |E(0)/D(0)| (or |N(0)/D(0)|):
unscaled, the r rows carry k_M² ≈ 2e11 against 1 and the eigenvectors lose six digits. Results are
reported in physical units (``internal_scale``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from mountlab.assembly._bodies import assemble
from mountlab.assembly._matrices import axis_matrix, mass_matrix
from mountlab.errors import MethodError
from mountlab.model.elements import Element
from mountlab.model.system import System

__all__ = [
    "EXTENDED_METHODS",
    "METHOD_ALIASES",
    "ExtendedMethod",
    "ExtendedSystem",
    "extended_system",
    "methods_supported",
    "supported_methods",
]

FloatArray = NDArray[np.float64]

ExtendedMethod = Literal["mechanical", "tf", "tf-paper"]
EXTENDED_METHODS: tuple[str, ...] = ("mechanical", "tf", "tf-paper")
METHOD_ALIASES: dict[str, str] = {"III": "mechanical", "II": "tf", "II-paper": "tf-paper", "I": "direct"}


@dataclass(frozen=True, eq=False)
class ExtendedSystem:
    """An extended linear system M_e q̈_e + C_e q̇_e + K_e q_e (+ first-order states) = f_e.

    Attributes
    ----------
    method : str
    mass, damping, stiffness : ndarray, shape (n_e, n_e)
        M_e, C_e, K_e over q_e = [q (n_body kept dofs); extra second-order coordinates] (scaled).
    A, B : ndarray, shape (n_s, n_s)
        State-space pencil, n_s = 2 n_e + n_w.
    forcing : tuple of ndarray, shape (n_s, n_q)
        g(t) = Σ_i forcing[i] @ f^(i)(t); length 1 except for ``"tf-paper"`` (σ_fd holds ḟ, f̈).
    internal_labels : tuple of str
        One per extra coordinate (second-order ones first, then first-order states).
    internal_scale : ndarray, shape (n_internal,)
        Physical value = scale × scaled coordinate ([m] for x_M, [N] for forces, [-] for w).
    n_first_order : int
    body_basis : ndarray, shape (n_q, n_body)
        Selection of the kept body dofs: q = body_basis @ p[body_rows]; n_q = 6 per body, then every
        receiver coordinate (all kept: a receiver's modal coordinates count as body dofs here).
    """

    method: str
    mass: FloatArray
    damping: FloatArray
    stiffness: FloatArray
    A: FloatArray
    B: FloatArray
    forcing: tuple[FloatArray, ...]
    internal_labels: tuple[str, ...]
    internal_scale: FloatArray
    n_first_order: int
    body_basis: FloatArray

    @property
    def n_body(self) -> int:
        """Number of kept body dofs (6 per body unless the system restricts ``dofs``)."""
        return int(self.body_basis.shape[1])

    @property
    def n_coordinates(self) -> int:
        """n_q: the bodies' coordinates, 6 per body (kept or not)."""
        return int(self.body_basis.shape[0])

    @property
    def n_second_order(self) -> int:
        return int(self.mass.shape[0])

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    @property
    def body_rows(self) -> NDArray[np.int_]:
        """State indices of the kept body displacements (n_body,); q = body_basis @ p[body_rows]."""
        return np.arange(self.n_second_order, self.n_second_order + self.n_body)

    @property
    def body_output(self) -> FloatArray:
        """C_q, shape (n_q, n_s): the body displacements q = C_q p (zeros for dropped dofs)."""
        out = np.zeros((self.n_coordinates, self.n_states))
        out[:, self.body_rows] = self.body_basis
        return out

    @property
    def velocity_output(self) -> FloatArray:
        """C_v, shape (n_q, n_s): the body velocities q̇ = C_v p."""
        out = np.zeros((self.n_coordinates, self.n_states))
        out[:, self.body_rows - self.n_second_order] = self.body_basis
        return out

    @property
    def internal_rows(self) -> NDArray[np.int_]:
        """State indices of the extra coordinates (displacement level), then the first-order states."""
        n = self.n_second_order
        nb = self.n_body
        return np.concatenate([np.arange(n + nb, 2 * n), np.arange(2 * n, 2 * n + self.n_first_order)])


def supported_methods(element: Element) -> tuple[str, ...]:
    """The analysis methods an element can serve (Method I always)."""
    methods = ["direct"]
    if element.mechanical_model() is not None:
        methods.append("mechanical")
    tf = element.transfer_function()
    if tf is not None:
        methods.append("tf")
        if tf.denominator_order in (0, 2) and tf.numerator_order <= 4:
            methods.append("tf-paper")
    return tuple(methods)


def methods_supported(system: System) -> tuple[str, ...]:
    """Methods that every element of the system supports, richest first after ``direct``."""
    common = set(EXTENDED_METHODS) | {"direct"}
    for _, _, element in system.elements():
        common &= set(supported_methods(element))
    return tuple(m for m in ("direct", "mechanical", "tf", "tf-paper") if m in common)


def _refuse(system: System, method: str) -> None:
    for mount, axis, element in system.elements():
        ok = supported_methods(element)
        if method not in ok:
            why = {
                "mechanical": "has no analogous mechanical model",
                "tf": "has no rational transfer function",
                "tf-paper": "does not fit the paper's form (a denominator of order 2 and numerator order <= 4)",
            }[method]
            raise MethodError(
                f"mount {mount.name!r} axis {axis}: the {element.kind} element {why}, so method {method!r} "
                f"cannot be used; methods that work for this element: {', '.join(ok)}"
                + (
                    "; fit a rational or mechanical model to make it usable in Methods II and III"
                    if element.kind in ("table", "hysteretic")
                    else ""
                )
            )


def extended_system(system: System, method: ExtendedMethod | str) -> ExtendedSystem:
    """Assemble the extended system of ``method`` (``"mechanical"``, ``"tf"``, ``"tf-paper"`` or aliases)."""
    name = METHOD_ALIASES.get(method, method)
    if name not in EXTENDED_METHODS:
        raise MethodError(f"unknown method {method!r}; use one of {', '.join(EXTENDED_METHODS)}")
    _refuse(system, name)
    if name == "mechanical":
        ext = _mechanical(system)
    elif name == "tf":
        ext = _remainder(system)
    else:
        ext = _paper(system)
    return ext if system.geometric_stiffness is None else _with_preload(ext, system)


def _with_preload(ext: ExtendedSystem, system: System) -> ExtendedSystem:
    """``ext`` with the system's geometric (preload) stiffness Sᵀ K_g S added to the body block of K_e.

    K_g is asymmetric in general; the state-space pencil (λA + B) and its right/adjoint eigenvectors do
    not assume symmetry. In the second-order layout K_e stands in A's second block row (as −K_e) and in
    B twice; with massless internal nodes it stands once, in B's first block row.
    """
    assert system.geometric_stiffness is not None
    basis = ext.body_basis
    nb = basis.shape[1]
    kg = basis.T @ system.geometric_stiffness @ basis
    a, b = ext.A.copy(), ext.B.copy()
    n = ext.mass.shape[0]
    if ext.n_first_order and ext.method == "mechanical":
        b[:nb, n : n + nb] += kg
    else:
        a[n : n + nb, n : n + nb] -= kg
        b[:nb, n : n + nb] += kg
        b[n : n + nb, :nb] += kg
    stiffness = ext.stiffness.copy()
    stiffness[:nb, :nb] += kg
    return dataclasses.replace(ext, A=a, B=b, stiffness=stiffness)


def _state_space(
    method: str,
    m: FloatArray,
    c: FloatArray,
    k: FloatArray,
    f_e: list[FloatArray],
    labels: list[str],
    scale: list[float],
    basis: FloatArray,
    first: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> ExtendedSystem:
    """Build A, B (Eq. 30) and the forcing; ``first`` = (B_qw, B_wq, F) for first-order states."""
    n = m.shape[0]
    nw = 0 if first is None else first[2].shape[0]
    ns = 2 * n + nw
    a = np.zeros((ns, ns))
    b = np.zeros((ns, ns))
    a[:n, :n] = m
    a[n : 2 * n, n : 2 * n] = -k
    b[:n, :n] = c
    b[:n, n : 2 * n] = k
    b[n : 2 * n, :n] = k
    if first is not None:
        b_qw, b_wq, f_w = first
        a[2 * n :, 2 * n :] = np.eye(nw)
        b[:n, 2 * n :] = b_qw
        b[2 * n :, n : 2 * n] = b_wq
        b[2 * n :, 2 * n :] = -f_w
    forcing = []
    for g in f_e:
        full = np.zeros((ns, basis.shape[0]))
        full[:n] = g
        forcing.append(full)
    return ExtendedSystem(
        method=method,
        mass=m,
        damping=c,
        stiffness=k,
        A=a,
        B=b,
        forcing=tuple(forcing),
        internal_labels=tuple(labels),
        internal_scale=np.array(scale, dtype=float),
        n_first_order=nw,
        body_basis=basis,
    )


def _body_forcing(n: int, basis: FloatArray) -> FloatArray:
    g = np.zeros((n, basis.shape[0]))
    g[: basis.shape[1]] = basis.T
    return g


def _reduced(system: System) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Body basis S, reduced mass Sᵀ M S and reduced element vectors t_j S (n_el, n_body)."""
    basis = system.body_basis
    return basis, basis.T @ mass_matrix(system) @ basis, axis_matrix(system).vectors @ basis


def _structural(system: System) -> tuple[FloatArray, FloatArray]:
    """The receivers' Sᵀ C_r S and Sᵀ K_r S (modal viscous damping, ω_r²): constant second-order terms of
    the body block (zero without receivers)."""
    basis = system.body_basis
    parts = assemble(system)
    return basis.T @ parts.structural_damping @ basis, basis.T @ parts.structural_stiffness @ basis


def _mechanical(system: System) -> ExtendedSystem:
    """Method III: symmetric extended matrices (Eqs. 27-28)."""
    emap = axis_matrix(system)
    basis, mass, vectors = _reduced(system)
    nb = basis.shape[1]
    models = [element.mechanical_model() for _, _, element in system.elements()]
    n_int = sum(mm.n_internal for mm in models if mm is not None)
    n = nb + n_int
    mats = [np.zeros((n, n)) for _ in range(3)]
    mats[0][:nb, :nb] = mass
    mats[1][:nb, :nb], mats[2][:nb, :nb] = _structural(system)
    labels: list[str] = []
    offset = nb
    for j, model in enumerate(models):
        assert model is not None
        t = vectors[j]
        ni = model.n_internal
        idx = np.arange(offset, offset + ni)
        for target, local in zip(mats, (model.mass, model.damping, model.stiffness), strict=True):
            target[:nb, :nb] += local[0, 0] * np.outer(t, t)
            if ni:
                target[:nb, idx] += np.outer(t, local[0, 1:])
                target[idx, :nb] += np.outer(local[1:, 0], t)
                target[np.ix_(idx, idx)] += local[1:, 1:]
        labels += [f"{emap.labels[j]}.{name}" for name in model.internal_names]
        offset += ni
    m, c, k = (0.5 * (x + x.T) for x in mats)
    massless = np.flatnonzero(~np.any(m[nb:], axis=1)) + nb
    if massless.size == 0:
        return _state_space("mechanical", m, c, k, [_body_forcing(n, basis)], labels, [1.0] * n_int, basis)
    return _mechanical_massless(m, c, k, massless, labels, basis)


def _mechanical_massless(
    m: FloatArray,
    c: FloatArray,
    k: FloatArray,
    massless: NDArray[np.int_],
    labels: list[str],
    basis: FloatArray,
) -> ExtendedSystem:
    """Method III with massless internal coordinates z (e.g. a Maxwell branch's spring-dashpot node).

    With q₂ the coordinates that carry mass (body first) and z the massless ones, the state is
    p = [q̇₂; q₂; z] and
    A = [[M₂₂, 0, C₂z], [0, I, 0], [0, 0, C_zz]], B = [[C₂₂, K₂₂, K₂z], [−I, 0, 0], [C_z2, K_z2, K_zz]]:
    the massless rows are first order. A is regular when C_zz is (every massless node has a dashpot).
    """
    n = m.shape[0]
    nb = basis.shape[1]
    heavy = np.setdiff1d(np.arange(n), massless)
    n2, n1 = heavy.size, massless.size
    block = np.ix_
    m22 = m[block(heavy, heavy)]
    c22, c2z, cz2, czz = (
        c[block(heavy, heavy)],
        c[block(heavy, massless)],
        c[block(massless, heavy)],
        c[block(massless, massless)],
    )
    k22, k2z, kz2, kzz = (
        k[block(heavy, heavy)],
        k[block(heavy, massless)],
        k[block(massless, heavy)],
        k[block(massless, massless)],
    )
    ns = 2 * n2 + n1
    a = np.zeros((ns, ns))
    b = np.zeros((ns, ns))
    a[:n2, :n2] = m22
    a[:n2, 2 * n2 :] = c2z
    a[n2 : 2 * n2, n2 : 2 * n2] = np.eye(n2)
    a[2 * n2 :, 2 * n2 :] = czz
    b[:n2, :n2] = c22
    b[:n2, n2 : 2 * n2] = k22
    b[:n2, 2 * n2 :] = k2z
    b[n2 : 2 * n2, :n2] = -np.eye(n2)
    b[2 * n2 :, :n2] = cz2
    b[2 * n2 :, n2 : 2 * n2] = kz2
    b[2 * n2 :, 2 * n2 :] = kzz
    forcing = np.zeros((ns, basis.shape[0]))
    forcing[:nb] = basis.T
    heavy_labels = [labels[i - nb] for i in heavy[nb:]]
    light_labels = [labels[i - nb] for i in massless]
    return ExtendedSystem(
        method="mechanical",
        mass=m22,
        damping=c22,
        stiffness=k22,
        A=a,
        B=b,
        forcing=(forcing,),
        internal_labels=tuple(heavy_labels + light_labels),
        internal_scale=np.ones(n - nb),
        n_first_order=n1,
        body_basis=basis,
    )


def _static_scale(numerator: FloatArray, denominator: FloatArray) -> float:
    """κ = |num(0)/den(0)|, or a norm ratio when either vanishes."""
    n0, d0 = float(numerator[-1]), float(denominator[-1])
    if n0 != 0.0 and d0 != 0.0:
        return abs(n0 / d0)
    return float(np.max(np.abs(numerator)) / max(np.max(np.abs(denominator)), 1e-300)) or 1.0


def _remainder(system: System) -> ExtendedSystem:
    """Method II, remainder form (paper notes item 20a)."""
    emap = axis_matrix(system)
    basis, mass, vectors = _reduced(system)
    nb = basis.shape[1]
    m0 = mass.copy()
    c0, k0 = _structural(system)
    second: list[tuple[FloatArray, FloatArray, FloatArray, float, str]] = []
    first: list[tuple[FloatArray, FloatArray, FloatArray, float, str]] = []
    for j, (_, _, element) in enumerate(system.elements()):
        tf = element.transfer_function()
        assert tf is not None
        t = vectors[j]
        tt = np.outer(t, t)
        poly = np.zeros(3)
        poly[3 - tf.polynomial_part.size :] = tf.polynomial_part
        m0 += poly[0] * tt
        c0 += poly[1] * tt
        k0 += poly[2] * tt
        order = tf.denominator_order
        if order == 0 or not np.any(tf.remainder):
            continue
        entry = (t, tf.den, tf.remainder, _static_scale(tf.remainder, tf.den), emap.labels[j])
        (second if order == 2 else first).append(entry)
    n = nb + len(second)
    m = np.zeros((n, n))
    c = np.zeros((n, n))
    k = np.zeros((n, n))
    m[:nb, :nb], c[:nb, :nb], k[:nb, :nb] = m0, c0, k0
    labels: list[str] = []
    scale: list[float] = []
    for i, (t, den, rem, kappa, label) in enumerate(second):
        row = nb + i
        # r = κ r̃ ; body: + κ t r̃ ; row: r̃'' + d1 r̃' + d0 r̃ − (e1 ẋ + e0 x)/κ = 0, x = tᵀq.
        k[:nb, row] = kappa * t
        m[row, row] = den[0]
        c[row, row] = den[1]
        k[row, row] = den[2]
        c[row, :nb] = -(rem[0] / kappa) * t
        k[row, :nb] = -(rem[1] / kappa) * t
        labels.append(f"{label}.r")
        scale.append(kappa)
    parts = None
    if first:
        nw = sum(den.size - 1 for _, den, _, _, _ in first)
        b_qw = np.zeros((n, nw))
        b_wq = np.zeros((nw, n))
        f_w = np.zeros((nw, nw))
        offset = 0
        for t, den, rem, kappa, label in first:
            order = den.size - 1
            idx = np.arange(offset, offset + order)
            # Controllable canonical form of E(s)/D(s): w' = F w + β e_n x, r = (c/β)ᵀ w.
            companion = np.zeros((order, order))
            companion[:-1, 1:] = np.eye(order - 1)
            companion[-1, :] = -den[1:][::-1]
            out = rem[::-1].copy()  # ascending powers: c_i multiplies s^i
            beta = max(float(np.max(np.abs(out))), 1e-300) / kappa
            f_w[np.ix_(idx, idx)] = companion
            b_wq[idx[-1], :nb] = -beta * t
            b_qw[:nb, idx] = np.outer(t, out / beta)
            labels += [f"{label}.w{i + 1}" for i in range(order)]
            scale += [1.0] * order
            offset += order
        parts = (b_qw, b_wq, f_w)
    return _state_space("tf", m, c, k, [_body_forcing(n, basis)], labels, scale, basis, parts)


def _paper(system: System) -> ExtendedSystem:
    """Method II in the paper's elimination form (Eqs. 20-22, paper notes item 20b)."""
    emap = axis_matrix(system)
    basis, mass, vectors = _reduced(system)
    nb = basis.shape[1]
    c0, k0 = _structural(system)
    m_extra = np.zeros((nb, nb))
    coords: list[tuple[FloatArray, FloatArray, FloatArray, float, str]] = []
    for j, (_, _, element) in enumerate(system.elements()):
        tf = element.transfer_function()
        assert tf is not None
        t = vectors[j]
        if tf.denominator_order == 0:
            poly = np.zeros(3)
            poly[3 - tf.num.size :] = tf.num / tf.den[0]
            m_extra += poly[0] * np.outer(t, t)
            c0 += poly[1] * np.outer(t, t)
            k0 += poly[2] * np.outer(t, t)
        else:
            num = np.zeros(5)
            num[5 - tf.num.size :] = tf.num
            coords.append((t, tf.den, num[::-1].copy(), _static_scale(tf.num, tf.den), emap.labels[j]))
    m_body = mass + m_extra
    n_fd = len(coords)
    n = nb + n_fd
    minv = np.asarray(np.linalg.inv(m_body), dtype=float)
    tmat = np.column_stack([t for t, *_ in coords]) if coords else np.zeros((nb, 0))
    kappa = np.array([kap for *_, kap, _ in coords])
    # Body equation: M q'' + C0 q' + K0 q + T r = f  =>  q'' = M⁻¹ (f − C0 q' − K0 q − T r).
    m = np.zeros((n, n))
    c = np.zeros((n, n))
    k = np.zeros((n, n))
    m[:nb, :nb], c[:nb, :nb], k[:nb, :nb] = m_body, c0, k0
    k[:nb, nb:] = tmat * kappa  # r = κ r̃
    sigma = [np.zeros((n, basis.shape[0])) for _ in range(3)]
    sigma[0][:nb] = basis.T
    labels: list[str] = []
    for i, (t, den, num_asc, kap, label) in enumerate(coords):
        # Derivatives of x = tᵀq as rows over (q, q', r, r', r'', f, f', f'') (r in physical units).
        rows = _derivative_rows(t, minv, c0, k0, tmat, len(num_asc) - 1)
        total = {key: sum(num_asc[p] * rows[p][key] for p in range(len(rows))) for key in rows[0]}
        row = nb + i
        # d2 r'' + d1 r' + d0 r − Σ n_p x^(p) = 0, divided by κ_i, with r = κ r̃.
        m[row, nb:] = (-total["r2"] * kappa) / kap
        m[row, row] += den[0]
        c[row, :nb] = -total["q1"] / kap
        c[row, nb:] = (-total["r1"] * kappa) / kap
        c[row, row] += den[1]
        k[row, :nb] = -total["q0"] / kap
        k[row, nb:] = (-total["r0"] * kappa) / kap
        k[row, row] += den[2]
        for order_f in range(3):
            sigma[order_f][row] = (total[f"f{order_f}"] / kap) @ basis.T  # reduced load = Sᵀ f
        labels.append(f"{label}.r")
    # Keep every order up to the highest non-zero one: forcing[i] multiplies the i-th derivative of f.
    top = max(p for p, s in enumerate(sigma) if p == 0 or np.any(s))
    forcing = sigma[: top + 1]
    return _state_space("tf-paper", m, c, k, forcing, labels, list(kappa), basis)


def _derivative_rows(
    t: FloatArray, minv: FloatArray, c0: FloatArray, k0: FloatArray, tmat: FloatArray, order: int
) -> list[dict[str, FloatArray]]:
    """x^(p) for p = 0..order as linear forms in q, q', r, r', r'', f, f', f''."""
    n_fd = tmat.shape[1]
    zero6, zerof = np.zeros(t.size), np.zeros(n_fd)
    current = {
        "q0": t.copy(),
        "q1": zero6.copy(),
        "r0": zerof.copy(),
        "r1": zerof.copy(),
        "r2": zerof.copy(),
        "f0": zero6.copy(),
        "f1": zero6.copy(),
        "f2": zero6.copy(),
    }
    rows = [current]
    for _ in range(order):
        if np.any(current["r2"]) or np.any(current["f2"]):
            raise MethodError(
                f"numerator order {order} is too high for the paper's form (at most 4); use method 'tf'"
            )
        b = current["q1"] @ minv  # q'' = M⁻¹(f − C0 q' − K0 q − T r)
        nxt = {
            "q0": -b @ k0,
            "q1": current["q0"] - b @ c0,
            "r0": -b @ tmat,
            "r1": current["r0"].copy(),
            "r2": current["r1"].copy(),
            "f0": b.copy(),
            "f1": current["f0"].copy(),
            "f2": current["f1"].copy(),
        }
        current = nxt
        rows.append(current)
    return rows
