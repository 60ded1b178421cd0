"""Vector fitting of a measured K(jω) to a stable, passive rational model.

K(s) ≈ d + e s + Σ_i r_i / (s − p_i), real and complex-conjugate poles p_i, by Gustavsen and Semlyen's
pole relocation (IEEE Trans. Power Delivery 14 (1999) 1052-1061) in its relaxed form (Gustavsen, IEEE
TPWRD 21 (2006) 1587-1592), with the real basis for complex pairs. Unstable relocated poles are flipped
into the left half plane at every iteration. The least squares are weighted by 1/|K|: the fit minimises
the relative error, which is what is reported.

Passivity (Im K(jω) >= 0: the mount absorbs energy at every frequency) is enforced in the final residue
identification: with the poles fixed, Im K(jω) is linear in the residues, d and e, so the constraint on a
dense grid (:data:`PASSIVITY_F_MIN_HZ` to :data:`PASSIVITY_SPAN` times the top measured frequency,
:data:`PASSIVITY_POINTS_PER_DECADE` per decade) plus its two asymptotes (e >= 0 for ω → ∞, the slope of
Im K at ω = 0 non-negative) turns the fit into a linearly constrained least-squares problem, solved
exactly by Lawson and Hanson's LSI → LDP → NNLS reduction (Solving Least Squares Problems, 1974, ch. 23).
The result is then checked on a ten times denser grid and any violating frequency is added to the
constraints (at most :data:`PASSIVITY_REFINEMENTS` times).

The model order (number of poles) is given, or chosen by an information criterion (BIC by default) on the
weighted residual over orders 1 ... ``max_order``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import nnls

from mountlab.errors import NumericalError

__all__ = [
    "PASSIVITY_F_MIN_HZ",
    "PASSIVITY_POINTS_PER_DECADE",
    "PASSIVITY_SPAN",
    "PoleResidueModel",
    "VectorFit",
    "passivity_grid_hz",
    "vector_fit",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complexfloating[Any, Any]]

#: Lowest frequency [Hz] of the grid on which Im K >= 0 is enforced.
PASSIVITY_F_MIN_HZ = 0.01
#: The grid runs up to this multiple of the top measured frequency.
PASSIVITY_SPAN = 10.0
#: Grid density of the enforced constraint (the check grid is ten times denser).
PASSIVITY_POINTS_PER_DECADE = 50
#: Rounds of adding violating check-grid frequencies to the constraints.
PASSIVITY_REFINEMENTS = 5
#: Pole relocation iterations, and the relative pole change that ends them early.
MAX_ITERATIONS = 20
POLE_TOLERANCE = 1e-7
#: The criterion search stops after this many orders without improvement.
PATIENCE = 3
#: An RMS relative error below this ends the search: the data are rational of that order to round-off.
EXACT_FIT = 1e-12
#: A pole with |Im p| below this fraction of |p| is treated as real.
REAL_POLE_TOLERANCE = 1e-9
#: K(0) is kept at or above this fraction of the smallest measured |K| (mountlab needs K(0) > 0).
STATIC_FLOOR = 1e-3
#: Relaxation constant of σ below which the non-relaxed (σ(∞) = 1) problem is solved instead.
RELAX_TOLERANCE = 1e-8

Terms = Literal["d", "de"]
Criterion = Literal["bic", "aic"]


@dataclass(frozen=True, eq=False)
class PoleResidueModel:
    """K(s) = d + e s + Σ r_i/(s − p_i), SI (s in rad/s). Conjugate poles and residues are both listed."""

    poles: ComplexArray
    residues: ComplexArray
    d: float
    e: float

    def __call__(self, s: ComplexArray) -> ComplexArray:
        s = np.asarray(s, dtype=complex)
        value = self.d + self.e * s + np.sum(self.residues / (s[..., None] - self.poles), axis=-1)
        return np.asarray(value, dtype=complex)

    def coefficients(self) -> tuple[FloatArray, FloatArray]:
        """(num, den), real, descending powers of s; den monic."""
        den = np.real(np.poly(self.poles)) if self.poles.size else np.array([1.0])
        num = np.polyadd(np.polymul([self.e, self.d], den), np.zeros(1))
        for i, r in enumerate(self.residues):
            others = np.delete(self.poles, i)
            term = r * (np.poly(others) if others.size else np.array([1.0]))
            num = np.polyadd(num, term)
        return np.asarray(np.real(num), dtype=float), np.asarray(den, dtype=float)


@dataclass(frozen=True, eq=False)
class VectorFit:
    """Result of :func:`vector_fit`.

    Attributes
    ----------
    model : PoleResidueModel
    order : int
        Number of poles.
    rms : float [-]
        RMS relative error |K_fit − K|/|K| over the data.
    criterion : dict of int to float
        The information criterion of every order tried (only the chosen order if it was given).
    iterations : int
        Pole relocation iterations of the chosen order.
    passivity_enforced : bool
        True if the unconstrained residues violated Im K >= 0 and the constraint was active.
    passivity_margin : float [-]
        min over the check grid of Im K/|K| (>= 0 means passive there).
    """

    model: PoleResidueModel
    order: int
    rms: float
    criterion: dict[int, float]
    iterations: int
    passivity_enforced: bool
    passivity_margin: float


def passivity_grid_hz(f_max_hz: float, points_per_decade: int = PASSIVITY_POINTS_PER_DECADE) -> FloatArray:
    """Log grid [Hz] from PASSIVITY_F_MIN_HZ to PASSIVITY_SPAN × f_max_hz."""
    hi = PASSIVITY_SPAN * f_max_hz
    n = max(2, int(np.ceil(np.log10(hi / PASSIVITY_F_MIN_HZ) * points_per_decade)) + 1)
    return np.logspace(np.log10(PASSIVITY_F_MIN_HZ), np.log10(hi), n)


# ---------------------------------------------------------------- basis in the real form


def _split_poles(poles: ComplexArray) -> tuple[FloatArray, ComplexArray]:
    """Real poles and the upper member of each complex pair."""
    real = np.abs(poles.imag) <= REAL_POLE_TOLERANCE * np.maximum(np.abs(poles), 1e-300)
    upper = poles[~real & (poles.imag > 0)]
    return np.sort(poles[real].real), upper[np.argsort(upper.imag)]


def _basis(s: ComplexArray, real: FloatArray, pairs: ComplexArray) -> ComplexArray:
    """Columns 1/(s−p) for real p; [1/(s−p) + 1/(s−p̄), j/(s−p) − j/(s−p̄)] for each pair."""
    cols = [1.0 / (s - p) for p in real]
    for p in pairs:
        a, b = 1.0 / (s - p), 1.0 / (s - np.conj(p))
        cols += [a + b, 1j * a - 1j * b]
    return np.column_stack(cols) if cols else np.zeros((s.size, 0), dtype=complex)


def _residues(coef: FloatArray, real: FloatArray, pairs: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    nr = real.size
    poles = [complex(p) for p in real]
    res = [complex(c) for c in coef[:nr]]
    for i, p in enumerate(pairs):
        c1, c2 = coef[nr + 2 * i], coef[nr + 2 * i + 1]
        poles += [complex(p), complex(np.conj(p))]
        res += [complex(c1, c2), complex(c1, -c2)]
    return np.array(poles, dtype=complex), np.array(res, dtype=complex)


def _state_space(real: FloatArray, pairs: ComplexArray) -> tuple[FloatArray, FloatArray]:
    n = real.size + 2 * pairs.size
    A = np.zeros((n, n))
    b = np.zeros(n)
    for i, p in enumerate(real):
        A[i, i] = p
        b[i] = 1.0
    for i, p in enumerate(pairs):
        j = real.size + 2 * i
        A[j : j + 2, j : j + 2] = [[p.real, p.imag], [-p.imag, p.real]]
        b[j] = 2.0
    return A, b


def _stack(M: ComplexArray) -> FloatArray:
    return np.vstack([M.real, M.imag])


def _lstsq(A: FloatArray, b: FloatArray) -> FloatArray:
    norms = np.linalg.norm(A, axis=0)
    norms[norms == 0] = 1.0
    x, *_ = np.linalg.lstsq(A / norms, b, rcond=None)
    return np.asarray(x / norms, dtype=float)


def _initial_poles(omega: FloatArray, order: int) -> ComplexArray:
    """Complex pairs −β/100 ± jβ, β log-spaced over the band; one real pole −ω_mid if the order is odd."""
    n_pairs = order // 2
    lo, hi = omega.min(), omega.max()
    beta = np.logspace(np.log10(lo), np.log10(hi), n_pairs) if n_pairs else np.zeros(0)
    poles = [complex(-b / 100.0, b) for b in beta]
    poles += [np.conj(p) for p in poles]
    if order % 2:
        poles.append(complex(-np.sqrt(lo * hi), 0.0))
    return np.array(poles, dtype=complex)


def _relocate(
    s: ComplexArray, f: ComplexArray, w: FloatArray, poles: ComplexArray, terms: Terms
) -> ComplexArray:
    real, pairs = _split_poles(poles)
    Phi = _basis(s, real, pairs)
    n = Phi.shape[1]
    poly = [np.ones_like(s)] + ([s] if terms == "de" else [])
    P = np.column_stack(poly)
    wf = (w * f)[:, None]
    # Unknowns: [c (n), polynomial (1 or 2), c̃ (n), d̃]
    lhs = np.hstack([w[:, None] * Phi, w[:, None] * P, -wf * Phi, -wf])
    A = _stack(lhs)
    rhs = np.zeros(A.shape[0])
    scale = np.linalg.norm(w * f) / s.size
    relax = np.concatenate([np.zeros(n + P.shape[1]), np.real(np.sum(Phi, axis=0)), [float(s.size)]]) * scale
    A = np.vstack([A, relax])
    rhs = np.concatenate([rhs, [s.size * scale]])
    x = _lstsq(A, rhs)
    c_sigma, d_sigma = x[n + P.shape[1] : -1], x[-1]
    if abs(d_sigma) < RELAX_TOLERANCE:
        # Non-relaxed: σ(∞) = 1.
        A2 = _stack(lhs[:, :-1])
        x = _lstsq(A2, _stack(wf)[:, 0])
        c_sigma, d_sigma = x[n + P.shape[1] :], 1.0
    Ass, b = _state_space(real, pairs)
    zeros = np.linalg.eigvals(Ass - np.outer(b, c_sigma) / d_sigma)
    zeros = np.where(zeros.real > 0, -zeros.real + 1j * zeros.imag, zeros)
    # A zero exactly on the imaginary axis would give an undamped pole: push it slightly left.
    on_axis = zeros.real == 0
    zeros[on_axis] = -1e-6 * np.maximum(np.abs(zeros[on_axis]), 1.0) + 1j * zeros[on_axis].imag
    return np.asarray(_canonical(zeros), dtype=complex)


def _canonical(poles: ComplexArray) -> ComplexArray:
    """Real poles first, then each pair as (p, p̄) with Im p > 0 (LAPACK returns exact conjugates)."""
    real, pairs = _split_poles(poles)
    out = [complex(p) for p in real]
    for p in pairs:
        out += [complex(p), complex(np.conj(p))]
    if len(out) != poles.size:
        raise NumericalError("pole relocation returned complex poles without their conjugates")
    return np.array(out, dtype=complex)


# ---------------------------------------------------------------- residue identification with passivity


def _lsi(A: FloatArray, b: FloatArray, G: FloatArray, h: FloatArray) -> FloatArray:
    """min ||A x − b|| subject to G x >= h (Lawson and Hanson, ch. 23: LSI → LDP → NNLS)."""
    Q, R = np.linalg.qr(A)
    Rinv = np.linalg.solve(R, np.eye(R.shape[0]))
    x0 = Rinv @ (Q.T @ b)
    E = G @ Rinv
    g = h - G @ x0
    rn = np.linalg.norm(E, axis=1)
    rn[rn == 0] = 1.0
    E, g = E / rn[:, None], g / rn
    M = np.vstack([E.T, g[None, :]])
    target = np.zeros(M.shape[0])
    target[-1] = 1.0
    u, _ = nnls(M, target, maxiter=50 * M.shape[1])
    r = M @ u - target
    if np.linalg.norm(r) < 1e-12:
        raise NumericalError("the passivity constraints cannot all be met by this pole set")
    z = -r[:-1] / r[-1]
    return np.asarray(Rinv @ z + x0, dtype=float)


def _identify(
    s: ComplexArray,
    f: ComplexArray,
    w: FloatArray,
    poles: ComplexArray,
    terms: Terms,
    omega_scale: float,
    f_max_hz: float,
    enforce: bool,
) -> tuple[PoleResidueModel, bool, float]:
    real, pairs = _split_poles(poles)

    def design(sv: ComplexArray) -> ComplexArray:
        cols = [_basis(sv, real, pairs), np.ones((sv.size, 1))]
        if terms == "de":
            cols.append(sv[:, None])
        return np.hstack(cols)

    A = _stack(w[:, None] * design(s))
    b = _stack((w * f)[:, None])[:, 0]
    norms = np.linalg.norm(A, axis=0)
    norms[norms == 0] = 1.0
    An = A / norms
    x = np.linalg.lstsq(An, b, rcond=None)[0]
    check_s = 2j * np.pi * passivity_grid_hz(f_max_hz, 10 * PASSIVITY_POINTS_PER_DECADE) / omega_scale
    check_D = design(check_s).imag / norms
    static_row = design(np.zeros(1, dtype=complex)).real / norms
    static_floor = STATIC_FLOOR * float(np.min(np.abs(f)))
    non_passive = enforce and np.min(check_D @ x) < 0
    enforced = bool(non_passive)
    if non_passive or float((static_row @ x)[0]) < static_floor:
        rows = [static_row]
        h = [static_floor]
        if enforce:
            grid_s = 2j * np.pi * passivity_grid_hz(f_max_hz) / omega_scale
            grid_rows = design(grid_s).imag / norms
            # Asymptotes: slope of Im K at ω = 0 (Re of dφ/ds at 0) and e >= 0 (ω → ∞).
            dphi0 = np.zeros(A.shape[1])
            for i, p in enumerate(real):
                dphi0[i] = -1.0 / p**2
            for i, p in enumerate(pairs):
                j = real.size + 2 * i
                dphi0[j] = np.real(-1.0 / p**2 - 1.0 / np.conj(p) ** 2)
                dphi0[j + 1] = np.real(-1j / p**2 + 1j / np.conj(p) ** 2)
            if terms == "de":
                dphi0[-1] = 1.0  # e s contributes e to the slope
            rows += [grid_rows, dphi0[None, :] / norms]
            h += [0.0] * (grid_rows.shape[0] + 1)
            if terms == "de":
                inf_row = np.zeros(A.shape[1])
                inf_row[-1] = 1.0
                rows.append(inf_row[None, :] / norms)
                h.append(0.0)
        G, hv = np.vstack(rows), np.array(h)
        for _ in range(PASSIVITY_REFINEMENTS + 1):
            x = _lsi(An, b, G, hv)
            if not enforce:
                break
            Dx = check_D @ x
            violating = Dx < -1e-12 * np.max(np.abs(Dx))
            if not np.any(violating):
                break
            G = np.vstack([G, check_D[violating]])
            hv = np.concatenate([hv, np.zeros(int(violating.sum()))])
    coef = x / norms
    nb = real.size + 2 * pairs.size
    if enforced and terms == "de":
        coef[nb + 1] = max(coef[nb + 1], 0.0)  # e >= 0 holds to round-off; make it exact
    p_all, r_all = _residues(coef[:nb], real, pairs)
    d = float(coef[nb])
    e = float(coef[nb + 1]) if terms == "de" else 0.0
    # Back to SI: s̃ = s/Ω, so r/(s̃ − p̃) = (rΩ)/(s − p̃Ω) and e s̃ = (e/Ω) s.
    model = PoleResidueModel(p_all * omega_scale, r_all * omega_scale, d, e / omega_scale)
    check = 2j * np.pi * passivity_grid_hz(f_max_hz, 10 * PASSIVITY_POINTS_PER_DECADE)
    Kc = model(check)
    margin = float(np.min(Kc.imag / np.abs(Kc)))
    return model, enforced, margin


def _criterion(rms2_sum: float, n_obs: int, n_par: int, kind: Criterion) -> float:
    sse = max(rms2_sum, 1e-300)
    penalty = np.log(n_obs) if kind == "bic" else 2.0
    return float(n_obs * np.log(sse / n_obs) + penalty * n_par)


def vector_fit(
    f_hz: FloatArray,
    K: ComplexArray,
    order: int | None = None,
    *,
    terms: Terms = "de",
    max_order: int = 10,
    criterion: Criterion = "bic",
    enforce_passivity: bool = True,
) -> VectorFit:
    """Fit K(j 2π f) ≈ d + e s + Σ r_i/(s − p_i) with stable poles, passive (Im K >= 0) if asked.

    Parameters
    ----------
    f_hz : ndarray, shape (n,) [Hz]
        Increasing, positive.
    K : ndarray of complex, shape (n,) [N/m]
    order : int, optional
        Number of poles; chosen by ``criterion`` over 1 ... ``max_order`` if not given.
    terms : {"de", "d"}
        Polynomial part d + e s (viscous high-frequency asymptote, as the hydraulic mount of Eq. 3) or d.
    max_order : int
        Highest order tried by the criterion (at most a third of the data points is used).
    criterion : {"bic", "aic"}
        Information criterion on the weighted residual: 2n ln(SSE/2n) + penalty × parameters.
    enforce_passivity : bool
        Enforce Im K(jω) >= 0 on the grid of the module docstring (default). Without it, only checked.

    Raises
    ------
    NumericalError
        The passivity constraints cannot be met by the relocated poles.
    """
    f = np.asarray(f_hz, dtype=float)
    K = np.asarray(K, dtype=complex)
    omega = 2.0 * np.pi * f
    omega_scale = float(np.sqrt(omega.min() * omega.max()))
    k_scale = float(np.median(np.abs(K)))
    s = 1j * omega / omega_scale
    fn = K / k_scale
    w = 1.0 / np.abs(fn)
    n_obs = 2 * f.size
    n_poly = 2 if terms == "de" else 1
    if order is not None:
        if order < 1 or 2 * order + n_poly >= n_obs:
            raise ValueError(f"order {order} is not possible with {f.size} points")
        orders = [order]
    else:
        orders = [n for n in range(1, max_order + 1) if 2 * n + n_poly <= n_obs // 3]
        if not orders:
            raise ValueError(f"{f.size} points are too few for a rational fit")
    best: VectorFit | None = None
    scores: dict[int, float] = {}
    for n in orders:
        if best is not None and (n - best.order > PATIENCE or best.rms < EXACT_FIT):
            break
        poles = _initial_poles(omega / omega_scale, n)
        iterations = 0
        while iterations < MAX_ITERATIONS:
            iterations += 1
            new = _relocate(s, fn, w, poles, terms)
            change = np.max(np.abs(np.sort_complex(new) - np.sort_complex(poles)) / np.abs(new))
            poles = new
            if change < POLE_TOLERANCE:
                break
        model_n, enforced, margin = _identify(
            s, fn, w, poles, terms, omega_scale, float(f.max()), enforce_passivity
        )
        model_n = PoleResidueModel(
            model_n.poles, model_n.residues * k_scale, model_n.d * k_scale, model_n.e * k_scale
        )
        rel = np.abs(model_n(1j * omega) - K) / np.abs(K)
        score = _criterion(float(np.sum(rel**2)), n_obs, 2 * n + n_poly, criterion)
        scores[n] = score
        if best is None or score < scores[best.order]:
            best = VectorFit(
                model=model_n,
                order=n,
                rms=float(np.sqrt(np.mean(rel**2))),
                criterion=scores,
                iterations=iterations,
                passivity_enforced=enforced,
                passivity_margin=margin,
            )
    assert best is not None
    return VectorFit(
        model=best.model,
        order=best.order,
        rms=best.rms,
        criterion=dict(scores),
        iterations=best.iterations,
        passivity_enforced=best.passivity_enforced,
        passivity_margin=best.passivity_margin,
    )
