"""Mechanical models fitted to measured K(jω): the hydraulic mount of Eq. 3 and a generalised Maxwell chain.

Both are bounded nonlinear least squares (``scipy.optimize.least_squares``, trust-region reflective) on the
logarithms of the parameters, so that every parameter stays positive and parameters of very different size
are equally scaled. The residual is the relative complex error (K_model − K)/|K|, stacked as real and
imaginary parts, with analytic Jacobians. Relative standard errors come from the Jacobian at the solution,
σ_rel = sqrt(diag(s² (JᵀJ)⁻¹)), s² = SSE / (2n − p).

Hydraulic start (Eq. 3): K(s) = k_r + c_r s + k_M − k_M²/(m_M s² + c_M s + k_M) is d + e s + E(s)/D(s)
with two poles, so a vector fit of order 2 with terms d + e s gives it directly: D monic = s² + a₁s + a₀
with a₁ = c_M/m_M, a₀ = k_M/m_M; the remainder's constant e₀ = −k_M²/m_M = −k_M a₀, hence
k_M = −e₀/a₀, m_M = k_M/a₀, c_M = a₁ m_M, c_r = e and k_r = d − k_M. Values that come out non-positive
(data far from Eq. 3) are replaced by rough estimates from the data before the nonlinear fit.

Maxwell start: relaxation times τ_i = c_i/k_i log-spaced over the band; for fixed τ the model is linear in
k0 and k_i, which are then found by non-negative least squares.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares, nnls

from mountlab.fitting._vectfit import vector_fit
from mountlab.model.elements import Hydraulic, Maxwell

__all__ = ["MAX_BRANCHES", "MechanicalFit", "fit_hydraulic", "fit_maxwell"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Parameters may move this factor either way from the start (bounds of the least squares).
BOUND_FACTOR = 1e4
#: Most Maxwell branches tried when the number is chosen by the criterion.
MAX_BRANCHES = 6
#: Evaluation budget of one Maxwell least-squares fit (redundant branches otherwise creep for long).
MAX_EVALUATIONS = 200
#: Stop the branch search after this many counts without improvement of the criterion.
PATIENCE = 2


@dataclass(frozen=True, eq=False)
class MechanicalFit:
    """A fitted mechanical element with the relative standard error of each parameter."""

    element: Hydraulic | Maxwell
    relative_std: dict[str, float]
    rms: float
    notes: tuple[str, ...]
    criterion: dict[int, float]


def _relative_std(jac: FloatArray, residual: FloatArray, names: list[str]) -> dict[str, float]:
    dof = max(residual.size - jac.shape[1], 1)
    s2 = float(residual @ residual) / dof
    try:
        cov = s2 * np.linalg.inv(jac.T @ jac)
    except np.linalg.LinAlgError:
        return dict.fromkeys(names, float("inf"))
    return {n: float(np.sqrt(max(v, 0.0))) for n, v in zip(names, np.diag(cov), strict=True)}


def _bounds(x0: FloatArray) -> tuple[FloatArray, FloatArray]:
    span = np.log(BOUND_FACTOR)
    return x0 - span, x0 + span


# ---------------------------------------------------------------- hydraulic (Eq. 3)

_HYDRAULIC_NAMES = ["k_r", "c_r", "m_M", "c_M", "k_M"]


def _hydraulic_start(f_hz: FloatArray, K: ComplexArray) -> tuple[FloatArray, list[str]]:
    notes: list[str] = []
    omega = 2.0 * np.pi * f_hz
    try:
        model = vector_fit(f_hz, K, 2, terms="de", enforce_passivity=False).model
        a1, a0 = np.real(np.poly(model.poles))[1:]
        p1, p2 = model.poles
        r1, r2 = model.residues
        e0 = float(np.real(-(r1 * p2 + r2 * p1)))
        k_M = -e0 / a0
        m_M = k_M / a0
        c_M = a1 * m_M
        start = np.array([model.d - k_M, model.e, m_M, c_M, k_M], dtype=float)
    except (np.linalg.LinAlgError, ValueError, ArithmeticError):
        start = np.full(5, np.nan)
    # Rough estimates for anything the rational fit could not give (data far from Eq. 3).
    peak = int(np.argmax(K.imag / np.abs(K)))
    k_lo, k_hi = float(K.real[0]), float(K.real[-1])
    rough_kM = max(k_hi - k_lo, 0.2 * k_lo)
    rough_mM = rough_kM / omega[peak] ** 2
    rough = np.array(
        [
            max(k_lo, 1e-3 * np.abs(K).max()),
            max(K.imag[-1] / omega[-1] * 0.1, 1e-6 * np.abs(K).max() / omega[-1]),
            rough_mM,
            0.5 * np.sqrt(rough_kM * rough_mM),
            rough_kM,
        ]
    )
    bad = ~np.isfinite(start) | (start <= 0)
    if np.any(bad):
        notes.append(
            "start: the 2-pole rational fit gave non-positive "
            + ", ".join(n for n, b in zip(_HYDRAULIC_NAMES, bad, strict=True) if b)
            + "; rough estimates used"
        )
        start[bad] = rough[bad]
    return start, notes


def fit_hydraulic(f_hz: FloatArray, K: ComplexArray) -> MechanicalFit:
    """Fit (k_r, c_r, m_M, c_M, k_M) of Eq. 3 to K(j 2π f) [N/m] by bounded least squares on log-parameters."""
    f = np.asarray(f_hz, dtype=float)
    K = np.asarray(K, dtype=complex)
    s = 2j * np.pi * f
    w = 1.0 / np.abs(K)
    start, notes = _hydraulic_start(f, K)

    def parts(x: FloatArray) -> tuple[FloatArray, ComplexArray]:
        p = np.exp(x)
        k_r, c_r, m_M, c_M, k_M = p
        D = m_M * s**2 + c_M * s + k_M
        model = k_r + c_r * s + k_M - k_M**2 / D
        return p, model

    def residual(x: FloatArray) -> FloatArray:
        _, model = parts(x)
        r = (model - K) * w
        return np.concatenate([r.real, r.imag])

    def jacobian(x: FloatArray) -> FloatArray:
        p, _ = parts(x)
        _, _, m_M, c_M, k_M = p
        D = m_M * s**2 + c_M * s + k_M
        q = k_M**2 / D**2
        cols = np.column_stack([np.ones_like(s), s, q * s**2, q * s, 1.0 - 2.0 * k_M / D + q]) * p
        J = cols * w[:, None]
        return np.vstack([J.real, J.imag])

    x0 = np.log(start)
    lo, hi = _bounds(x0)
    sol = least_squares(residual, x0, jac=jacobian, bounds=(lo, hi), method="trf", xtol=1e-12, ftol=1e-12)
    at_bound = [
        n
        for n, v, a, b in zip(_HYDRAULIC_NAMES, sol.x, lo, hi, strict=True)
        if v <= a + 1e-9 or v >= b - 1e-9
    ]
    if at_bound:
        notes.append(
            f"parameter(s) {', '.join(at_bound)} at the bound (factor {BOUND_FACTOR:g} from the start)"
        )
    if not sol.success:
        notes.append(f"least squares: {sol.message}")
    p = np.exp(sol.x)
    element = Hydraulic(k_r=float(p[0]), c_r=float(p[1]), m_M=float(p[2]), c_M=float(p[3]), k_M=float(p[4]))
    rel = np.abs(element.dynamic_stiffness(2 * np.pi * f) - K) * w
    return MechanicalFit(
        element=element,
        relative_std=_relative_std(sol.jac, sol.fun, _HYDRAULIC_NAMES),
        rms=float(np.sqrt(np.mean(rel**2))),
        notes=tuple(notes),
        criterion={},
    )


# ---------------------------------------------------------------- generalised Maxwell chain


def _maxwell_once(
    f: FloatArray, K: ComplexArray, n: int
) -> tuple[Maxwell, dict[str, float], float, list[str]]:
    omega = 2.0 * np.pi * f
    s = 1j * omega
    w = 1.0 / np.abs(K)
    lo_w, hi_w = np.log(omega[0]), np.log(omega[-1])
    tau0 = 1.0 / np.exp(lo_w + (hi_w - lo_w) * (np.arange(n) + 0.5) / n)
    g = s[:, None] * tau0 / (1.0 + s[:, None] * tau0)
    basis = np.column_stack([np.ones_like(s), g]) * w[:, None]
    k_start, _ = nnls(np.vstack([basis.real, basis.imag]), np.concatenate([(K * w).real, (K * w).imag]))
    floor = 1e-3 * float(np.abs(K).max())
    k_start = np.where(k_start > 0, k_start, floor)
    x0 = np.log(np.concatenate([k_start, tau0]))
    lo, hi = _bounds(x0)

    def split(x: FloatArray) -> tuple[float, FloatArray, FloatArray]:
        p = np.exp(x)
        return float(p[0]), p[1 : n + 1], p[n + 1 :]

    def residual(x: FloatArray) -> FloatArray:
        k0, k, tau = split(x)
        model = k0 + np.sum(k * s[:, None] * tau / (1.0 + s[:, None] * tau), axis=1)
        r = (model - K) * w
        return np.concatenate([r.real, r.imag])

    def jacobian(x: FloatArray) -> FloatArray:
        k0, k, tau = split(x)
        st = s[:, None] * tau
        dk = k * st / (1.0 + st)
        dtau = k * st / (1.0 + st) ** 2
        J = np.column_stack([np.full(s.shape, k0, dtype=complex), dk, dtau]) * w[:, None]
        return np.vstack([J.real, J.imag])

    sol = least_squares(
        residual,
        x0,
        jac=jacobian,
        bounds=(lo, hi),
        method="trf",
        xtol=1e-12,
        ftol=1e-12,
        max_nfev=MAX_EVALUATIONS,
    )
    notes: list[str] = []
    if not sol.success:
        notes.append(f"least squares: {sol.message}")
    k0, k, tau = split(sol.x)
    order = np.argsort(tau)
    element = Maxwell(k0=k0, branches=tuple((float(k[i]), float(k[i] * tau[i])) for i in order))
    names = ["k0", *(f"k_{i + 1}" for i in range(n)), *(f"tau_{i + 1}" for i in range(n))]
    std = _relative_std(sol.jac, sol.fun, names)
    # Report per branch in the sorted order, with c_i = k_i τ_i (relative errors of k and τ combined
    # conservatively as independent).
    relative = {"k0": std["k0"]}
    for j, i in enumerate(order, start=1):
        sk, st = std[f"k_{i + 1}"], std[f"tau_{i + 1}"]
        relative[f"k_{j}"] = sk
        relative[f"c_{j}"] = float(np.hypot(sk, st))
    sse = float(sol.fun @ sol.fun)
    return element, relative, sse, notes


def fit_maxwell(f_hz: FloatArray, K: ComplexArray, branches: int | None = None) -> MechanicalFit:
    """Fit a Maxwell chain k0 + Σ k_i c_i s/(k_i + c_i s) to K(j 2π f) [N/m].

    ``branches`` is the number of spring-dashpot branches; if None it is chosen by BIC over
    1 ... :data:`MAX_BRANCHES`.
    """
    f = np.asarray(f_hz, dtype=float)
    K = np.asarray(K, dtype=complex)
    n_obs = 2 * f.size
    counts = [branches] if branches is not None else list(range(1, MAX_BRANCHES + 1))
    if any(n < 1 or 2 * n + 1 >= n_obs for n in counts):
        raise ValueError(f"{branches} branches are not possible with {f.size} points")
    scores: dict[int, float] = {}
    best: tuple[int, Maxwell, dict[str, float], list[str]] | None = None
    for n in counts:
        if best is not None and n - best[0] > PATIENCE:
            break
        element, relative, sse, notes = _maxwell_once(f, K, n)
        scores[n] = float(n_obs * np.log(max(sse, 1e-300) / n_obs) + np.log(n_obs) * (2 * n + 1))
        if best is None or scores[n] < scores[best[0]]:
            best = (n, element, relative, notes)
    assert best is not None
    _, element, relative, notes = best
    rel = np.abs(element.dynamic_stiffness(2 * np.pi * f) - K) / np.abs(K)
    return MechanicalFit(
        element=element,
        relative_std=relative,
        rms=float(np.sqrt(np.mean(rel**2))),
        notes=tuple(notes),
        criterion=scores,
    )
