"""Measured dynamic stiffness to mount models: data checks, rational and mechanical fits.

::

    data = read_measured("mount.csv")            # mountlab.io.measured
    result = fit(data, "hydraulic")              # or "rational" (vector fitting), "maxwell"
    result.element                               # a Hydraulic / TransferFunction / Maxwell element
    print(result.element_yaml())                 # the element as under u/v/w, with comments

Every fitted element is causal and stable; rational fits are made passive (Im K >= 0 from 0.01 Hz to ten
times the top measured frequency, enforced) and mechanical fits are passive by construction (positive
parameters). :func:`check_data` runs by itself too: ordering, signs, a noise estimate and a Kramers-Kronig
consistency verdict of the measured Re/Im pair (see :mod:`mountlab.fitting._causality`).
"""

from __future__ import annotations

from typing import NoReturn

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, NumericalError, SourceLocation
from mountlab.fitting._causality import (
    KK_THRESHOLD,
    DataCheck,
    DataIssue,
    KramersKronigCheck,
    check_data,
    estimate_noise,
    kramers_kronig,
)
from mountlab.fitting._mechanical import MechanicalFit, fit_hydraulic, fit_maxwell
from mountlab.fitting._result import FitResult, Model, NonPassiveFitError, element_parameters
from mountlab.fitting._vectfit import (
    PASSIVITY_POINTS_PER_DECADE,
    Criterion,
    PoleResidueModel,
    Terms,
    VectorFit,
    passivity_grid_hz,
    vector_fit,
)
from mountlab.model.elements import Hydraulic, Maxwell, TransferFunction
from mountlab.model.measured import MeasuredData

__all__ = [
    "KK_THRESHOLD",
    "MAX_MAXWELL_BRANCHES",
    "MAX_RATIONAL_ORDER",
    "DataCheck",
    "DataIssue",
    "FitResult",
    "KramersKronigCheck",
    "NonPassiveFitError",
    "PoleResidueModel",
    "VectorFit",
    "check_data",
    "estimate_noise",
    "fit",
    "kramers_kronig",
    "vector_fit",
]

FloatArray = NDArray[np.float64]

_MODELS = ("rational", "hydraulic", "maxwell")
#: A fit whose RMS error exceeds this multiple of the estimated noise (and MISFIT_FLOOR) gets a note.
MISFIT_FACTOR = 3.0
MISFIT_FLOOR = 0.02
#: Largest number of poles of a rational fit that is attempted (a num/den form of that order already
#: loses accuracy; the criterion picks 1 ... ``max_order``, 10 by default).
MAX_RATIONAL_ORDER = 100
#: Largest number of Maxwell branches that is attempted (BIC picks 1 ... 6 by default).
MAX_MAXWELL_BRANCHES = 20


def _check_count(name: str, value: int | None, limit: int, n_points: int, n_fixed: int, source: str) -> None:
    """``value`` (order or branches) is an integer in 1 ... min(limit, what the points determine)."""
    if value is None:
        return
    # Each pole or branch has two real unknowns; the n complex points give 2n equations.
    by_points = (2 * n_points - n_fixed - 1) // 2
    top = min(limit, by_points)
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or not 1 <= value <= top:
        what = "poles" if name == "order" else "branches"
        why = "" if top == limit else f" ({n_points} points determine at most {top})"
        raise InputError(
            f"{value!r} is not possible; give a whole number of {what} from 1 to {top}{why}",
            SourceLocation(source, None, name),
        )


def fit(
    data: MeasuredData,
    model: Model = "rational",
    *,
    order: int | None = None,
    branches: int | None = None,
    terms: Terms = "de",
    criterion: Criterion = "bic",
    max_order: int = 10,
    f_range_hz: tuple[float, float] | None = None,
    kk_threshold: float = KK_THRESHOLD,
) -> FitResult:
    """Fit a mount model to measured dynamic stiffness.

    Parameters
    ----------
    data : MeasuredData
        From :func:`mountlab.io.measured.read_measured` or built from arrays.
    model : {"rational", "hydraulic", "maxwell"}
        Vector-fitted rational K(s) (a ``tf`` element), the hydraulic mount of Eq. 3, or a generalised
        Maxwell chain for rubber.
    order : int, optional
        Rational model: number of poles, 1 ... :data:`MAX_RATIONAL_ORDER` (and fewer than the points
        determine); chosen by ``criterion`` over 1 ... ``max_order`` if not given.
    branches : int, optional
        Maxwell model: number of branches, 1 ... :data:`MAX_MAXWELL_BRANCHES`; chosen by BIC if not given.
    terms : {"de", "d"}
        Rational model: polynomial part d + e s, or d only.
    criterion : {"bic", "aic"}
        Rational model: information criterion for the order.
    max_order : int
        Rational model: highest order tried.
    f_range_hz : (float, float), optional [Hz]
        Fit only the points in this band (inclusive).
    kk_threshold : float [-]
        Base threshold of the Kramers-Kronig verdict reported with the fit.

    Raises
    ------
    InputError
        Frequencies not increasing or not finite (the message names the file and line), an unknown model,
        an order or branch count out of range.
    NonPassiveFitError
        The fitted element is not passive (Im K < 0 on the passivity grid) or its K(jω) overflows; its
        ``fallback`` is the best passive fit with the order chosen by the criterion, if one exists.
    NumericalError
        The fit failed (e.g. passivity constraints that cannot be met, a non-positive static stiffness).
    """
    if model not in _MODELS:
        raise InputError(f"unknown model {model!r}; choose one of {', '.join(_MODELS)}")
    if order is not None and model != "rational":
        raise InputError(f"'order' is for the rational model; the {model} model has its own form")
    if branches is not None and model != "maxwell":
        raise InputError("'branches' is for the maxwell model")
    f, K = data.f_hz, data.K
    index = np.arange(f.size)
    if f_range_hz is not None:
        lo, hi = f_range_hz
        keep = (f >= lo) & (f <= hi)
        if keep.sum() < 10:
            raise InputError(
                f"only {int(keep.sum())} points lie in {lo:g}-{hi:g} Hz; a fit needs at least 10"
            )
        f, K, index = f[keep], K[keep], index[keep]
    check = check_data(f, K, kk_threshold=kk_threshold)
    if check.errors:
        first = check.errors[0]
        more = f" (and {len(check.errors) - 1} more)" if len(check.errors) > 1 else ""
        raise InputError(
            f"{first.message}{more}; sort the rows by frequency and remove repeats",
            data.location(int(index[first.index]), first.field if first.field != "K" else None),
        )
    if f.size < 10:
        raise InputError(f"{f.size} points are too few to fit a model; give at least 10", data.location(0))
    _check_count("order", order, MAX_RATIONAL_ORDER, f.size, 2 if terms == "de" else 1, data.source)
    _check_count("branches", branches, MAX_MAXWELL_BRANCHES, f.size, 1, data.source)
    omega = 2.0 * np.pi * f
    notes = list(data.notes)
    relative_std: dict[str, float] = {}
    scores: dict[int, float] = {}
    element: TransferFunction | Hydraulic | Maxwell
    if model == "rational":
        vf = vector_fit(f, K, order, terms=terms, max_order=max_order, criterion=criterion)
        num, den = vf.model.coefficients()
        try:
            element = TransferFunction.from_coefficients(num, den)
        except ValueError as exc:
            raise NumericalError(f"the rational fit of order {vf.order} is not usable: {exc}") from None
        scores = dict(vf.criterion) if order is None else {}
        if vf.passivity_enforced:
            notes.append("passivity enforced: the unconstrained residues gave Im K < 0 on the grid")
        with np.errstate(all="ignore"):
            drift = np.max(np.abs(element.dynamic_stiffness(omega) - vf.model(1j * omega)) / np.abs(K))
        if drift > 1e-6:
            notes.append(f"pole-residue to num/den conversion changes K by up to {drift:.2g} (relative)")
        n_poles = vf.order
    elif model == "hydraulic":
        mech: MechanicalFit = fit_hydraulic(f, K)
        element, relative_std, n_poles = mech.element, dict(mech.relative_std), 2
        notes += list(mech.notes)
    else:
        mech = fit_maxwell(f, K, branches)
        assert isinstance(mech.element, Maxwell)
        element, relative_std = mech.element, dict(mech.relative_std)
        scores = dict(mech.criterion) if branches is None else {}
        n_poles = len(mech.element.branches)
        notes += list(mech.notes)
    with np.errstate(all="ignore"):  # a num/den of very high order may overflow: refused below
        K_fit = element.dynamic_stiffness(omega)
        error = np.abs(K_fit - K) / np.abs(K)
    rms = float(np.sqrt(np.mean(error**2)))
    if np.isfinite(check.noise) and rms > max(MISFIT_FACTOR * check.noise, MISFIT_FLOOR):
        notes.append(
            f"the {model} model does not describe these data: rms error {100 * rms:.3g} % against a noise "
            f"level of {100 * check.noise:.2g} %"
        )
    grid = passivity_grid_hz(float(f.max()), 10 * PASSIVITY_POINTS_PER_DECADE)
    with np.errstate(all="ignore"):  # an overflowing num/den is reported below, not warned about
        K_grid = element.dynamic_stiffness(2.0 * np.pi * grid)
        ratio = K_grid.imag / np.abs(K_grid)
    finite = np.isfinite(ratio) & np.isfinite(K_fit).all()
    if not np.all(finite) or float(np.min(ratio)) < 0.0:
        _refuse_not_passive(
            data, model, n_poles, grid, ratio, order, branches, terms, criterion, max_order, f_range_hz
        )
    margin = float(np.min(ratio))
    rational = element.transfer_function()
    return FitResult(
        model=model,
        element=element,
        parameters=element_parameters(element),
        relative_std=relative_std,
        f_hz=f,
        K_data=K,
        K_fit=K_fit,
        error=error,
        rms_error=rms,
        max_error=float(np.max(error)),
        order=n_poles,
        poles=rational.poles(),
        passivity_margin=margin,
        passivity_band_hz=(float(grid[0]), float(grid[-1])),
        check=check,
        criterion=scores,
        source=data.source,
        notes=tuple(notes),
        preload=data.preload,
        amplitude=data.amplitude,
    )


def _refuse_not_passive(
    data: MeasuredData,
    model: Model,
    n_poles: int,
    grid: FloatArray,
    ratio: FloatArray,
    order: int | None,
    branches: int | None,
    terms: Terms,
    criterion: Criterion,
    max_order: int,
    f_range_hz: tuple[float, float] | None,
) -> NoReturn:
    """Raise :class:`NonPassiveFitError` for a fit whose element is not passive (or overflows), with the
    best passive fit of the same model (the criterion's choice of order) when the order was given."""
    bad = ~np.isfinite(ratio)
    if bad.any():
        what = (
            f"K(jω) of its num/den form overflows from {grid[int(np.argmax(bad))]:.4g} Hz on (the "
            "polynomial form cannot carry this many poles)"
        )
    else:
        i = int(np.argmin(ratio))
        what = f"Im K/|K| = {ratio[i]:.3g} < 0 at {grid[i]:.4g} Hz (the mount would deliver energy)"
    label = f"the {model} fit with {n_poles} poles" if model == "rational" else f"the {model} fit"
    fallback: FitResult | None = None
    if order is not None or branches is not None:
        try:
            fallback = fit(
                data, model, terms=terms, criterion=criterion, max_order=max_order, f_range_hz=f_range_hz
            )
        except NumericalError:
            fallback = None
    if fallback is not None:
        hint = (
            f"the best passive fit ({fallback.order} poles, by {criterion.upper()}) is reported instead; "
            "use a lower --order or leave it out"
        )
    else:
        hint = "no passive fit of this model was found; try another model or a narrower band"
    raise NonPassiveFitError(
        f"{label} is not passive on {grid[0]:.3g}-{grid[-1]:.4g} Hz: {what}; {hint}",
        fallback=fallback,
        source=data.source,
    )
