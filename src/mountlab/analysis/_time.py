"""Time responses by modal superposition of the complex modes (Methods II and III, paper Sec. 7).

Modal equations: with p = U η, Vᵀ A U = I and Vᵀ B U = −Λ, A ṗ + B p = Σ_i G_i f^(i) becomes
η̇ = Λ η + Σ_i B_i f^(i), B_i = Vᵀ G_i. The paper's form of Method II has B_1 (ḟ) and, for a quartic
numerator, B_2 (f̈); they are removed exactly by η = ζ + C_1 f + C_2 ḟ with C_2 = B_2,
C_1 = B_1 + Λ C_2, and then ζ̇ = Λ ζ + D f with D = B_0 + Λ C_1.

* Impulse f = e δ(t) (paper notes item 9): ζ(0+) = D e, η(t) = e^{Λt} D e for t > 0.
* Sampled input, linear between samples (first-order hold), per mode and step h:
  ζ_{k+1} = e^{λh} ζ_k + φ₁ w_k + φ₂ (w_{k+1} − w_k)/h with w = D f, φ₁ = (e^{λh} − 1)/λ and
  φ₂ = (e^{λh} − 1 − λh)/λ²: exact for a piecewise-linear input, evaluated as a first-order recursive
  filter (scipy.signal.lfilter) for a uniform grid.

The force an element transmits is Σ_r K_j(λ_r) x_{j,r} η_r(t): in each mode the element's force is its
transfer function at λ_r times the mode's deflection, and the force is linear in the state. An element
with an s² term (p₂) adds p₂ times the input part of the acceleration.

A base history (:class:`~mountlab.model.base_motion.BaseHistory`) is the load −M R a_g(t) of the relative
formulation (:mod:`mountlab.analysis._base`), linear between samples like a load history; the absolute
response adds R q_g(t), the ground's displacement integrated exactly for that interpolation.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._base import base_follow_history, base_load_history
from mountlab.analysis._common import refuse_base, warn_if_active
from mountlab.analysis._complex import REAL_EIGENVALUE_TOLERANCE, Eigensolution, eigensolution
from mountlab.analysis._finite import checked
from mountlab.assembly import (
    METHOD_ALIASES,
    axis_matrix,
    body_blocks,
    extended_system,
    load_vector,
    methods_supported,
    mount_forces,
    point_displacements,
    target_map,
)
from mountlab.errors import InputError, MethodError
from mountlab.model.base_motion import BaseHistory
from mountlab.model.system import DOF_NAMES, System
from mountlab.signals import LoadHistory, time_grid

__all__ = [
    "TIME_METHODS",
    "UNIFORM_GRID_TOLERANCE",
    "TimeResponse",
    "default_time_method",
    "impulse",
    "transient",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
Progress = Callable[[float], None]

TIME_METHODS: tuple[str, ...] = ("mechanical", "tf", "tf-paper")
# Time steps equal to this relative tolerance count as a uniform grid (fast recursive-filter path).
UNIFORM_GRID_TOLERANCE = 1e-9
# |λh| below this uses the series of φ₂ = (e^x − 1 − x)/λ² instead of the cancelling closed form.
_SERIES_LIMIT = 0.05
# Samples per chunk when a progress callback is given.
_CHUNK = 200_000


@dataclass(frozen=True, eq=False)
class TimeResponse:
    """Time response of the body, of body points and of the mount forces.

    Attributes
    ----------
    method : str
    kind : str
        ``"impulse"`` (response to a unit impulse of the file's excitation, samples at t = 0+, ...) or
        ``"transient"``.
    time_s : ndarray, shape (n,) [s]
    response : ndarray, shape (n, 6) [m, rad]
        CG displacement [x, y, z, θx, θy, θz] of the first body; under a base history absolute, or
        relative to the ground's rigid motion with ``relative``.
    load : ndarray, shape (n, 6) [N, N m]
        The input history at the loaded body's CG (zeros for an impulse response, whose input is e δ(t),
        and for a base history, whose input is ``base_acceleration``).
    point_names : tuple of str
    point_displacement : ndarray, shape (n, n_points, 3) [m]
    mount_names : tuple of str
    mount_force : ndarray, shape (n, n_mounts, 3) [N]
        Force each mount transmits to the base (to its second body), global x, y, z.
    body_names : tuple of str
    body_responses : ndarray, shape (n, n_bodies, 6) [m, rad]
        Every body's CG displacement (``body_responses[:, 0]`` is ``response``); points and bodies are
        absolute or relative as ``response`` is.
    relative : bool
        Under a base history: the responses are relative to the ground's rigid motion (the mount forces
        are the same either way).
    base_acceleration : ndarray, shape (n, 6) [m/s², rad/s²] or None
        The base history a_g(t) at the system's origin; None for a load-excited response.
    base_responses : ndarray, shape (n, n_bodies, 6) [m, rad]
        Under a base history, each body's motion if it followed the ground rigidly (R q_g(t)); absolute =
        relative + ``base_responses``. Zeros for a load-excited response.
    target_names : tuple of str
        The system's targets (receiver node translations along a global axis).
    target_responses : ndarray, shape (n, n_targets) [m]
        Each target's displacement.
    """

    method: str
    kind: str
    time_s: FloatArray
    response: FloatArray
    load: FloatArray
    point_names: tuple[str, ...]
    point_displacement: FloatArray
    mount_names: tuple[str, ...]
    mount_force: FloatArray
    body_names: tuple[str, ...]
    body_responses: FloatArray
    relative: bool = False
    base_acceleration: FloatArray | None = None
    base_responses: FloatArray = None  # type: ignore[assignment]  # zeros unless given (__post_init__)
    target_names: tuple[str, ...] = ()
    target_responses: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))

    def __post_init__(self) -> None:
        if self.base_responses is None:
            object.__setattr__(self, "base_responses", np.zeros_like(self.body_responses))

    def dof(self, name: str) -> FloatArray:
        return np.asarray(self.response[:, DOF_NAMES.index(name)], dtype=float)

    def bodies_to_dict(self) -> dict[str, dict[str, list[float]]]:
        """``{BODY: {DOF: [...]}}`` of every body's CG response."""
        return {
            body: {dof: self.body_responses[:, b, i].tolist() for i, dof in enumerate(DOF_NAMES)}
            for b, body in enumerate(self.body_names)
        }

    def base_to_dict(self) -> dict[str, Any]:
        """``relative``, ``base`` (``{BODY: {DOF: [...]}}`` of the rigid follow-up) and
        ``base_acceleration`` (``{DOF: [...]}`` at the origin) of a base-excited response."""
        assert self.base_acceleration is not None
        base = {
            body: {dof: self.base_responses[:, b, i].tolist() for i, dof in enumerate(DOF_NAMES)}
            for b, body in enumerate(self.body_names)
        }
        accel = {dof: self.base_acceleration[:, i].tolist() for i, dof in enumerate(DOF_NAMES)}
        return {"relative": self.relative, "base": base, "base_acceleration": accel}

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "method": self.method,
            "kind": self.kind,
            "time_s": self.time_s.tolist(),
            "response": {name: self.response[:, i].tolist() for i, name in enumerate(DOF_NAMES)},
        }
        if len(self.body_names) > 1:
            out["bodies"] = self.bodies_to_dict()
        if self.base_acceleration is not None:
            out |= self.base_to_dict()
        if self.target_names:
            out["targets"] = {
                name: self.target_responses[:, k].tolist() for k, name in enumerate(self.target_names)
            }
        if self.point_names:
            out["points"] = {
                name: {ax: self.point_displacement[:, p, a].tolist() for a, ax in enumerate("xyz")}
                for p, name in enumerate(self.point_names)
            }
        out["mount_force"] = {
            name: {ax: self.mount_force[:, m, a].tolist() for a, ax in enumerate("xyz")}
            for m, name in enumerate(self.mount_names)
        }
        return out


def default_time_method(system: System) -> str:
    supported = methods_supported(system)
    for method in ("mechanical", "tf"):
        if method in supported:
            return method
    causal = [f"{m.name}.{a} ({e.kind})" for m, a, e in system.elements() if e.transfer_function() is None]
    raise MethodError(
        "time responses need causal element models (Methods II or III); these elements are only "
        f"defined in the frequency domain: {', '.join(causal)}. Fit a rational transfer function or a "
        "mechanical model to their data (a 'tf' or 'hydraulic' element) to make them usable in time"
    )


@dataclass(frozen=True, eq=False)
class _Modal:
    """Modal data for time responses."""

    sol: Eigensolution
    keep: NDArray[np.int_]  # one eigenvalue of each conjugate pair (Im λ > 0) and the real ones
    lam: ComplexArray
    d: ComplexArray  # (n_s, 6): ζ̇ = Λζ + D f
    c1: ComplexArray  # (n_s, 6): η = ζ + C1 f + C2 ḟ
    c2: ComplexArray
    body: ComplexArray  # (6, n_s): q = Re(body @ η), conjugate partners folded in (weight 2)
    force_residue: ComplexArray  # (n_el, n_s)
    force_direct: FloatArray  # (n_el, n_q): p₂ term on the input


def _modal(system: System, method: str) -> tuple[str, _Modal]:
    name = METHOD_ALIASES.get(method, method)
    if name == "auto":
        name = default_time_method(system)
    if name not in TIME_METHODS:
        raise MethodError(
            f"time responses use method 'mechanical' (III), 'tf' (II) or 'tf-paper'; got {method!r}"
            + ("; Method I (direct) has no time-domain form" if name == "direct" else "")
        )
    try:
        ext = extended_system(system, name)
    except MethodError:
        if name not in methods_supported(system):
            default_time_method(system)  # the causal-model message, if that is the reason
        raise
    sol = eigensolution(ext)
    lam = sol.eigenvalues
    b = [sol.left.T @ g for g in ext.forcing]  # (n_s, 6) each
    while len(b) < 3:
        b.append(np.zeros_like(b[0]))
    c2 = b[2]
    c1 = b[1] + lam[:, None] * c2
    d = b[0] + lam[:, None] * c1
    u_body = ext.body_output @ sol.right  # (6, n_s) displacement part
    emap = axis_matrix(system)
    deflection = emap.vectors @ u_body  # (n_el, n_s)
    residue = np.empty_like(deflection)
    direct = np.zeros(emap.vectors.shape)
    accel_input = np.real(ext.velocity_output @ sol.right @ d)  # (n_q, n_q): input part of q̈
    for j, (_, _, element) in enumerate(system.elements()):
        tf = element.transfer_function()
        assert tf is not None  # guaranteed by the method check
        residue[j] = tf(lam) * deflection[j]
        p = tf.polynomial_part
        # In the paper's form an element with a denominator carries its total force in r, so the residue
        # sum is complete; only elements folded into the body (and the remainder form) need the p₂ term.
        folded = ext.method != "tf-paper" or tf.denominator_order == 0
        if folded and p.size == 3 and p[0] != 0.0:
            direct[j] = p[0] * (emap.vectors[j] @ accel_input)
    # A real input gives conjugate modal coordinates for conjugate eigenvalues: keep one of each pair
    # and double its real part (half the work, exactly the same sum).
    real = np.abs(lam.imag) <= REAL_EIGENVALUE_TOLERANCE * np.abs(lam)
    keep = np.flatnonzero(real | (lam.imag > 0))
    weight = np.where(real[keep], 1.0, 2.0)
    return name, _Modal(
        sol,
        keep,
        lam[keep],
        d[keep],
        c1[keep],
        c2[keep],
        u_body[:, keep] * weight,
        residue[:, keep] * weight,
        direct,
    )


def _outputs(
    system: System,
    modal: _Modal,
    eta: ComplexArray,
    load: FloatArray,
    points: Mapping[str, ArrayLike] | None,
    follow: FloatArray | None = None,
) -> tuple[FloatArray, tuple[str, ...], FloatArray, FloatArray]:
    """q (plus ``follow``, the rigid follow-up of a base history, when given), point displacements of the
    first body and mount forces (from the deflections: the same with or without ``follow``)."""
    q = np.real(eta @ modal.body.T)
    if follow is not None:
        q = q + follow
    element_force = np.real(eta @ modal.force_residue.T) + load @ modal.force_direct.T
    mount_force = np.asarray(mount_forces(axis_matrix(system), element_force), dtype=float)
    names, point_disp = point_displacements(points, q[:, :6])
    return q, names, point_disp, mount_force


def _response(
    system: System,
    name: str,
    kind: str,
    t: FloatArray,
    q: FloatArray,
    load: FloatArray,
    names: tuple[str, ...],
    point_disp: FloatArray,
    mount_force: FloatArray,
    base: tuple[bool, FloatArray, FloatArray] | None = None,
) -> TimeResponse:
    """The result; ``base``: (relative, a_g(t) (n, 6), R q_g(t) (n, 6 n_bodies)) of a base history."""
    extra: dict[str, Any] = {}
    if base is not None:
        relative, accel, follow = base
        extra = {
            "relative": relative,
            "base_acceleration": accel,
            "base_responses": np.asarray(body_blocks(follow, system.n_bodies), dtype=float),
        }
    return TimeResponse(
        name,
        kind,
        t,
        np.ascontiguousarray(q[:, :6]) if system.n_coordinates > 6 else q,
        load,
        names,
        point_disp,
        tuple(m.name for m in system.mounts),
        mount_force,
        body_names=system.body_names,
        body_responses=np.asarray(body_blocks(q, system.n_bodies), dtype=float),
        target_names=tuple(t.name for t in system.targets),
        target_responses=np.asarray(q @ target_map(system).T, dtype=float),
        **extra,
    )


def _on_body(system: System, load: FloatArray) -> FloatArray:
    """A (n, 6) load history at the loaded body's CG as (n, n_q) over every coordinate of q."""
    if system.n_coordinates == 6:
        return load
    out = np.zeros((load.shape[0], system.n_coordinates))
    i = system.body_index(system.excitation.body)
    out[:, 6 * i : 6 * i + 6] = load
    return out


@checked("impulse response")
def impulse(
    system: System,
    duration_s: float,
    dt_s: float,
    method: str = "auto",
    *,
    points: Mapping[str, ArrayLike] | None = None,
) -> TimeResponse:
    """Response to a unit impulse e δ(t) of the file's excitation e (Sec. 7, paper notes item 9).

    Parameters
    ----------
    system : System
    duration_s, dt_s : float [s]
        Samples at t = 0+, dt, 2 dt, ... duration.
    method : {"auto", "mechanical", "tf", "tf-paper"} or an alias
        ``"auto"``: Method III if every element has a mechanical model, else Method II.
    """
    refuse_base(system, "the impulse response", "give the base motion as a history to transient")
    warn_if_active(system)
    pattern = load_vector(system)
    if not np.any(pattern):
        raise InputError("the system has no excitation; add 'excitation: {torque: [1 N*m, 0 N*m, 0 N*m]}'")
    t = time_grid(duration_s, dt_s)
    name, modal = _modal(system, method)
    eta = np.exp(np.outer(t, modal.lam)) * (modal.d @ pattern)[None, :]
    zeros = np.zeros((t.size, 6))
    q, names, point_disp, mount_force = _outputs(system, modal, eta, _on_body(system, zeros), points)
    return _response(system, name, "impulse", t, q, zeros, names, point_disp, mount_force)


def _phi(lam: ComplexArray, h: float) -> tuple[ComplexArray, ComplexArray, ComplexArray]:
    x = lam * h
    e = np.exp(x)
    em1 = np.expm1(x)
    phi1 = np.where(np.abs(x) > 0, em1 / np.where(x == 0, 1, lam), h)
    small = np.abs(x) < _SERIES_LIMIT
    series = np.zeros_like(x)
    term = np.ones_like(x) * h * h / 2.0
    for k in range(2, 14):  # (e^x - 1 - x)/λ² = h² Σ_{k>=2} x^(k-2)/k!
        series = series + term
        term = term * x / (k + 1)
    closed = (em1 - x) / np.where(small, 1.0, lam**2)
    phi2 = np.where(small, series, closed)
    return e, phi1, phi2


@checked("transient response")
def transient(
    system: System,
    history: LoadHistory | BaseHistory,
    method: str = "auto",
    *,
    relative: bool = False,
    initial_state: ArrayLike | None = None,
    points: Mapping[str, ArrayLike] | None = None,
    progress: Progress | None = None,
) -> TimeResponse:
    """Response to a sampled load or base history, exact for input linear between samples (first-order hold).

    Parameters
    ----------
    system : System
    history : LoadHistory or BaseHistory
        Generalised load at the loaded body's CG on a time grid, or the ground's rigid acceleration
        (base excitation; it replaces the file's excitation, and the system's ``excitation.base``, the
        harmonic amplitude of ``frf``, is not used). Uniform grids use a fast recursive filter.
    method : {"auto", "mechanical", "tf", "tf-paper"} or an alias
    relative : bool
        With a base history: report the responses relative to the ground's rigid motion instead of
        absolute ones (:mod:`mountlab.analysis._base`). The ground and the bodies start at rest.
    initial_state : array_like, optional
        State p(t₀⁻) of the extended system of ``method`` (scaled coordinates, ``[q̇_e; q_e; w]``, see
        :class:`~mountlab.assembly.ExtendedSystem`), just before the load starts (the load is zero before
        t₀); zero (at rest) if omitted. In the paper's form of Method II a load that does not start from
        zero makes the force coordinates jump at t₀; the modal variable ζ does not. With a base history it
        is the state relative to the ground's rigid motion (the ground itself starts at rest).
    progress : callable, optional
        Called with the fraction done (0..1) between chunks of a long run; the library never prints.
    """
    if isinstance(history, BaseHistory):
        f = base_load_history(system, history)
    else:
        refuse_base(system, "a load history", "give the base motion as a BaseHistory (CLI --base-input)")
        if relative:
            raise InputError(
                "relative responses (--relative) need a base excitation: a BaseHistory (CLI --base-input, "
                "or a generator with excitation.base in the system file)"
            )
        f = _on_body(system, history.load)
    warn_if_active(system)
    name, modal = _modal(system, method)
    sol = modal.sol
    lam = modal.lam
    t = history.time_s
    n_s = lam.size
    if initial_state is None:
        eta0 = np.zeros(n_s, dtype=complex)
    else:
        p0 = np.asarray(initial_state, dtype=float).reshape(-1)
        if p0.size != sol.eigenvalues.size:
            raise InputError(
                f"the initial state has {p0.size} entries; method {name!r} needs {sol.eigenvalues.size}"
            )
        eta0 = (sol.left.T @ (sol.extended.A @ p0))[modal.keep]  # η = Vᵀ A p
    # ζ = η − C1 f − C2 ḟ is continuous; before t₀ the load is zero, so ζ(t₀) = η(t₀⁻).
    zeta0 = eta0
    w = f @ modal.d.T  # (n, n_s) modal inputs
    steps = np.diff(t)
    uniform = np.all(np.abs(steps - steps[0]) <= UNIFORM_GRID_TOLERANCE * steps[0])
    zeta = np.empty((t.size, n_s), dtype=complex)
    zeta[0] = zeta0
    if uniform:
        from scipy.signal import lfilter

        h = float(steps[0])
        e, phi1, phi2 = _phi(lam, h)
        slope = np.diff(w, axis=0) / h
        x = w[:-1] * phi1[None, :] + slope * phi2[None, :]
        state = zeta0.copy()
        total = x.shape[0]
        chunk = _CHUNK if progress is not None else max(total, 1)
        for start in range(0, total, chunk):
            stop = min(start + chunk, total)
            for r in range(n_s):
                out = lfilter([1.0], [1.0, -e[r]], x[start:stop, r], zi=[e[r] * state[r]])[0]
                zeta[start + 1 : stop + 1, r] = out
            state = zeta[stop]
            if progress is not None:
                progress(stop / total)
    else:
        for k, h in enumerate(steps):
            e, phi1, phi2 = _phi(lam, float(h))
            zeta[k + 1] = e * zeta[k] + phi1 * w[k] + phi2 * (w[k + 1] - w[k]) / h
            if progress is not None and k % 10_000 == 0:
                progress(k / steps.size)
        if progress is not None:
            progress(1.0)
    # η = ζ + C1 f + C2 ḟ, with ḟ the slope of the segment that starts at each sample (last: previous).
    eta = zeta
    if np.any(modal.c1):
        eta = eta + f @ modal.c1.T
    if np.any(modal.c2):
        fdot = np.vstack([np.diff(f, axis=0) / steps[:, None], ((f[-1] - f[-2]) / steps[-1])[None, :]])
        eta = eta + fdot @ modal.c2.T
    if not isinstance(history, BaseHistory):
        q, names, point_disp, mount_force = _outputs(system, modal, eta, f, points)
        return _response(system, name, "transient", t, q, history.load, names, point_disp, mount_force)
    follow = base_follow_history(system, history)
    shown = None if relative else follow
    q, names, point_disp, mount_force = _outputs(system, modal, eta, f, points, shown)
    zeros = np.zeros((t.size, 6))
    base = (relative, history.acceleration, follow)
    return _response(system, name, "transient", t, q, zeros, names, point_disp, mount_force, base)
