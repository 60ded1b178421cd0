"""Focalized plane mounting (Sec. 8.1, Figs. 4 and 10): a symmetric pair of inclined mounts, Eqs. 35 and 38.

Geometry and signs (library coordinates, z up, positions relative to the CG): the mounts stand at
(±r_y, r_z), r_y > 0. Each mount's compressive axis (rate k_a) lies in the y-z plane, inclined by φ; the
shear axes (rate k_b = k_a / L_k) are x and the in-plane normal. For φ > 0 the axes of mounts below the CG
lean inward going up: the mount at +r_y has its compressive axis along (0, −sin φ, cos φ), the one at −r_y
along (0, sin φ, cos φ) (paper notes item 4). In a system file that is ``orientation: [±φ, 0, 0]``.

With g(φ, L_k) = (L_k − 1) tan φ / (L_k tan²φ + 1), the y-θx coupling of the pair about a point at height
z_e vanishes when r_z − z_e = −r_y g, so the elastic centre of the pair is at height

    z_e = r_z + r_y g(φ, L_k)                                             (Eq. 35)

The paper writes Eqs. 35 and 38 with r_z as the depth of the mounts below the CG (a positive number);
here r_z is signed, so its r_z is our −r_z. The roll mode decouples when z_e = 0 (Eq. 38):

    −r_z / r_y = g(φ, L_k).                                                (Eq. 38)

For given r_y, r_z and L_k, Eq. 38 is a quadratic in t = tan φ: ρ L_k t² − (L_k − 1) t + ρ = 0 with
ρ = −r_z / r_y. Its roots have the same sign and product 1/L_k; they are real when
|ρ| <= (L_k − 1) / (2 √L_k), the largest g any φ reaches (at tan φ = 1/√L_k).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

from mountlab.errors import InputError

__all__ = [
    "FocalSolution",
    "Focalization",
    "elastic_centre_height",
    "focal_ratio",
    "focalize",
]

FocalUnknown = Literal["phi", "r_z", "stiffness_ratio", "elastic_centre"]


@dataclass(frozen=True)
class FocalSolution:
    """One focalized (or checked) symmetric pair.

    Attributes
    ----------
    r_y : float [m]
        Half the lateral spacing (> 0).
    r_z : float [m]
        Height of the mounts relative to the CG (negative below).
    phi : float [rad]
        Inclination of the compressive axes (paper notes item 4 for the sense).
    stiffness_ratio : float
        L_k = k_a / k_b.
    elastic_centre_z : float [m]
        Height of the pair's elastic centre relative to the CG (Eq. 35); 0 for a focalized pair.
    roll_stiffness_per_rate : float [m^2/rad]
        k_θxθx of the pair divided by 2 k_a, r_y²/(L_k sin²φ + cos²φ) when focalized (Eq. 39 as corrected
        in paper notes item 11, per mount).
    """

    r_y: float
    r_z: float
    phi: float
    stiffness_ratio: float
    elastic_centre_z: float
    roll_stiffness_per_rate: float

    @property
    def phi_deg(self) -> float:
        """φ in degrees (for display)."""
        return math.degrees(self.phi)

    def to_dict(self) -> dict[str, Any]:
        return {
            "r_y_m": self.r_y,
            "r_z_m": self.r_z,
            "phi_rad": self.phi,
            "stiffness_ratio": self.stiffness_ratio,
            "elastic_centre_z_m": self.elastic_centre_z,
            "roll_stiffness_per_rate_m2": self.roll_stiffness_per_rate,
        }


@dataclass(frozen=True)
class Focalization:
    """Result of :func:`focalize`.

    Attributes
    ----------
    solved_for : {"phi", "r_z", "stiffness_ratio", "elastic_centre"}
        The unknown; ``"elastic_centre"`` when all three inputs were given (Eq. 35 only).
    solutions : tuple of FocalSolution
        One, or two when the quadratic for tan φ has two roots (smaller |φ| first).
    """

    solved_for: FocalUnknown
    solutions: tuple[FocalSolution, ...]

    def to_dict(self) -> dict[str, Any]:
        return {"solved_for": self.solved_for, "solutions": [s.to_dict() for s in self.solutions]}


def _check(r_y: float, phi: float | None, stiffness_ratio: float | None) -> None:
    if not (math.isfinite(r_y) and r_y > 0):
        raise InputError(f"r_y is {r_y!r} m; give the half spacing of the pair, a positive length")
    if phi is not None and not (math.isfinite(phi) and abs(phi) < math.pi / 2):
        raise InputError(f"phi is {phi!r} rad; give an inclination strictly between -90 and 90 degrees")
    if stiffness_ratio is not None and not (math.isfinite(stiffness_ratio) and stiffness_ratio > 0):
        raise InputError(f"L_k is {stiffness_ratio!r}; the stiffness ratio k_a/k_b must be positive")


def focal_ratio(phi: float, stiffness_ratio: float) -> float:
    """g(φ, L_k) = (L_k − 1) tan φ / (L_k tan²φ + 1) (right side of Eqs. 35 and 38).

    Parameters
    ----------
    phi : float [rad]
    stiffness_ratio : float
        L_k = k_a / k_b.
    """
    t = math.tan(phi)
    return (stiffness_ratio - 1.0) * t / (stiffness_ratio * t * t + 1.0)


def elastic_centre_height(r_y: float, r_z: float, phi: float, stiffness_ratio: float) -> float:
    """Height of the pair's elastic centre relative to the CG, z_e = r_z + r_y g(φ, L_k) [m] (Eq. 35).

    Parameters
    ----------
    r_y : float [m]
    r_z : float [m]
        Signed (negative below the CG).
    phi : float [rad]
    stiffness_ratio : float
    """
    _check(r_y, phi, stiffness_ratio)
    return r_z + r_y * focal_ratio(phi, stiffness_ratio)


def _solution(r_y: float, r_z: float, phi: float, stiffness_ratio: float) -> FocalSolution:
    s, c = math.sin(phi), math.cos(phi)
    # Roll stiffness of one mount, [−r_z, r_y] K_plane [−r_z, r_y]ᵀ / k_a, with K_plane = k_a w wᵀ + k_b n nᵀ.
    w_arm = r_z * s + r_y * c
    n_arm = -r_z * c + r_y * s
    return FocalSolution(
        r_y=r_y,
        r_z=r_z,
        phi=phi,
        stiffness_ratio=stiffness_ratio,
        elastic_centre_z=elastic_centre_height(r_y, r_z, phi, stiffness_ratio),
        roll_stiffness_per_rate=w_arm**2 + n_arm**2 / stiffness_ratio,
    )


def _solve_phi(r_y: float, r_z: float, lk: float) -> tuple[float, ...]:
    rho = -r_z / r_y
    if lk == 1.0:
        if rho == 0.0:
            raise InputError(
                "with L_k = 1 (equal compressive and shear rates) every inclination puts the elastic centre "
                "at the mounts' height, here the CG: phi is arbitrary"
            )
        raise InputError(
            "with L_k = 1 (equal compressive and shear rates) the elastic centre stays at the mounts' height "
            f"for every phi, so no inclination moves it to the CG from r_z = {r_z:g} m"
        )
    if rho == 0.0:
        return (0.0,)
    g_max = abs(lk - 1.0) / (2.0 * math.sqrt(lk))
    disc = (lk - 1.0) ** 2 - 4.0 * rho * rho * lk
    if disc < 0.0:
        raise InputError(
            f"no inclination focalizes the pair: |r_z|/r_y = {abs(rho):.6g} exceeds (L_k - 1)/(2 sqrt(L_k)) = "
            f"{g_max:.6g}, the largest elastic-centre lift per unit r_y that L_k = {lk:g} allows (at "
            f"tan phi = 1/sqrt(L_k)); raise L_k or move the mounts closer to the CG height"
        )
    root = math.sqrt(disc)
    # Both roots of ρ L t² − (L − 1) t + ρ = 0; the smaller one in the cancellation-free form 2ρ / (b + √Δ).
    b = lk - 1.0
    big = (b + math.copysign(root, b)) / (2.0 * rho * lk)
    small = 2.0 * rho / (b + math.copysign(root, b))
    roots = sorted({small, big}, key=abs)
    return tuple(math.atan(t) for t in roots)


def _solve_stiffness_ratio(r_y: float, r_z: float, phi: float) -> float:
    rho = -r_z / r_y
    t = math.tan(phi)
    if t == 0.0:
        if rho == 0.0:
            raise InputError("with phi = 0 and r_z = 0 the pair is focalized for every L_k: L_k is arbitrary")
        raise InputError(
            f"with phi = 0 the elastic centre stays at the mounts' height (r_z = {r_z:g} m) for every L_k; "
            "incline the mounts or put them at the CG height"
        )
    # ρ (L t² + 1) = (L − 1) t  ⇒  L = (t + ρ) / (t (1 − ρ t)).
    den = t * (1.0 - rho * t)
    lk = (t + rho) / den if den != 0.0 else math.inf
    if not (math.isfinite(lk) and lk > 0.0):
        raise InputError(
            f"no positive stiffness ratio focalizes the pair at phi = {math.degrees(phi):.6g} deg: "
            f"-r_z/r_y = {rho:.6g} would need L_k = {lk:.6g}; as L_k runs from 0 to infinity, "
            f"g(phi, L_k) runs from -tan(phi) = {-t:.6g} to 1/tan(phi) = {1.0 / t:.6g}, so change phi or r_z"
        )
    return lk


def focalize(
    r_y: float,
    *,
    r_z: float | None = None,
    phi: float | None = None,
    stiffness_ratio: float | None = None,
) -> Focalization:
    """Solve Eq. 38 for the one unknown among r_z, φ and L_k (or, given all three, evaluate Eq. 35).

    Parameters
    ----------
    r_y : float [m]
        Half the lateral spacing of the pair (> 0).
    r_z : float [m], optional
        Height of the mounts relative to the CG (negative below).
    phi : float [rad], optional
        Inclination, in (−π/2, π/2); sense as in the module docstring.
    stiffness_ratio : float, optional
        L_k = k_a / k_b > 0.

    Returns
    -------
    Focalization
        The focalized pair(s): two when the quadratic for tan φ has two distinct roots.

    Raises
    ------
    InputError
        Fewer than two of r_z, φ, L_k given; a value out of range; or no (or no unique) solution, with why.
    """
    _check(r_y, phi, stiffness_ratio)
    if r_z is not None and not math.isfinite(r_z):
        raise InputError(f"r_z is {r_z!r} m; give a finite height")
    missing = [
        name for name, v in (("r_z", r_z), ("phi", phi), ("stiffness_ratio", stiffness_ratio)) if v is None
    ]
    if len(missing) > 1:
        raise InputError(
            f"give two of r_z, phi and L_k (missing {', '.join(missing)}); the third is solved for"
        )
    if not missing:
        assert r_z is not None and phi is not None and stiffness_ratio is not None
        return Focalization("elastic_centre", (_solution(r_y, r_z, phi, stiffness_ratio),))
    if phi is None:
        assert r_z is not None and stiffness_ratio is not None
        phis = _solve_phi(r_y, r_z, stiffness_ratio)
        return Focalization("phi", tuple(_solution(r_y, r_z, p, stiffness_ratio) for p in phis))
    if r_z is None:
        assert stiffness_ratio is not None
        z = -r_y * focal_ratio(phi, stiffness_ratio)
        return Focalization("r_z", (_solution(r_y, z, phi, stiffness_ratio),))
    lk = _solve_stiffness_ratio(r_y, r_z, phi)
    return Focalization("stiffness_ratio", (_solution(r_y, r_z, phi, lk),))
