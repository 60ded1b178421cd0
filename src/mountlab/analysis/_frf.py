"""Frequency response: Method I (direct inversion), vectorised over the frequency grid."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._common import warn_if_active
from mountlab.assembly import (
    axis_matrix,
    dynamic_stiffness_matrix,
    element_stiffnesses,
    mass_matrix,
    mount_forces,
    point_displacements,
)
from mountlab.errors import InputError, MethodError, NumericalError
from mountlab.model.system import DOF_NAMES, System

__all__ = ["FRF_METHODS", "FrequencyResponse", "check_frequency_grid", "frequency_grid", "frf"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

FrfMethod = Literal["direct", "mechanical", "tf", "tf-paper", "I", "II", "II-paper", "III"]
FRF_METHODS: tuple[str, ...] = ("direct", "mechanical", "tf", "tf-paper")


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """Steady-state harmonic response to the system's excitation f e^{jωt}.

    Attributes
    ----------
    method : str
    f_hz : ndarray, shape (n,) [Hz]
    response : ndarray, shape (n, 6) complex [m, rad per unit excitation]
        CG displacement q(ω) = [x, y, z, θx, θy, θz].
    point_names : tuple of str
    point_displacement : ndarray, shape (n, n_points, 3) complex [m]
    mount_names : tuple of str
    mount_force : ndarray, shape (n, n_mounts, 3) complex [N]
        Force each mount transmits to the base, global x, y, z.
    """

    method: str
    f_hz: FloatArray
    response: ComplexArray
    point_names: tuple[str, ...]
    point_displacement: ComplexArray
    mount_names: tuple[str, ...]
    mount_force: ComplexArray

    @property
    def omega(self) -> FloatArray:
        return 2.0 * np.pi * self.f_hz

    @property
    def point_acceleration(self) -> ComplexArray:
        """−ω² times the point displacement, shape (n, n_points, 3) [m/s²]."""
        return np.asarray(-(self.omega**2)[:, None, None] * self.point_displacement, dtype=complex)

    def dof(self, name: str) -> ComplexArray:
        return np.asarray(self.response[:, DOF_NAMES.index(name)], dtype=complex)

    def to_dict(self) -> dict[str, Any]:
        def cplx(values: ComplexArray) -> dict[str, list[float]]:
            return {"re": values.real.tolist(), "im": values.imag.tolist()}

        out: dict[str, Any] = {
            "method": self.method,
            "frequency_hz": self.f_hz.tolist(),
            "response": {name: cplx(self.response[:, i]) for i, name in enumerate(DOF_NAMES)},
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


def check_frequency_grid(f_hz: ArrayLike, what: str = "frequency grid") -> FloatArray:
    """Return the grid as a float array, or raise InputError if it is empty, reversed, negative or not finite."""
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if f.ndim != 1 or f.size == 0:
        raise InputError(f"the {what} is empty; give at least one frequency in Hz")
    if not np.all(np.isfinite(f)):
        raise InputError(f"the {what} holds a value that is not a finite number")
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


def assemble_outputs(
    system: System,
    omega: FloatArray,
    q: ComplexArray,
    element_k: ComplexArray,
    points: Mapping[str, ArrayLike] | None,
) -> tuple[tuple[str, ...], ComplexArray, ComplexArray]:
    """Point displacements and transmitted mount forces from q(ω) and the element stiffnesses K_j(jω)."""
    names, point_disp = point_displacements(points, q)
    emap = axis_matrix(system)
    vectors = emap.vectors.T
    # Real matrix products on real and imaginary parts: several times faster than complex einsum.
    deflection = (q.real @ vectors) + 1j * (q.imag @ vectors)  # (F, n_el)
    force_el = element_k * deflection
    mount_force = np.asarray(mount_forces(emap, force_el), dtype=complex)
    return names, point_disp, mount_force


def frf(
    system: System,
    f_hz: ArrayLike,
    method: FrfMethod = "direct",
    *,
    points: Mapping[str, ArrayLike] | None = None,
) -> FrequencyResponse:
    """Frequency response to the system's excitation.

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
        Body points whose displacement is reported.
    """
    warn_if_active(system)
    from mountlab.extended import METHOD_ALIASES

    name = METHOD_ALIASES.get(method, method)
    if name not in FRF_METHODS:
        raise MethodError(
            f"unknown frequency-response method {method!r}; use one of {', '.join(FRF_METHODS)}"
        )
    f = check_frequency_grid(f_hz)
    force = system.excitation.generalized
    if not np.any(force):
        raise InputError(
            "the system has no excitation; add 'excitation: {torque: [1 N*m, 0 N*m, 0 N*m]}' (or a force)"
        )
    omega = 2.0 * np.pi * f
    if name == "direct":
        kj = element_stiffnesses(system, omega)
        keep = system.dof_indices
        dyn = dynamic_stiffness_matrix(system, omega, element_k=kj)
        if keep.size < 6:
            dyn = dyn[:, keep][:, :, keep]
        dyn -= (omega**2)[:, None, None] * mass_matrix(system)[np.ix_(keep, keep)][None, :, :]
        rhs = np.broadcast_to(force[keep].astype(complex)[None, :, None], (omega.size, keep.size, 1))
        q = np.zeros((omega.size, 6), dtype=complex)
        try:
            q[:, keep] = np.linalg.solve(dyn, rhs)[..., 0]
        except np.linalg.LinAlgError:
            q[:] = np.nan
    else:
        from mountlab.analysis._complex import eigensolution, modal_response
        from mountlab.extended import extended_system

        q, _ = modal_response(eigensolution(extended_system(system, name)), omega, force)
        kj = element_stiffnesses(system, omega)
    bad = ~(np.all(np.isfinite(q), axis=1) & np.all(np.isfinite(kj), axis=1))
    if np.any(bad):
        raise NumericalError(
            f"the response is undefined at {f[bad][0]:.6g} Hz (a resonance without damping, or an element "
            "pole on the imaginary axis); add damping or leave that frequency out"
        )
    names, point_disp, mount_force = assemble_outputs(system, omega, q, kj, points)
    return FrequencyResponse(
        method=name,
        f_hz=f,
        response=q,
        point_names=names,
        point_displacement=point_disp,
        mount_names=tuple(m.name for m in system.mounts),
        mount_force=mount_force,
    )
