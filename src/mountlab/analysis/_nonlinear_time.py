"""Nonlinear transient from a load case's equilibrium: static curves (tables, stops) nonlinear, the
frequency-dependent part of every element linear.

Kinematics are linearised about the starting pose (the operating point of the case): q are the body
dofs from the pose, each axis deflects δ_j = δ0_j + t_j q with t_j of the posed system, and the mount
forces act along the posed axes (the rotations of tip-in are a few degrees: the error is second order
in them). Each element's K(s) (its transfer function) is split as

    K(s) = K(0) + p₁ s + p₂ s² + (p₀ − K(0)) + G(s),   G strictly proper,

and the axis force along its axis is

    F_j = f_j(δ_j) + (p₀ − K(0)) Δδ_j + p₁ Δδ̇_j + C_j z_j,   ż_j = A_j z_j + B_j Δδ_j,

with Δδ = δ − δ0 and (A_j, B_j, C_j) a realisation of G (the inertia track of a hydraulic mount, the
Maxwell branches, a fitted tf's force coordinates); p₂ t_j t_jᵀ adds to the body mass. The static curve
f_j carries the whole static force; the element only its frequency-dependent part, which transmits
nothing at rest, so the equilibrium of the case is the state at rest with z = 0. Without any load the
linearisation about the pose has the stiffness f_j'(δ0_j) + K(s) − K(0): the linear model of the
operating point when the element's static rate equals its curve's (then the posed element's K(0) is
f'(δ0)).

Integrator: scipy's ``solve_ivp`` with the implicit Radau IIA method (order 5, L-stable) and the analytic
Jacobian; its error control resolves the kinks where a stop engages (the rate jumps there), and events
locate each touch of a stop (time of first contact, engaged duration).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._common import refuse_bodies, warn_if_active
from mountlab.analysis._equilibrium import AxisModel
from mountlab.analysis._operating import operating_point
from mountlab.assembly import axis_matrix, mass_matrix, mount_forces
from mountlab.errors import InputError, NumericalError
from mountlab.model.curves import StopCurve
from mountlab.model.limits import MAX_OPERATING_DEFLECTION
from mountlab.model.system import AXES, DOF_NAMES, System
from mountlab.signals import LoadHistory

__all__ = ["DEFAULT_RTOL", "NonlinearTransient", "StopContact", "nonlinear_transient"]

FloatArray = NDArray[np.float64]

#: Relative tolerance of the integrator (the absolute tolerance is this times ABS_SCALE).
DEFAULT_RTOL = 1e-8
#: Typical size [m, rad, m/s, rad/s] of the states, for the absolute tolerance.
ABS_SCALE = 1e-3
#: Most accepted steps per call.
MAX_STEPS = 2_000_000
# Largest rotation [rad] of the body from the starting pose: the kinematics are linearised about that pose
# (README), so the result is refused beyond 0.2 rad (11.5 deg; the error of the linearisation is second
# order, 2 % of the motion there).
MAX_TRANSIENT_ROTATION = 0.2


@dataclass(frozen=True)
class StopContact:
    """A stop of one axis: where it is, when it is first touched and how long it stays engaged."""

    axis: str
    side: Literal["positive", "negative"]
    clearance: float
    first_touch_s: float | None
    engaged_s: float


@dataclass(frozen=True, eq=False)
class NonlinearTransient:
    """Nonlinear transient from a load case's equilibrium.

    Attributes
    ----------
    case : str
    time_s : ndarray, shape (n,) [s]
    response : ndarray, shape (n, 6) [m, rad]
        Body displacement from the starting pose (CG translation, small rotation).
    velocity : ndarray, shape (n, 6) [m/s, rad/s]
    load : ndarray, shape (n, 6) [N, N m]
        The load history added to the case's load.
    mount_names : tuple of str
    deflection : ndarray, shape (n, n_mounts, 3) [m]
        Total deflection δ0 + t q along each mount's u, v, w.
    axis_force : ndarray, shape (n, n_mounts, 3) [N]
        Force each axis transmits to the base along u, v, w (static curve plus dynamic part).
    mount_force : ndarray, shape (n, n_mounts, 3) [N]
        The same in global x, y, z.
    peak_force, peak_deflection : ndarray, shape (n_mounts, 3) [N, m]
        Largest |axis force| and |deflection| of each axis over the run.
    stops : tuple of StopContact
    steps : int
        Accepted integrator steps.
    evaluations : int
        Right-hand-side evaluations.
    """

    case: str
    time_s: FloatArray
    response: FloatArray
    velocity: FloatArray
    load: FloatArray
    mount_names: tuple[str, ...]
    deflection: FloatArray
    axis_force: FloatArray
    mount_force: FloatArray
    peak_force: FloatArray
    peak_deflection: FloatArray
    stops: tuple[StopContact, ...]
    steps: int
    evaluations: int

    def to_dict(self) -> dict[str, Any]:
        return {
            "case": self.case,
            "method": "Radau",
            "steps": self.steps,
            "evaluations": self.evaluations,
            "time_s": self.time_s.tolist(),
            "response": {name: self.response[:, i].tolist() for i, name in enumerate(DOF_NAMES)},
            "mount_force": {
                name: {ax: self.mount_force[:, m, a].tolist() for a, ax in enumerate("xyz")}
                for m, name in enumerate(self.mount_names)
            },
            "deflection": {
                name: {ax: self.deflection[:, m, a].tolist() for a, ax in enumerate(AXES)}
                for m, name in enumerate(self.mount_names)
            },
            "axis_force": {
                name: {ax: self.axis_force[:, m, a].tolist() for a, ax in enumerate(AXES)}
                for m, name in enumerate(self.mount_names)
            },
            "peak_force": {n: dict(zip(AXES, self.peak_force[m].tolist(), strict=True))
                           for m, n in enumerate(self.mount_names)},
            "peak_deflection": {n: dict(zip(AXES, self.peak_deflection[m].tolist(), strict=True))
                                for m, n in enumerate(self.mount_names)},
            "stops": [
                {"axis": s.axis, "side": s.side, "clearance_m": s.clearance, "first_touch_s": s.first_touch_s,
                 "engaged_s": s.engaged_s}
                for s in self.stops
            ],
        }  # fmt: skip


@dataclass(frozen=True, eq=False)
class _Equations:
    """The first-order equations y' = F(t, y), y = [q, v, z], and their Jacobian."""

    keep: NDArray[np.int_]
    t: FloatArray  # (n_el, nk)
    delta0: FloatArray  # (n_el,)
    force0: FloatArray  # (n_el,)
    curves: tuple[Any, ...]
    offset: FloatArray  # p0 − K(0)
    viscous: FloatArray  # p1
    mass_inv: FloatArray  # (nk, nk)
    a: FloatArray  # (nz, nz) block diagonal
    b: FloatArray  # (nz, n_el)
    c: FloatArray  # (n_el, nz)
    times: FloatArray
    loads: FloatArray  # (n, nk)

    @property
    def n(self) -> int:
        return int(self.t.shape[1])

    def curve_values(self, delta: FloatArray) -> tuple[FloatArray, FloatArray]:
        pairs = [curve.evaluate(d) for curve, d in zip(self.curves, delta.tolist(), strict=True)]
        values = np.array(pairs, dtype=float)
        return values[:, 0], values[:, 1]

    def load_at(self, time: float) -> FloatArray:
        """The load history at ``time``, linear between samples, held beyond the ends."""
        times = self.times
        if time <= times[0]:
            return np.asarray(self.loads[0], dtype=float)
        if time >= times[-1]:
            return np.asarray(self.loads[-1], dtype=float)
        i = int(np.searchsorted(times, time, side="right")) - 1
        w = (time - times[i]) / (times[i + 1] - times[i])
        return np.asarray(self.loads[i] + w * (self.loads[i + 1] - self.loads[i]), dtype=float)

    def axis_forces(self, y: FloatArray) -> tuple[FloatArray, FloatArray]:
        n = self.n
        q, v, z = y[:n], y[n : 2 * n], y[2 * n :]
        dd = self.t @ q
        f, rate = self.curve_values(self.delta0 + dd)
        force = f + self.offset * dd + self.viscous * (self.t @ v) + self.c @ z
        return force, rate

    def rhs(self, time: float, y: FloatArray) -> FloatArray:
        n = self.n
        force, _ = self.axis_forces(y)
        dd = self.t @ y[:n]
        acc = self.mass_inv @ (self.load_at(time) - self.t.T @ (force - self.force0))
        return np.concatenate([y[n : 2 * n], acc, self.a @ y[2 * n :] + self.b @ dd])

    def jacobian(self, time: float, y: FloatArray) -> FloatArray:
        n, nz = self.n, self.a.shape[0]
        _, rate = self.curve_values(self.delta0 + self.t @ y[:n])
        jac = np.zeros((2 * n + nz, 2 * n + nz))
        jac[:n, n : 2 * n] = np.eye(n)
        jac[n : 2 * n, :n] = -self.mass_inv @ (self.t.T * (rate + self.offset)) @ self.t
        jac[n : 2 * n, n : 2 * n] = -self.mass_inv @ (self.t.T * self.viscous) @ self.t
        jac[n : 2 * n, 2 * n :] = -self.mass_inv @ self.t.T @ self.c
        jac[2 * n :, :n] = self.b @ self.t
        jac[2 * n :, 2 * n :] = self.a
        return jac


def _split(element: Any, label: str) -> tuple[float, float, float, FloatArray, FloatArray, FloatArray]:
    """(p0 − K(0), p1, p2, A, B, C) of K(s) = p0 + p1 s + p2 s² + C (sI − A)⁻¹ B."""
    rational = element.transfer_function()
    if rational is None:
        raise InputError(
            f"{label}: a {element.kind} element has no time-domain model (not causal); the nonlinear "
            "transient needs a causal element (kelvin-voigt, hydraulic, maxwell, tf, or a fit)"
        )
    num = np.asarray(rational.num, dtype=float) / rational.den[0]
    den = np.asarray(rational.den, dtype=float) / rational.den[0]
    quotient, remainder = np.polydiv(num, den) if den.size > 1 else (num, np.zeros(1))
    p = np.zeros(3)
    p[: quotient.size] = quotient[::-1][:3]
    k0 = float(num[-1] / den[-1])
    order = den.size - 1
    if order == 0 or not np.any(remainder):
        return p[0] - k0, p[1], p[2], np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0))
    # Controllable canonical form of G(s) = r(s) / den(s), den monic of degree n, in the scaled variable
    # σ = s / ω0 with ω0 = |den(0)|^(1/n), so that the companion coefficients are O(1) even for poles at
    # kHz: G(s) = C (sI − ω0 Ã)⁻¹ B with Ã the companion matrix of den(ω0 σ)/ω0ⁿ and C the scaled r.
    w0 = abs(float(den[-1])) ** (1.0 / order) if den[-1] != 0 else 1.0
    powers = w0 ** np.arange(order + 1)
    den_s = den / powers  # coefficient of s^(n-k) divided by ω0^k
    r = np.zeros(order)
    rem = np.asarray(remainder, dtype=float)[-order:]
    r[order - rem.size :] = rem
    r_s = r / powers[:order]  # coefficient of s^(n-1-k) divided by ω0^k
    a = np.zeros((order, order))
    a[0, :] = -den_s[1:]
    a[1:, :-1] = np.eye(order - 1)
    b = np.zeros((order, 1))
    b[0, 0] = 1.0
    c = r_s.reshape(1, order)
    return p[0] - k0, p[1], p[2], w0 * a, b, c


def _equations(system: System, case: str, history: LoadHistory) -> tuple[_Equations, Any, AxisModel]:
    point = operating_point(system, case)
    posed = point.system
    model = AxisModel.of(system)
    keep = posed.dof_indices
    t = axis_matrix(posed).vectors[:, keep]
    labels = axis_matrix(posed).labels
    offset, viscous, extra_mass = [], [], np.zeros((6, 6))
    blocks = []
    full_t = axis_matrix(posed).vectors
    for j, (_, _, element) in enumerate(posed.elements()):
        off, p1, p2, a, b, c = _split(element, labels[j])
        offset.append(off)
        viscous.append(p1)
        extra_mass += p2 * np.outer(full_t[j], full_t[j])
        blocks.append((a, b, c))
    nz = sum(a.shape[0] for a, _, _ in blocks)
    n_el = t.shape[0]
    big_a, big_b, big_c = np.zeros((nz, nz)), np.zeros((nz, n_el)), np.zeros((n_el, nz))
    at = 0
    for j, (a, b, c) in enumerate(blocks):
        m = a.shape[0]
        big_a[at : at + m, at : at + m] = a
        big_b[at : at + m, j] = b[:, 0]
        big_c[j, at : at + m] = c[0]
        at += m
    mass = (mass_matrix(posed) + extra_mass)[np.ix_(keep, keep)]
    delta0 = point.deflection.reshape(-1)
    force0 = np.array([curve.evaluate(d)[0] for curve, d in zip(model.curves, delta0.tolist(), strict=True)])
    eq = _Equations(
        keep=keep, t=t, delta0=delta0, force0=force0, curves=model.curves, offset=np.array(offset),
        viscous=np.array(viscous), mass_inv=np.asarray(np.linalg.inv(mass), dtype=float), a=big_a, b=big_b, c=big_c,
        times=history.time_s, loads=history.load[:, keep],
    )  # fmt: skip
    return eq, point, model


def _stop_events(eq: _Equations, model: AxisModel) -> list[tuple[str, str, float, Any]]:
    n = eq.n
    found = []
    for j, curve in enumerate(model.curves):
        if not isinstance(curve, StopCurve):
            continue
        for side, stop, sign in (("positive", curve.positive, 1.0), ("negative", curve.negative, -1.0)):
            if stop is None:
                continue

            def event(
                time: float, y: FloatArray, j: int = j, sign: float = sign, c: float = stop.clearance
            ) -> float:
                return float(sign * (eq.delta0[j] + eq.t[j] @ y[:n]) - c)

            found.append((model.labels[j], side, stop.clearance, event))
    return found


def nonlinear_transient(
    system: System,
    case: str,
    history: LoadHistory,
    *,
    rtol: float = DEFAULT_RTOL,
    initial_displacement: FloatArray | None = None,
    initial_velocity: FloatArray | None = None,
) -> NonlinearTransient:
    """Integrate the nonlinear equations (module docstring) from the equilibrium of load case ``case``.

    Parameters
    ----------
    system : System
        The unloaded system (the file's).
    case : str
        The load case whose equilibrium is the start (and whose load stays applied).
    history : LoadHistory
        Load added to the case's, [F; T] at the CG, linear between samples; the results are sampled at
        its times.
    rtol : float
        Relative tolerance of the integrator, in [1e-12, 1e-3].
    initial_displacement, initial_velocity : ndarray, shape (6,), optional
        Start away from the pose (e.g. a release from a deflected state); default at rest at the pose.
    """
    refuse_bodies(system, "the nonlinear transient (--nonlinear)")
    warn_if_active(system)
    from scipy.integrate import solve_ivp

    if not 1e-12 <= rtol <= 1e-3:
        raise InputError(f"rtol {rtol:g} (--rtol) must be in [1e-12, 1e-3]")
    eq, point, model = _equations(system, case, history)
    n, nz = eq.n, eq.a.shape[0]
    y0 = np.zeros(2 * n + nz)
    if initial_displacement is not None:
        y0[:n] = np.asarray(initial_displacement, dtype=float).reshape(6)[eq.keep]
    if initial_velocity is not None:
        y0[n : 2 * n] = np.asarray(initial_velocity, dtype=float).reshape(6)[eq.keep]
    events = _stop_events(eq, model)
    atol = rtol * ABS_SCALE
    t0, t1 = float(history.time_s[0]), float(history.time_s[-1])
    sol = solve_ivp(
        eq.rhs, (t0, t1), y0, method="Radau", jac=eq.jacobian, rtol=rtol, atol=atol, dense_output=True,
        events=[e for *_, e in events] or None,
    )  # fmt: skip
    if not sol.success:
        raise NumericalError(f"the nonlinear transient failed at t = {sol.t[-1]:.6g} s: {sol.message}")
    if sol.t.size - 1 > MAX_STEPS:
        raise NumericalError(f"the integrator took more than {MAX_STEPS} steps")
    times = history.time_s
    states = np.asarray(sol.sol(times), dtype=float).T
    q = np.zeros((times.size, 6))
    v = np.zeros((times.size, 6))
    q[:, eq.keep] = states[:, :n]
    v[:, eq.keep] = states[:, n : 2 * n]
    forces = np.array([eq.axis_forces(y)[0] for y in states])
    deflection = eq.delta0[None, :] + states[:, :n] @ eq.t.T
    n_m = len(system.mounts)
    if not (np.all(np.isfinite(forces)) and np.all(np.isfinite(q))):
        raise NumericalError("the nonlinear transient produced a value that is not finite")
    turn = float(np.max(np.abs(q[:, 3:]), initial=0.0))
    if turn > MAX_TRANSIENT_ROTATION:
        raise InputError(
            f"the body turns by {np.degrees(turn):.4g} deg from the pose of load case {point.case!r}, more "
            f"than the {np.degrees(MAX_TRANSIENT_ROTATION):.3g} deg within which the kinematics linearised "
            "about that pose hold; lower the load (or check its units)"
        )
    travel = float(np.max(np.abs(deflection), initial=0.0))
    if travel > MAX_OPERATING_DEFLECTION:
        raise InputError(
            f"a mount deflects by {1e3 * travel:.4g} mm during the transient, more than "
            f"{1e3 * MAX_OPERATING_DEFLECTION:g} mm; lower the load (or check its units)"
        )
    contacts = []
    for k, (label, side, clearance, event) in enumerate(events):
        crossings = np.asarray(sol.t_events[k], dtype=float)
        engaged0 = event(t0, y0) > 0
        edges = np.concatenate([[t0], crossings, [t1]])
        state, engaged = engaged0, 0.0
        for lo, hi in pairwise(edges.tolist()):
            if state:
                engaged += hi - lo
            state = not state
        first = t0 if engaged0 else (float(crossings[0]) if crossings.size else None)
        contacts.append(StopContact(label, side, clearance, first, float(engaged)))  # type: ignore[arg-type]
    emap = axis_matrix(point.system)
    axis_force = forces.reshape(times.size, n_m, 3)
    return NonlinearTransient(
        case=point.case,
        time_s=times.copy(),
        response=q,
        velocity=v,
        load=history.load.copy(),
        mount_names=tuple(m.name for m in system.mounts),
        deflection=deflection.reshape(times.size, n_m, 3),
        axis_force=axis_force,
        mount_force=np.asarray(mount_forces(emap, forces).real, dtype=float),
        peak_force=np.max(np.abs(axis_force), axis=0),
        peak_deflection=np.max(np.abs(deflection.reshape(times.size, n_m, 3)), axis=0),
        stops=tuple(contacts),
        steps=int(sol.t.size - 1),
        evaluations=int(sol.nfev),
    )
