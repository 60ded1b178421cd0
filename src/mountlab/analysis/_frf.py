"""Frequency response: Method I (direct inversion), vectorised over the frequency grid, and the modal
Methods II and III (kernel in :mod:`mountlab.analysis._modal_frf`).

Only the CG response is computed by :func:`frf`, unless the mount forces are asked for in the call
(``mount_forces=True``: a modal method then computes them in the same kernel pass); mount forces and
body-point displacements are otherwise computed on first access of the result's attribute and cached (see
:class:`FrequencyResponse`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._base import base_follow, base_load
from mountlab.analysis._common import warn_if_active
from mountlab.assembly import (
    FREQUENCY_BLOCK,
    ForceKernel,
    axis_matrix,
    block_matmul,
    body_blocks,
    general_stiffnesses,
    load_vector,
    mass_matrix,
    point_displacements,
    stiffness_split,
    target_map,
)
from mountlab.errors import InputError, MethodError, NumericalError
from mountlab.model.system import DOF_NAMES, System

__all__ = ["FRF_METHODS", "FrequencyResponse", "check_frequency_grid", "frequency_grid", "frf"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

FrfMethod = Literal["direct", "mechanical", "tf", "tf-paper", "I", "II", "II-paper", "III"]
FRF_METHODS: tuple[str, ...] = ("direct", "mechanical", "tf", "tf-paper")


def _read_only(values: NDArray[Any]) -> NDArray[Any]:
    values.flags.writeable = False
    return values


def _first_bad(f_hz: FloatArray, values: NDArray[Any]) -> float | None:
    """The first frequency [Hz] at which ``values`` (leading axis = frequency) is not finite, or None."""
    if np.isfinite(np.sum(values)):  # one pass; a NaN or inf anywhere makes the sum non-finite
        return None
    finite = np.isfinite(values).reshape(values.shape[0], -1).all(axis=1)
    return None if bool(finite.all()) else float(f_hz[int(np.argmin(finite))])


@dataclass(frozen=True, eq=False)
class _Outputs:
    """What the outputs on request are computed from (private to :class:`FrequencyResponse`)."""

    system: System
    f_hz: FloatArray
    q: ComplexArray
    points: dict[str, FloatArray]
    mount_force: ComplexArray | None = None  # computed in the call (frf(..., mount_forces=True))
    base: ComplexArray | None = None  # R q_g(ω) under base excitation (q is then the relative response)
    targets: ComplexArray | None = None  # computed in the call (a measured receiver's, by FBS)


def _forces_undefined(f_hz: float) -> NumericalError:
    return NumericalError(
        f"the mount forces are undefined at {f_hz:.6g} Hz (an element pole on the imaginary axis); "
        "add damping to that element or leave that frequency out"
    )


def _checked(f_hz: FloatArray, forces: ComplexArray) -> ComplexArray:
    bad = _first_bad(f_hz, forces)
    if bad is not None:
        raise _forces_undefined(bad)
    return _read_only(forces)


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """Steady-state harmonic response to the system's excitation f e^{jωt}.

    Only the CG response is computed by :func:`frf` (and the mount forces, with ``mount_forces=True``).
    ``point_displacement``, ``point_acceleration`` and ``mount_force`` are computed on first access and
    cached (``functools.cached_property`` on
    this frozen dataclass), so a caller that needs only the CG response pays only for that, and one that
    reads an output twice pays once. Every array the result returns is read-only, and every value is
    finite: an output that cannot be (an element pole on the grid) raises
    :class:`~mountlab.errors.NumericalError` when it is first accessed.

    Attributes
    ----------
    method : str
    f_hz : ndarray, shape (n,) [Hz]
    response : ndarray, shape (n, 6) complex [m, rad per unit excitation]
        CG displacement q(ω) = [x, y, z, θx, θy, θz] of the first body.
    body_names : tuple of str
    body_responses : ndarray, shape (n, n_bodies, 6) complex
        Every body's CG displacement (``body_responses[:, 0]`` is ``response``).
    point_names : tuple of str
    point_displacement : ndarray, shape (n, n_points, 3) complex [m]
        [I, L(r_p)] q(ω) of each named point of the first body (translation plus rotation × r_p).
    point_acceleration : ndarray, shape (n, n_points, 3) complex [m/s²]
        −ω² times the point displacement.
    mount_names : tuple of str
    mount_force : ndarray, shape (n, n_mounts, 3) complex [N]
        Force each mount transmits to the base (to its second body), global x, y, z: K_j(jω) times each
        element's deflection t_j q(ω), in every method (exact in steady state).
    target_names : tuple of str
    target_responses : ndarray, shape (n, n_targets) complex [m per unit excitation]
        Each target's displacement (a receiver node's translation along its global axis).
    """

    method: str
    f_hz: FloatArray
    response: ComplexArray
    point_names: tuple[str, ...]
    mount_names: tuple[str, ...]
    _outputs: _Outputs = field(repr=False)
    body_names: tuple[str, ...] = ("body",)
    relative: bool = False

    @cached_property
    def body_responses(self) -> ComplexArray:
        """Every body's CG displacement, shape (n, n_bodies, 6) complex: absolute, or relative to the base
        with ``relative`` (the same without base excitation)."""
        q = self._outputs.q
        base = self._outputs.base
        if base is not None and not self.relative:
            q = q + base
        return _read_only(np.array(body_blocks(q, len(self.body_names)), dtype=complex))

    @cached_property
    def base_responses(self) -> ComplexArray:
        """Under base excitation, each body's motion if it followed the ground rigidly, shape
        (n, n_bodies, 6) complex (zeros otherwise); transmissibility is ``body_responses`` over it."""
        src = self._outputs
        base = np.zeros_like(src.q) if src.base is None else src.base
        return _read_only(np.array(body_blocks(base, len(self.body_names)), dtype=complex))

    @property
    def target_names(self) -> tuple[str, ...]:
        """The system's targets (receiver node translations along a global axis)."""
        return tuple(t.name for t in self._outputs.system.targets)

    @cached_property
    def target_responses(self) -> ComplexArray:
        """Each target's displacement per unit excitation, shape (n, n_targets) complex [m]: absolute, or
        relative to the base with ``relative`` (computed on first access)."""
        src = self._outputs
        if src.targets is not None:
            return src.targets
        q = src.q if src.base is None or self.relative else src.q + src.base
        return _read_only(np.asarray(q @ target_map(src.system).T.astype(complex), dtype=complex))

    @property
    def omega(self) -> FloatArray:
        return _read_only(2.0 * np.pi * self.f_hz)

    @cached_property
    def point_displacement(self) -> ComplexArray:
        """[I, L(r_p)] q(ω) per named point, shape (n, n_points, 3) [m], computed on first access."""
        _, values = point_displacements(self._outputs.points, self.response)
        return _read_only(np.asarray(values, dtype=complex))

    @cached_property
    def point_acceleration(self) -> ComplexArray:
        """−ω² times the point displacement, shape (n, n_points, 3) [m/s²], computed on first access."""
        return _read_only(
            np.asarray(-(self.omega**2)[:, None, None] * self.point_displacement, dtype=complex)
        )

    @cached_property
    def mount_force(self) -> ComplexArray:
        """Force each mount transmits to the base, shape (n, n_mounts, 3) [N], computed on first access.

        Unless :func:`frf` computed it (``mount_forces=True``). Either way the forces are
        Σ_k (jω)^k A_k q + K_g(jω) t_g q from the CG response, block by block
        (:class:`~mountlab.assembly.ForceKernel`); asked for in the call, a modal method computes them
        in the same pass as q, each block while it is in cache. The array is a view of a
        (n_mounts·3, n) one: each component's series is contiguous.

        Raises
        ------
        NumericalError
            An element's K_j(jω) is not finite on the grid (a pole on the imaginary axis).
        """
        src = self._outputs
        if src.mount_force is not None:
            return src.mount_force
        kernel = ForceKernel(src.system, min(FREQUENCY_BLOCK, max(self.f_hz.size, 1)))
        return _checked(self.f_hz, kernel.forces(src.q, self.omega))

    def dof(self, name: str) -> ComplexArray:
        return _read_only(np.array(self.response[:, DOF_NAMES.index(name)], dtype=complex))

    def bodies_to_dict(self) -> dict[str, dict[str, dict[str, list[float]]]]:
        """``{BODY: {DOF: {re, im}}}`` of every body's CG response (``frf --json``'s ``bodies``)."""
        values = self.body_responses
        return {
            body: {
                dof: {"re": values[:, b, i].real.tolist(), "im": values[:, b, i].imag.tolist()}
                for i, dof in enumerate(DOF_NAMES)
            }
            for b, body in enumerate(self.body_names)
        }

    def base_to_dict(self) -> dict[str, Any]:
        """``relative`` and ``base``: ``{BODY: {DOF: {re, im}}}`` of the rigid follow-up (base excitation)."""
        values = self.base_responses
        base = {
            body: {
                dof: {"re": values[:, b, i].real.tolist(), "im": values[:, b, i].imag.tolist()}
                for i, dof in enumerate(DOF_NAMES)
            }
            for b, body in enumerate(self.body_names)
        }
        return {"relative": self.relative, "base": base}

    def targets_to_dict(self) -> dict[str, dict[str, list[float]]]:
        """``{TARGET: {re, im}}`` of every target's displacement (``frf --json``'s ``targets``)."""
        values = self.target_responses
        return {
            name: {"re": values[:, k].real.tolist(), "im": values[:, k].imag.tolist()}
            for k, name in enumerate(self.target_names)
        }

    def to_dict(self) -> dict[str, Any]:
        def cplx(values: ComplexArray) -> dict[str, list[float]]:
            return {"re": values.real.tolist(), "im": values.imag.tolist()}

        out: dict[str, Any] = {
            "method": self.method,
            "frequency_hz": self.f_hz.tolist(),
            "response": {name: cplx(self.response[:, i]) for i, name in enumerate(DOF_NAMES)},
        }
        if len(self.body_names) > 1:
            out["bodies"] = self.bodies_to_dict()
        if self._outputs.base is not None:
            out |= self.base_to_dict()
        if self.target_names:
            out["targets"] = {
                name: cplx(self.target_responses[:, k]) for k, name in enumerate(self.target_names)
            }
        if self.point_names:
            out["points"] = {
                name: {ax: cplx(self.point_displacement[:, p, a]) for a, ax in enumerate("xyz")}
                for p, name in enumerate(self.point_names)
            }
        out["mount_force"] = {
            name: {ax: cplx(self.mount_force[:, m, a]) for a, ax in enumerate("xyz")}
            for m, name in enumerate(self.mount_names)
        }
        return out


# Highest frequency [Hz] of an analysis grid: the CLI's bound for any number option; omega^4 stays finite.
MAX_GRID_FREQUENCY_HZ = 1.0e12


def check_frequency_grid(f_hz: ArrayLike, what: str = "frequency grid") -> FloatArray:
    """Return the grid as a float array, or raise InputError if it is empty, reversed, negative or not finite."""
    try:
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"the {what} holds a value that is not a number; give frequencies in Hz") from None
    if f.ndim != 1:
        raise InputError(f"the {what} has shape {f.shape}; give a one-dimensional list of frequencies in Hz")
    if f.size == 0:
        raise InputError(f"the {what} is empty; give at least one frequency in Hz")
    # One pass for a valid grid: strictly increasing from a finite f[0] >= 0 to a finite end has no NaN
    # (a NaN difference fails the test) and no inf; any failure falls through to the checks that name it.
    if f[0] >= 0 and f[-1] <= MAX_GRID_FREQUENCY_HZ and (f.size == 1 or bool(np.all(f[1:] > f[:-1]))):
        return f
    if not np.all(np.isfinite(f)):
        raise InputError(f"the {what} holds a value that is not a finite number")
    if f.max() > MAX_GRID_FREQUENCY_HZ:
        raise InputError(
            f"the {what} reaches {f.max():.3g} Hz, above the bound of {MAX_GRID_FREQUENCY_HZ:g} Hz (the "
            "response would overflow); give lower frequencies"
        )
    if np.any(f < 0):
        raise InputError(f"the {what} holds a negative frequency ({f.min():.6g} Hz); frequencies are >= 0 Hz")
    if f.size > 1 and np.any(np.diff(f) <= 0):
        raise InputError(f"the {what} is not strictly increasing; give frequencies from low to high")
    return f


def frequency_grid(fmin_hz: float, fmax_hz: float, points: int, spacing: Literal["lin", "log"]) -> FloatArray:
    """A frequency grid [Hz] from fmin to fmax, checked."""
    if points < 1:
        raise InputError(f"--points is {points}; give at least 1 point")
    if not (np.isfinite(fmin_hz) and np.isfinite(fmax_hz)):
        raise InputError("--fmin and --fmax must be finite numbers")
    if fmin_hz < 0:
        raise InputError(f"--fmin is {fmin_hz:g} Hz; frequencies must be >= 0 Hz")
    if fmax_hz < fmin_hz or (points > 1 and fmax_hz == fmin_hz):
        raise InputError(
            f"--fmax ({fmax_hz:g} Hz) must be above --fmin ({fmin_hz:g} Hz); the grid would be empty or reversed"
        )
    if spacing == "log":
        if fmin_hz <= 0:
            raise InputError("--spacing log needs --fmin > 0 Hz")
        f = np.geomspace(fmin_hz, fmax_hz, points)
    else:
        f = np.linspace(fmin_hz, fmax_hz, points)
    return check_frequency_grid(f)


def _undefined(f_hz: float) -> NumericalError:
    return NumericalError(
        f"the response is undefined at {f_hz:.6g} Hz (a resonance without damping, or an element "
        "pole on the imaginary axis); add damping or leave that frequency out"
    )


def direct_response(
    system: System, f_hz: FloatArray, force: FloatArray, block: int = FREQUENCY_BLOCK
) -> tuple[ComplexArray, ComplexArray]:
    """Method I: q(ω) = [−ω²M + K(ω) + jωC(ω)]⁻¹ f, exact, by batched LU solves over blocks of frequency.

    Elements with K(s) = k + c s + m s² enter as three constant matrices; only the others are evaluated
    on the grid, and their K_j(jω) (n, n_general) is returned with q for the mount forces.
    """
    omega = 2.0 * np.pi * f_hz
    split = stiffness_split(system)
    kg = general_stiffnesses(system, split, omega)
    bad = _first_bad(f_hz, kg)
    if bad is not None:
        raise _undefined(bad)
    keep = system.dof_indices
    nk = keep.size
    ix = np.ix_(keep, keep)
    tg = axis_matrix(system).vectors[split.general][:, keep]  # (n_general, nk)
    n_gen = tg.shape[0]
    # D(ω) = Σ_general K_j t_j t_jᵀ + K0 − ω² M0 + jω C0 as one real product per block on interleaved
    # (re, im) storage: [K_j (re, im) ..., 1, −ω², ω] (n, 2 n_gen + 3) @ (2 n_gen + 3, 2 nk²).
    maps = np.zeros((2 * n_gen + 3, nk * nk, 2))
    outer = np.einsum("ja,jb->jab", tg, tg).reshape(n_gen, nk * nk)
    maps[0 : 2 * n_gen : 2, :, 0] = outer  # Re K_j -> Re D
    maps[1 : 2 * n_gen : 2, :, 1] = outer  # Im K_j -> Im D
    preload = 0.0 if system.geometric_stiffness is None else system.geometric_stiffness  # asymmetric
    maps[2 * n_gen, :, 0] = (split.stiffness + preload)[ix].ravel()
    maps[2 * n_gen + 1, :, 0] = (mass_matrix(system) + split.mass)[ix].ravel()
    maps[2 * n_gen + 2, :, 1] = split.damping[ix].ravel()
    maps_flat = maps.reshape(2 * n_gen + 3, 2 * nk * nk)
    kg_flat = kg.view(float)
    rhs = force[keep].astype(complex)
    n_q = system.n_coordinates
    q = np.zeros((omega.size, n_q), dtype=complex)
    size = min(block, omega.size)
    dyn = np.empty((size, nk, nk), dtype=complex)
    terms = np.empty((size, 2 * n_gen + 3))
    terms[:, 2 * n_gen] = 1.0
    for lo in range(0, omega.size, block):
        w = omega[lo : lo + block]
        n = w.size
        d = dyn[:n]
        x = terms[:n]
        x[:, : 2 * n_gen] = kg_flat[lo : lo + n]
        np.multiply(w, w, out=x[:, 2 * n_gen + 1])
        np.negative(x[:, 2 * n_gen + 1], out=x[:, 2 * n_gen + 1])
        x[:, 2 * n_gen + 2] = w
        block_matmul(x, maps_flat, d.view(float).reshape(n, 2 * nk * nk))
        try:
            solved = np.linalg.solve(d, np.broadcast_to(rhs[None, :, None], (n, nk, 1)))[..., 0]
        except np.linalg.LinAlgError:
            for i in range(n):  # find the singular one to name it
                try:
                    np.linalg.solve(d[i], rhs)
                except np.linalg.LinAlgError:
                    raise _undefined(float(f_hz[lo + i])) from None
            raise _undefined(float(f_hz[lo])) from None  # the batch failed though no single one did
        if nk == n_q:
            q[lo : lo + n] = solved
        else:
            q[lo : lo + n, keep] = solved
    return q, kg


def frf(
    system: System,
    f_hz: ArrayLike,
    method: FrfMethod = "direct",
    *,
    points: Mapping[str, ArrayLike] | None = None,
    mount_forces: bool = False,
    relative: bool = False,
) -> FrequencyResponse:
    """Frequency response to the system's excitation (loads, or a harmonic base motion).

    Parameters
    ----------
    system : System
    f_hz : array_like, shape (n,) [Hz]
        Strictly increasing, non-negative.
    method : {"direct", "mechanical", "tf", "tf-paper"} or an alias ("I", "III", "II", "II-paper")
        ``"direct"`` (Method I): q(ω) = [−ω²M + K(ω) + jωC(ω)]⁻¹ f with every element's K(jω) (Eq. 1).
        The others: modal superposition p = U (jωI − Λ)⁻¹ Vᵀ G of the extended system's complex modes
        (Eq. 33 as corrected in paper notes item 10). Mount forces are K_j(jω) times the element
        deflection in every method (exact in steady state).
    points : mapping of name to position, shape (3,) [m] relative to the CG, optional
        Body points (of the first body) whose displacement is reported.
    mount_forces : bool, default False
        Compute the mount forces in this call rather than on first access of
        ``FrequencyResponse.mount_force``. The values are the same either way (to rounding); a modal
        method then computes them in the same pass of its kernel as the CG response, which is cheaper
        than the separate pass of a first access. An element pole on the grid then raises here.
    relative : bool
        Under base excitation (``excitation.base``), report the responses relative to the base's rigid
        motion instead of absolute ones (:mod:`mountlab.analysis._base`).

    Returns
    -------
    FrequencyResponse
        With the CG response; point displacements, and mount forces unless asked for, are computed on
        first access.

    Raises
    ------
    NumericalError
        The response is not finite somewhere on the grid (undamped resonance, element pole, singular
        dynamic stiffness), or the eigensolution of a modal method failed.
    """
    warn_if_active(system)
    from mountlab.assembly import METHOD_ALIASES

    name = METHOD_ALIASES.get(method, method)
    if name not in FRF_METHODS:
        raise MethodError(
            f"unknown frequency-response method {method!r}; use one of {', '.join(FRF_METHODS)}"
        )
    f = np.array(check_frequency_grid(f_hz), dtype=float)  # a copy: the result's grid is read-only
    if system.measured_receivers:  # FRFs, no coordinates: Method I by FBS
        from mountlab.analysis._receiver_fbs import fbs_frequency_response

        return fbs_frequency_response(system, f, name, points, relative)
    base = system.excitation.base
    force = load_vector(system) if base is None else base_load(system)
    if not np.any(force):
        raise InputError(
            "the system has no excitation; add 'excitation: {torque: [1 N*m, 0 N*m, 0 N*m]}' (or a force)"
        )
    if relative and base is None:
        raise InputError("relative responses (--relative) need a base excitation (excitation.base)")
    follow = None if base is None else base_follow(system, f)
    positions = {str(key): np.array(value, dtype=float).reshape(3) for key, value in (points or {}).items()}
    forces: ComplexArray | None = None
    finite = False
    if name == "direct":
        q, _ = direct_response(system, f, force)
    else:
        from mountlab.analysis._complex import eigensolution
        from mountlab.analysis._modal_frf import (
            MODAL_BLOCK,
            body_response_finite,
            modal_response_and_forces,
            response_and_forces,
        )
        from mountlab.assembly import extended_system

        sol = eigensolution(extended_system(system, name))
        if mount_forces:
            # The forces as more outputs of the same pole-residue form where that is exact (mechanical,
            # tf), else the force kernel on each block of q.
            together = modal_response_and_forces(sol, system, 2.0 * np.pi * f, force)
            if together is not None:
                q, forces, finite = together
            else:
                kernel = ForceKernel(system, min(MODAL_BLOCK, f.size))
                q, forces, finite, forces_finite = response_and_forces(sol, 2.0 * np.pi * f, force, kernel)
                if finite and not forces_finite:
                    forces = _checked(f, forces)  # raises, naming the frequency
        else:
            q, finite = body_response_finite(sol, 2.0 * np.pi * f, force)
    # The modal kernel checked its blocks while they were in cache; search only if one was not finite.
    bad = None if name != "direct" and finite else _first_bad(f, q)
    if bad is not None:
        raise _undefined(bad)
    if mount_forces and forces is None:  # Method I: from q
        forces = _checked(f, ForceKernel(system, min(FREQUENCY_BLOCK, f.size)).forces(q, 2.0 * np.pi * f))
    shown = q if follow is None or relative else q + follow
    return FrequencyResponse(
        method=name,
        f_hz=_read_only(f),
        response=_read_only(shown[:, :6] if system.n_coordinates > 6 else shown),
        body_names=system.body_names,
        relative=relative,
        point_names=tuple(positions),
        mount_names=tuple(m.name for m in system.mounts),
        _outputs=_Outputs(
            system=system,
            f_hz=f,
            q=q,
            points=positions,
            base=follow,
            mount_force=None if forces is None else _read_only(forces),
        ),
    )
