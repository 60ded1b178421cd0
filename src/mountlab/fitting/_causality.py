"""Checks on measured dynamic stiffness: ordering, signs, noise, and Kramers-Kronig consistency.

The paper (Sec. 2.2) states the condition a model must meet: Re K and Im K of a causal K(s) form a Hilbert
transform pair. Measured data cover a band only, so the transform cannot be evaluated as it stands. The
check here says what it assumes:

* **Method.** With the engineering convention K(jω) = k + jωc (e^{jωt}) and Im K odd in ω,

      Re K(ω) = A + B ω² − (2/π) P∫₀^∞ ω' Im K(ω') / (ω'² − ω²) dω'.

  A is the subtraction constant of the once-subtracted relation; instead of pinning it to one noisy point
  at a reference frequency it is fitted by least squares (equivalent, and less noise-sensitive). B ω² is
  the leading in-band effect of whatever Im K does far above the band (it also admits a mass-like term).
  Both are free: nothing about the data outside the band is claimed beyond what they and the tails below
  can express.
* **Tails.** Im K is continued below and above the band by power laws Im K ∝ ω^p fitted to the lowest and
  highest :data:`TAIL_FRACTION` of the points (p clipped to [0, 2] below, [-1, 1.5] above: viscous-like
  growth, hysteretic-like constancy or relaxation-like decay), over :data:`TAIL_DECADES` decades, and
  taken linearly to 0 at ω = 0 (Im K is odd and continuous for a real, causal K).
* **Transform.** Im K is taken piecewise linear in ω between the nodes; the principal-value integral of
  each linear piece is closed-form (logarithms), so the transform is exact for that interpolant. It is
  evaluated in O(n) memory, by blocks of rows, and for many points by a fast summation
  (:mod:`mountlab.fitting._hilbert`): 10^5 points take seconds, not the 560 GB of the dense matrix.
* **Verdict.** ``residual`` = RMS over the band of |Re K − prediction| / |K|. The data are called causal
  when ``residual <= max(threshold, NOISE_ALLOWANCE * noise)``, where ``noise`` is the estimate of
  :func:`estimate_noise`, so that noisy data are not called non-causal for their noise. Over less than
  :data:`MIN_DECADES` decades the verdict is marked inconclusive (a band-limited constant loss factor can be
  approximated by a causal model there).

A constant hysteretic loss factor (K = k(1 + jη), not causal) predicts Re K growing like (2η/π) k ln ω; over
two decades with η = 0.1 that is about 29 % of k, which the flat measured Re K contradicts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from mountlab.fitting._hilbert import transform

__all__ = [
    "KK_THRESHOLD",
    "MIN_DECADES",
    "NOISE_ALLOWANCE",
    "DataCheck",
    "DataIssue",
    "KramersKronigCheck",
    "check_data",
    "estimate_noise",
    "kramers_kronig",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Largest RMS relative misfit of Re K against its Kramers-Kronig prediction still called causal.
KK_THRESHOLD = 0.02
#: The threshold is raised to this multiple of the estimated relative noise.
NOISE_ALLOWANCE = 2.0
#: Below this band width (decades) the Kramers-Kronig verdict is marked inconclusive.
MIN_DECADES = 1.0
#: Fraction of the points at each end of the band used to fit the tail power laws (at least 5 points).
TAIL_FRACTION = 0.1
#: Decades over which the tails are continued beyond each end of the band.
TAIL_DECADES = 3.0
#: Nodes per decade in the tails.
TAIL_NODES_PER_DECADE = 20


@dataclass(frozen=True)
class DataIssue:
    """One finding about the data: 0-based point index, the column, and what is wrong."""

    index: int
    field: str
    message: str
    severity: Literal["error", "warning"]


@dataclass(frozen=True, eq=False)
class KramersKronigCheck:
    """Kramers-Kronig consistency of measured Re K and Im K (method in the module docstring).

    Attributes
    ----------
    residual : float [-]
        RMS over the band of |Re K − Re K_KK| / |K|.
    threshold : float [-]
        The threshold that was applied (``max(KK_THRESHOLD, NOISE_ALLOWANCE * noise)`` by default).
    causal : bool
        ``residual <= threshold``.
    conclusive : bool
        The band spans at least :data:`MIN_DECADES` decades.
    re_predicted : ndarray, shape (n,) [N/m]
        Re K predicted from Im K (with the fitted A and B).
    subtraction : tuple of float
        The fitted A [N/m] and B [N s²/m].
    tail_exponents : tuple of float
        The power-law exponents p of Im K used below and above the band.
    band_decades : float
    """

    residual: float
    threshold: float
    causal: bool
    conclusive: bool
    re_predicted: FloatArray
    subtraction: tuple[float, float]
    tail_exponents: tuple[float, float]
    band_decades: float

    def summary(self) -> str:
        verdict = "consistent with a causal model" if self.causal else "NOT consistent with a causal model"
        extra = "" if self.conclusive else f" (inconclusive: band only {self.band_decades:.2g} decades)"
        return (
            f"Kramers-Kronig residual {100 * self.residual:.2g} % (threshold {100 * self.threshold:.2g} %): "
            f"{verdict}{extra}"
        )


@dataclass(frozen=True, eq=False)
class DataCheck:
    """Result of :func:`check_data`.

    Attributes
    ----------
    issues : tuple of DataIssue
        Errors (the data cannot be fitted: frequencies not increasing, values not finite) and warnings
        (non-positive storage stiffness, loss angle outside (0°, 90°)).
    noise : float [-]
        Estimated RMS relative complex noise |ε| / |K| (:func:`estimate_noise`); NaN if too few points.
    kk : KramersKronigCheck or None
        None when the data are too few or unordered for the check.
    """

    issues: tuple[DataIssue, ...]
    noise: float
    kk: KramersKronigCheck | None

    @property
    def errors(self) -> tuple[DataIssue, ...]:
        return tuple(i for i in self.issues if i.severity == "error")

    @property
    def warnings(self) -> tuple[DataIssue, ...]:
        return tuple(i for i in self.issues if i.severity == "warning")

    @property
    def ok(self) -> bool:
        """No errors, no warnings, and causal by the Kramers-Kronig check."""
        return not self.issues and (self.kk is None or self.kk.causal)


def check_data(f_hz: FloatArray, K: ComplexArray, *, kk_threshold: float = KK_THRESHOLD) -> DataCheck:
    """Check measured K(j 2π f): ordering, signs, loss angle, noise and Kramers-Kronig consistency.

    Parameters
    ----------
    f_hz : ndarray, shape (n,) [Hz]
    K : ndarray of complex, shape (n,) [N/m]
    kk_threshold : float [-]
        Base threshold of the Kramers-Kronig verdict (raised for noisy data, see the module docstring).
    """
    f = np.asarray(f_hz, dtype=float)
    K = np.asarray(K, dtype=complex)
    issues: list[DataIssue] = []
    for name, bad in (("f", ~np.isfinite(f)), ("K", ~np.isfinite(K))):
        for i in np.flatnonzero(bad)[:5]:
            issues.append(DataIssue(int(i), name, "value is not a finite number", "error"))
    for i in np.flatnonzero(f <= 0)[:5]:
        issues.append(DataIssue(int(i), "f", f"frequency {f[i]:.6g} Hz must be positive", "error"))
    for i in np.flatnonzero(np.diff(f) <= 0)[:5]:
        j = int(i) + 1
        what = "repeats" if f[j] == f[j - 1] else "is below"
        issues.append(
            DataIssue(j, "f", f"frequency {f[j]:.6g} Hz {what} the previous {f[j - 1]:.6g} Hz", "error")
        )
    if any(i.severity == "error" for i in issues):
        return DataCheck(tuple(issues), float("nan"), None)
    for i in np.flatnonzero(K.real <= 0)[:5]:
        issues.append(
            DataIssue(
                int(i),
                "k",
                f"storage stiffness {K.real[i]:.6g} N/m at {f[i]:.6g} Hz is not positive",
                "warning",
            )
        )
    angle = np.degrees(np.angle(K))
    for i in np.flatnonzero((angle <= 0) | (angle >= 90))[:5]:
        issues.append(
            DataIssue(
                int(i),
                "c",
                f"loss angle {angle[i]:.4g}° at {f[i]:.6g} Hz is outside (0°, 90°)"
                + (" (negative damping: the mount would deliver energy)" if angle[i] <= 0 else ""),
                "warning",
            )
        )
    noise = estimate_noise(f, K)
    kk = kramers_kronig(f, K, threshold=kk_threshold, noise=noise) if f.size >= 10 else None
    return DataCheck(tuple(issues), noise, kk)


def estimate_noise(f_hz: FloatArray, K: ComplexArray) -> float:
    """Estimate the RMS relative complex noise |ε|/|K| of K sampled at increasing ``f_hz``.

    Each interior point is compared with the cubic through its two neighbours on each side (on log f), so
    a smooth K up to cubic order contributes nothing. The prediction error of point i has variance
    σ² (1 + Σ w²) (w: the cubic's weights), and |e|²/(σ²(1 + Σ w²)) is exponential with mean 1 for complex
    Gaussian noise, so σ² = median(...) / ln 2 (robust against a few outliers and sharp features).

    Returns NaN for fewer than 5 points.
    """
    x = np.log(np.asarray(f_hz, dtype=float))
    K = np.asarray(K, dtype=complex)
    n = x.size
    if n < 5:
        return float("nan")
    centre = np.arange(2, n - 2)
    nb = centre[:, None] + np.array([-2, -1, 1, 2])[None, :]  # (n - 4, 4) neighbours of each point
    xs = x[nb]
    w = np.ones_like(xs)  # Lagrange weights of the cubic through the neighbours, at x[i]
    for a in range(4):
        for b in range(4):
            if a != b:
                w[:, a] *= (x[centre] - xs[:, b]) / (xs[:, a] - xs[:, b])
    e = K[centre] - np.sum(w * K[nb], axis=1)
    ratios = np.abs(e) ** 2 / np.abs(K[centre]) ** 2 / (1.0 + np.sum(w * w, axis=1))
    return float(np.sqrt(np.median(ratios) / np.log(2.0)))


def _tail_exponent(omega: FloatArray, im: FloatArray, lo: float, hi: float) -> float:
    positive = im > 0
    if positive.sum() < 3:
        return float(np.clip(1.0, lo, hi))
    slope = np.polyfit(np.log(omega[positive]), np.log(im[positive]), 1)[0]
    return float(np.clip(slope, lo, hi))


def kramers_kronig(
    f_hz: FloatArray,
    K: ComplexArray,
    *,
    threshold: float = KK_THRESHOLD,
    noise: float | None = None,
) -> KramersKronigCheck:
    """Kramers-Kronig consistency of measured K(j 2π f) over its band (method in the module docstring).

    Parameters
    ----------
    f_hz : ndarray, shape (n,) [Hz]
        Strictly increasing, positive, n >= 10.
    K : ndarray of complex, shape (n,) [N/m]
    threshold : float [-]
        Base threshold on the RMS relative residual.
    noise : float, optional [-]
        Relative noise level; the applied threshold is ``max(threshold, NOISE_ALLOWANCE * noise)``.
        Estimated with :func:`estimate_noise` if not given.
    """
    f = np.asarray(f_hz, dtype=float)
    K = np.asarray(K, dtype=complex)
    if f.size < 10 or np.any(np.diff(f) <= 0) or f[0] <= 0:
        raise ValueError(
            "the Kramers-Kronig check needs at least 10 strictly increasing positive frequencies"
        )
    omega = 2.0 * np.pi * f
    im = K.imag
    m = max(5, int(TAIL_FRACTION * f.size))
    p_lo = _tail_exponent(omega[:m], im[:m], 0.0, 2.0)
    p_hi = _tail_exponent(omega[-m:], im[-m:], -1.0, 1.5)
    n_tail = max(2, int(TAIL_DECADES * TAIL_NODES_PER_DECADE))
    lo_nodes = omega[0] * np.logspace(-TAIL_DECADES, 0.0, n_tail + 1)[:-1]
    hi_nodes = omega[-1] * np.logspace(0.0, TAIL_DECADES, n_tail + 1)[1:]
    # Anchor the tails to a local fit (mean over the end points) rather than one noisy end value.
    lo_level = np.exp(
        np.mean(np.log(np.maximum(np.abs(im[:m]), 1e-300)) - p_lo * np.log(omega[:m] / omega[0]))
    )
    hi_level = np.exp(
        np.mean(np.log(np.maximum(np.abs(im[-m:]), 1e-300)) - p_hi * np.log(omega[-m:] / omega[-1]))
    )
    lo_sign = np.sign(np.sum(im[:m])) or 1.0
    hi_sign = np.sign(np.sum(im[-m:])) or 1.0
    nodes = np.concatenate([[0.0], lo_nodes, omega, hi_nodes])
    y = np.concatenate(
        [
            [0.0],
            lo_sign * lo_level * (lo_nodes / omega[0]) ** p_lo,
            im,
            hi_sign * hi_level * (hi_nodes / omega[-1]) ** p_hi,
        ]
    )
    first = 1 + lo_nodes.size  # nodes[first : first + n] are the data frequencies
    hilbert = -transform(omega, nodes, y, first, first + omega.size - 1)
    scale = omega[-1] ** 2
    basis = np.column_stack([np.ones_like(omega), omega**2 / scale])
    weight = 1.0 / np.abs(K)
    coef, *_ = np.linalg.lstsq(basis * weight[:, None], (K.real - hilbert) * weight, rcond=None)
    predicted = hilbert + basis @ coef
    residual = float(np.sqrt(np.mean(((K.real - predicted) * weight) ** 2)))
    if noise is None:
        noise = estimate_noise(f, K)
    applied = max(threshold, NOISE_ALLOWANCE * noise) if np.isfinite(noise) else threshold
    decades = float(np.log10(f[-1] / f[0]))
    return KramersKronigCheck(
        residual=residual,
        threshold=float(applied),
        causal=residual <= applied,
        conclusive=decades >= MIN_DECADES,
        re_predicted=np.asarray(predicted, dtype=float),
        subtraction=(float(coef[0]), float(coef[1] / scale)),
        tail_exponents=(p_lo, p_hi),
        band_decades=decades,
    )
