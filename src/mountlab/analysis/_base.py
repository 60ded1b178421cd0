"""Base (ground) excitation in the frequency domain, by the relative formulation.

With the ground moving rigidly, q_g = [d; θ] at the system's origin, each body's rigid follow-up is
R q_g (body i: [I, L(c_i); 0, I] q_g, assembly), and every element's deflection is unchanged by the common
rigid motion: t_j R = g_j, the ground-side map of element j (zero for a mount between two bodies). So with
q = q_rel + R q_g the absolute equation (−ω²M + D(ω)) q = Σ_ground K_j t_j g_jᵀ q_g becomes

    (−ω²M + D(ω)) q_rel = ω² M R q_g = −M R a_g,

an ordinary load −M R a_g, constant for a base given by its acceleration amplitudes a_g (per unit amplitude,
harmonic): every method (I, II, III, modal or direct) solves it unchanged, and internal coordinates act on
the deflections as before (they are functions of δ, which the rigid motion leaves alone). The absolute
response adds R q_g with q_g = −a_g/ω².
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mountlab.assembly import assemble, mass_matrix
from mountlab.errors import InputError, MethodError
from mountlab.model.system import System

__all__ = ["base_follow", "base_load"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def base_load(system: System) -> FloatArray:
    """−M R a_g, shape (n_q,): the load of the relative formulation per unit base amplitude.

    A receiver with a rigid body follows the ground rigidly like a body (its elastic modes, orthogonal to
    rigid motion, stay at rest); one without is refused: its modes are those of a structure held at
    supports it does not name, so its rigid follow-up of the ground is not known.
    """
    base = system.excitation.base
    assert base is not None
    held = [r.name for r in system.receivers if r.rigid_body is None]
    if held:
        raise MethodError(
            f"base excitation needs each receiver's rigid body; {', '.join(held)} has none (its modes are of a "
            "structure held at unknown supports): add 'rigid_body: {mass, inertia, cg}' to its modal data, or "
            "excite by loads"
        )
    follow = assemble(system).rigid_follow
    return np.asarray(-(mass_matrix(system) @ (follow @ base.generalized)), dtype=float)


def base_follow(system: System, f_hz: FloatArray) -> ComplexArray:
    """R q_g(ω), shape (n, n_q): each body's motion if it followed the ground rigidly [m, rad];
    q_g = −a_g/ω² (harmonic, per unit acceleration amplitude)."""
    base = system.excitation.base
    assert base is not None
    omega = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    if np.any(omega <= 0):
        raise InputError(
            "base excitation is given by accelerations, whose displacement −a/ω² is unbounded at 0 Hz; "
            "start the frequency grid above 0 Hz (--fmin > 0)"
        )
    follow = assemble(system).rigid_follow @ base.generalized
    return np.asarray(-follow[None, :] / (omega**2)[:, None], dtype=complex)
