"""Equivalent linearisation of amplitude-dependent mounts under harmonic excitation (Method I only).

At each frequency ω the steady response to L f e^{jωt} (L the level, a scale on the file's excitation)
is that of the linear system whose amplitude-dependent elements are taken at the amplitudes the response
itself produces: a fixed point a = g(a) of

    a ↦ K_j(ω, a_j) → q = [−ω²M + Σ K_j t_j t_jᵀ]⁻¹ L f → a_j = |t_j q|

over the amplitude-dependent axes j (a describing-function / harmonic-balance solution with one
harmonic). The fixed point is solved by damped Newton steps on R(a) = g(a) − a (forward-difference Jacobian,
one element per column; β halved until the residual falls, down to :data:`MIN_RELAXATION`; where no
Newton step descends, the relaxed fixed-point step a ← a + β (g(a) − a) with β halved the same way,
and where neither descends the full fixed-point step a ← g(a)); it stops when every amplitude changes by less than
``tolerance`` relative in one more evaluation of g. The first frequency starts from the small-amplitude limit; each next one continues from its
neighbour's solution. Near a softening resonance several solutions can exist: where an amplitude
changes by more than :data:`JUMP_RATIO` between neighbours, the interval is bisected (continuing from
the left) and, if the change does not spread out, the continuation has jumped to another branch: the
result lists it in ``jumps`` with the refined interval. A solve that makes no progress
for :data:`RESTART_ITERATIONS` iterations (its branch ended at a fold) restarts from multiples of the
first response's amplitudes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._common import refuse_bodies, warn_if_active
from mountlab.analysis._frf import FrequencyResponse, _Outputs, _read_only, check_frequency_grid
from mountlab.assembly import axis_matrix, mass_matrix
from mountlab.errors import ExtrapolationWarning, InputError, MethodError, NumericalError
from mountlab.model.amplitude import AMPLITUDE_KINDS, AmplitudeTable, PayneScaled
from mountlab.model.limits import MAX_AMPLITUDE
from mountlab.model.system import System

__all__ = [
    "DEFAULT_MAX_ITERATIONS",
    "DEFAULT_TOLERANCE",
    "JUMP_RATIO",
    "MIN_RELAXATION",
    "EquivalentLinearisation",
    "Jump",
    "LevelResponse",
    "frf_level",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Convergence: every amplitude changes by less than this, relative, in the last iteration.
DEFAULT_TOLERANCE = 1e-10
#: Iterations per frequency before the solve gives up with a NumericalError naming the frequency.
DEFAULT_MAX_ITERATIONS = 200
#: Smallest relaxation factor β of the damped fixed point.
MIN_RELAXATION = 1.0 / 64.0
#: A relative change of an amplitude between neighbouring frequencies above which the interval is
#: examined for a jump: bisected JUMP_BISECTIONS times (continuing from the left), it is a jump when
#: the refined interval (1/16 of the step) still holds more than JUMP_PERSIST of the change; a steep
#: but continuous branch spreads its change over the interval.
JUMP_RATIO = 0.25
JUMP_BISECTIONS = 4
JUMP_PERSIST = 0.5
#: ... and when the amplitude-dependent stiffnesses differ by more than this (relative) across it: a
#: fold needs the nonlinearity, a sharp notch of a linear response does not.
JUMP_STIFFNESS = 1e-3
#: Amplitudes below this fraction of the largest one are compared against the largest (they hardly
#: change the response, and a relative test on a zero amplitude would never pass).
AMPLITUDE_FLOOR = 1e-9
#: Iterations from one start before the solve restarts from another guess (see ``_restarts``).
RESTART_ITERATIONS = 25
#: Relative step of the forward differences of the Newton Jacobian.
FD_STEP = 1e-7
#: Most levels in one call.
MAX_LEVELS = 20


@dataclass(frozen=True)
class Jump:
    """The continuation from ``f_from_hz`` to ``f_to_hz`` left its branch; largest change on ``axis``."""

    f_from_hz: float
    f_to_hz: float
    axis: str
    amplitude_from: float
    amplitude_to: float

    def describe(self) -> str:
        return (
            f"{self.f_from_hz:.6g} -> {self.f_to_hz:.6g} Hz: {self.axis} amplitude jumps "
            f"{1e3 * self.amplitude_from:.4g} -> {1e3 * self.amplitude_to:.4g} mm"
        )


@dataclass(frozen=True, eq=False)
class LevelResponse:
    """The equivalent-linear response at one level.

    Attributes
    ----------
    level : float [-]
        Scale on the file's excitation.
    response : FrequencyResponse
        As :func:`mountlab.frf` (method ``"direct"``); its mount forces use K_j(ω, a_j).
    axis_labels : tuple of str
        ``"MOUNT.AXIS"`` of every amplitude-dependent axis.
    amplitude : ndarray, shape (n_f, n_axes) [m]
        Converged displacement amplitude |δ_j| of each of those axes.
    iterations : ndarray of int, shape (n_f,)
        Fixed-point iterations per frequency.
    jumps : tuple of Jump
    """

    level: float
    response: FrequencyResponse
    axis_labels: tuple[str, ...]
    amplitude: FloatArray
    iterations: NDArray[np.int_]
    jumps: tuple[Jump, ...]

    def to_dict(self) -> dict[str, Any]:
        out = {"level": self.level, **self.response.to_dict()}
        out["amplitude_m"] = {name: self.amplitude[:, i].tolist() for i, name in enumerate(self.axis_labels)}
        out["iterations"] = self.iterations.tolist()
        out["jumps"] = [
            {"f_from_hz": j.f_from_hz, "f_to_hz": j.f_to_hz, "axis": j.axis, "from_m": j.amplitude_from,
             "to_m": j.amplitude_to}
            for j in self.jumps
        ]  # fmt: skip
        return out


@dataclass(frozen=True, eq=False)
class EquivalentLinearisation:
    """Equivalent-linear responses, one per level (:func:`frf_level`)."""

    f_hz: FloatArray
    levels: tuple[LevelResponse, ...]
    tolerance: float
    max_iterations: int

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": "direct",
            "tolerance": self.tolerance,
            "max_iterations": self.max_iterations,
            "levels": [level.to_dict() for level in self.levels],
        }


@dataclass(frozen=True, eq=False)
class _SampledElement:
    """K_j(jω) of an amplitude-dependent element at its converged amplitudes, on the grid only."""

    omega: FloatArray
    values: ComplexArray
    source: str
    kind: ClassVar[str] = "equivalent-linear"

    @property
    def causal(self) -> bool:
        return False

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        w = np.asarray(omega, dtype=float)
        index = np.searchsorted(self.omega, w)
        index = np.clip(index, 0, self.omega.size - 1)
        if not np.allclose(self.omega[index], w, rtol=1e-12, atol=0.0):
            raise InputError(f"{self.source}: the equivalent-linear element is defined on its grid only")
        return np.asarray(self.values[index], dtype=complex)

    def transfer_function(self) -> None:
        return None

    def mechanical_model(self) -> None:
        return None

    def reference_stiffness(self) -> float:
        return float(self.values[0].real)

    def scaled(self, factor: float) -> _SampledElement:
        return _SampledElement(self.omega, self.values * factor, self.source)

    def describe(self) -> str:
        return f"equivalent-linear K of {self.source} on {self.omega.size} frequencies"


def _check_levels(levels: float | Sequence[float]) -> tuple[float, ...]:
    values = (float(levels),) if isinstance(levels, int | float) else tuple(float(v) for v in levels)
    if not values:
        raise InputError("give at least one level, e.g. --level 1")
    if len(values) > MAX_LEVELS:
        raise InputError(f"{len(values)} levels; give at most {MAX_LEVELS}")
    for v in values:
        if not (np.isfinite(v) and v > 0):
            raise InputError(f"the level {v:g} must be a positive number (a scale on the file's excitation)")
    return values


def frf_level(
    system: System,
    f_hz: ArrayLike,
    levels: float | Sequence[float],
    *,
    method: str = "direct",
    points: Mapping[str, ArrayLike] | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
) -> EquivalentLinearisation:
    """Frequency responses at excitation levels by equivalent linearisation (module docstring).

    Parameters
    ----------
    system : System
        With at least one amplitude-dependent element (:mod:`mountlab.model.amplitude`).
    f_hz : array_like, shape (n,) [Hz]
        Strictly increasing, non-negative; the continuation runs from low to high.
    levels : float or sequence of float [-]
        Scales on the file's excitation (e.g. the idle firing torque amplitude for a unit torque).
    method : {"direct"}
        Method I only: the modal methods need one linear system for the whole grid.
    points : mapping of name to position, shape (3,) [m], optional
    tolerance : float
        Relative change of every amplitude at which the fixed point counts as converged.
    max_iterations : int
        Per frequency.

    Raises
    ------
    MethodError
        A method other than Method I.
    NumericalError
        The fixed point did not converge within ``max_iterations`` at some frequency (named), or the
        response is not finite.
    """
    refuse_bodies(system, "the equivalent linearisation (--level)")
    warn_if_active(system)
    if method not in ("direct", "I"):
        raise MethodError(
            f"the equivalent linearisation (--level) is computed by Method I (direct) only, not {method!r}: "
            "each frequency has its own linear system; drop --method or give --method direct"
        )
    if not (0 < tolerance < 1e-2) or not (1 <= max_iterations <= 100_000):
        raise InputError("tolerance must be in (0, 0.01) and max_iterations in [1, 100000]")
    f = np.array(check_frequency_grid(f_hz), dtype=float)
    values = _check_levels(levels)
    force = system.excitation.generalized
    if not np.any(force):
        raise InputError(
            "the system has no excitation; add 'excitation: {torque: [1 N*m, 0 N*m, 0 N*m]}' (or a force)"
        )
    elements = [e for _, _, e in system.elements()]
    amp = [j for j, e in enumerate(elements) if isinstance(e, AMPLITUDE_KINDS)]
    if not amp:
        raise InputError(
            "--level needs an amplitude-dependent element (a table with an amplitude column, or "
            "'amplitude: {model: payne, ...}'); for a linear system use frf without --level"
        )
    emap = axis_matrix(system)
    labels = tuple(emap.labels[j] for j in amp)
    keep = system.dof_indices
    t = emap.vectors[:, keep]
    omega = 2.0 * np.pi * f
    fixed = _fixed_part(system, elements, amp, omega, t)
    results = tuple(
        _one_level(system, elements, amp, labels, t, fixed, f, L * force[keep], L, tolerance, max_iterations, points)
        for L in values
    )  # fmt: skip
    return EquivalentLinearisation(
        f_hz=_read_only(f), levels=results, tolerance=tolerance, max_iterations=max_iterations
    )


def _fixed_part(
    system: System, elements: list[Any], amp: list[int], omega: FloatArray, t: FloatArray
) -> ComplexArray:
    """−ω²M + Σ_{other j} K_j(jω) t_j t_jᵀ (+ the geometric stiffness), shape (n_f, nk, nk)."""
    keep = system.dof_indices
    ix = np.ix_(keep, keep)
    other = [j for j in range(len(elements)) if j not in amp]
    d = -(omega**2)[:, None, None] * mass_matrix(system)[ix][None].astype(complex)
    if system.geometric_stiffness is not None:
        d = d + system.geometric_stiffness[ix][None]
    if other:
        kj = np.stack([elements[j].dynamic_stiffness(omega) for j in other], axis=-1)
        if not np.all(np.isfinite(kj)):
            raise NumericalError("an element's K(jω) is not finite on the grid (a pole); add damping")
        to = t[other]
        d = d + np.einsum("ja,fj,jb->fab", to, kj, to)
    return np.asarray(d, dtype=complex)


def _evaluate(elements: list[Any], amp: list[int], w: float, a: FloatArray) -> ComplexArray:
    return np.array(
        [complex(elements[j].evaluate(np.array(w), np.array(a[i]))) for i, j in enumerate(amp)], dtype=complex
    )


def _restarts(a: FloatArray, new: FloatArray) -> list[FloatArray]:
    """Other starting amplitudes for a frequency where the continuation got stuck: the first response
    and multiples of it from a quarter to 16 times (a softening branch that ended lies above or below)."""
    base = np.maximum(new, AMPLITUDE_FLOOR * max(float(new.max()), 1e-300))
    return [base * factor for factor in (4.0, 0.25, 16.0, 2.0, 0.5, 8.0)]


def _relative(a: FloatArray, b: FloatArray) -> float:
    """Largest relative difference between two amplitude vectors."""
    return float(np.max(np.abs(a - b) / np.maximum(np.maximum(a, b), 1e-300)))


def _newton_step(
    elements: list[Any],
    amp: list[int],
    w: float,
    a: FloatArray,
    k: ComplexArray,
    new: FloatArray,
    amplitudes_of: Any,
) -> FloatArray:
    """Newton step on R(a) = g(a) − a, with a forward-difference Jacobian (one element per column);
    the plain fixed-point step g(a) − a where that Jacobian is singular."""
    n = a.size
    residual = new - a
    jac = np.empty((n, n))
    size = max(float(np.max(a)), float(np.max(new)), 1e-300)
    for m in range(n):
        h = FD_STEP * max(float(a[m]), AMPLITUDE_FLOOR * size)
        shifted = a.copy()
        shifted[m] += h
        kk = k.copy()
        kk[m] = complex(elements[amp[m]].evaluate(np.array(w), np.array(shifted[m])))
        jac[:, m] = (amplitudes_of(kk) - shifted - residual) / h
    try:
        step = np.linalg.solve(jac, -residual)
    except np.linalg.LinAlgError:
        return residual
    return np.asarray(step, dtype=float) if np.all(np.isfinite(step)) else residual


def _one_level(
    system: System,
    elements: list[Any],
    amp: list[int],
    labels: tuple[str, ...],
    t: FloatArray,
    fixed: ComplexArray,
    f: FloatArray,
    rhs: FloatArray,
    level: float,
    tolerance: float,
    max_iterations: int,
    points: Mapping[str, ArrayLike] | None,
) -> LevelResponse:
    ta = t[amp]  # (n_amp, nk)
    outer = np.einsum("ja,jb->jab", ta, ta)
    omega = 2.0 * np.pi * f
    keep = system.dof_indices
    n_f, n_amp = f.size, len(amp)
    q = np.zeros((n_f, 6), dtype=complex)
    amplitudes = np.zeros((n_f, n_amp))
    k_amp = np.zeros((n_f, n_amp), dtype=complex)
    iterations = np.zeros(n_f, dtype=int)
    jumps: list[Jump] = []
    a = np.zeros(n_amp)  # the small-amplitude limit: r(0) = 1, a table's smallest amplitude

    def solve(d_fixed: ComplexArray, k: ComplexArray, f_hz: float) -> tuple[ComplexArray, FloatArray]:
        d = d_fixed + np.einsum("j,jab->ab", k, outer)
        try:
            x = np.linalg.solve(d, rhs.astype(complex))
        except np.linalg.LinAlgError:
            raise NumericalError(
                f"the dynamic stiffness is singular at {f_hz:.6g} Hz (level {level:g}); add damping"
            ) from None
        return x, np.abs(ta @ x)

    def converge(
        f_hz: float, d_fixed: ComplexArray, a: FloatArray
    ) -> tuple[FloatArray, ComplexArray, ComplexArray, int]:
        w = 2.0 * np.pi * f_hz
        k = _evaluate(elements, amp, w, a)
        x, new = solve(d_fixed, k, f_hz)
        count, since_start, starts = 1, 1, _restarts(a, new)
        while True:
            scale = np.maximum(np.maximum(new, a), AMPLITUDE_FLOOR * max(float(new.max()), 1e-300))
            change = float(np.max(np.abs(new - a) / scale))
            if not np.isfinite(change):
                raise NumericalError(f"the response is not finite at {f_hz:.6g} Hz (level {level:g})")
            if change <= tolerance:
                return a, k, x, count
            if count >= max_iterations:
                raise NumericalError(
                    f"the equivalent linearisation did not converge at {f_hz:.6g} Hz (level {level:g}) in "
                    f"{max_iterations} iterations (last relative change {change:.2e}, tolerance "
                    f"{tolerance:.0e}); refine the grid near that frequency or lower the level"
                )
            if since_start >= RESTART_ITERATIONS and starts:
                # Stuck (e.g. on a branch that ended at a fold): start again from another guess.
                a = starts.pop(0)
                k = _evaluate(elements, amp, w, a)
                x, new = solve(d_fixed, k, f_hz)
                count, since_start = count + 1, 1
                continue
            since_start += 1
            step = _newton_step(elements, amp, w, a, k, new, lambda kk: solve(d_fixed, kk, f_hz)[1])
            trial_state = None
            for direction in (step, new - a):  # damped Newton, then a damped fixed point
                beta = 1.0
                while beta >= MIN_RELAXATION and trial_state is None:
                    trial = np.maximum(a + beta * direction, 0.0)
                    k_trial = _evaluate(elements, amp, w, trial)
                    x_trial, new_trial = solve(d_fixed, k_trial, f_hz)
                    if float(np.max(np.abs(new_trial - trial) / scale)) < change:
                        trial_state = (trial, k_trial, x_trial, new_trial)
                    beta *= 0.5
                if trial_state is not None:
                    break
            if trial_state is None:  # no descent: the full fixed-point step (leaves a vanished branch)
                k_trial = _evaluate(elements, amp, w, new)
                x_trial, new_trial = solve(d_fixed, k_trial, f_hz)
                trial_state = (new, k_trial, x_trial, new_trial)
            a, k, x, new = trial_state
            count += 1

    def jump(f_lo: float, a_lo: FloatArray, f_hi: float, a_hi: FloatArray) -> Jump | None:
        """Bisect [f_lo, f_hi], continuing from the left; a jump if the change stays concentrated."""
        total = _relative(a_lo, a_hi)
        for _ in range(JUMP_BISECTIONS):
            mid = 0.5 * (f_lo + f_hi)
            d_mid = _fixed_part(system, elements, amp, np.array([2.0 * np.pi * mid]), t)[0]
            a_mid = converge(mid, d_mid, a_lo)[0]
            if _relative(a_lo, a_mid) >= _relative(a_mid, a_hi):
                f_hi, a_hi = mid, a_mid
            else:
                f_lo, a_lo = mid, a_mid
        gap = np.abs(a_hi - a_lo) / np.maximum(np.maximum(a_hi, a_lo), 1e-300)
        if float(gap.max()) < JUMP_PERSIST * total:
            return None  # steep but continuous: the change spread over the refined interval
        w_hi = 2.0 * np.pi * f_hi
        k_lo, k_hi = _evaluate(elements, amp, w_hi, a_lo), _evaluate(elements, amp, w_hi, a_hi)
        if float(np.max(np.abs(k_hi - k_lo) / np.abs(k_hi))) < JUMP_STIFFNESS:
            return None  # the elements hardly change: a sharp linear feature (a notch), not a fold
        worst = int(np.argmax(gap))
        return Jump(f_lo, f_hi, labels[worst], float(a_lo[worst]), float(a_hi[worst]))

    for i in range(n_f):
        a, k, x, count = converge(float(f[i]), fixed[i], a)
        if i > 0 and _relative(amplitudes[i - 1], a) > JUMP_RATIO:
            found = jump(float(f[i - 1]), amplitudes[i - 1], float(f[i]), a)
            if found is not None:
                jumps.append(found)
        if float(np.max(a, initial=0.0)) > MAX_AMPLITUDE:
            worst = int(np.argmax(a))
            raise InputError(
                f"level {level:g}: the amplitude of {labels[worst]} reaches {1e3 * float(a[worst]):.4g} mm at "
                f"{float(f[i]):.6g} Hz, more than the {1e3 * MAX_AMPLITUDE:g} mm an amplitude-dependent "
                "element is defined for; lower the level"
            )
        q[i, keep] = x
        amplitudes[i] = a
        k_amp[i] = k
        iterations[i] = count
    _warn_edges(elements, amp, omega, amplitudes)
    sampled = list(elements)
    for col, j in enumerate(amp):
        sampled[j] = _SampledElement(omega, k_amp[:, col], labels[col])
    equivalent = _with_elements(system, sampled)
    positions = {str(key): np.array(value, dtype=float).reshape(3) for key, value in (points or {}).items()}
    result = FrequencyResponse(
        method="direct",
        f_hz=_read_only(f.copy()),
        response=_read_only(q),
        point_names=tuple(positions),
        mount_names=tuple(m.name for m in system.mounts),
        _outputs=_Outputs(system=equivalent, f_hz=f, q=q, points=positions),
    )
    return LevelResponse(
        level=level,
        response=result,
        axis_labels=labels,
        amplitude=_read_only(amplitudes),
        iterations=_read_only(iterations),
        jumps=tuple(jumps),
    )


def _warn_edges(elements: list[Any], amp: list[int], omega: FloatArray, amplitudes: FloatArray) -> None:
    import warnings

    for col, j in enumerate(amp):
        element = elements[j]
        if isinstance(element, AmplitudeTable | PayneScaled):
            message = element.outside(omega, amplitudes[:, col])
            if message is not None:
                warnings.warn(message, ExtrapolationWarning, stacklevel=3)


def _with_elements(system: System, elements: list[Any]) -> System:
    import dataclasses

    mounts = []
    for m, mount in enumerate(system.mounts):
        mounts.append(dataclasses.replace(mount, elements=tuple(elements[3 * m : 3 * m + 3])))
    return dataclasses.replace(system, mounts=tuple(mounts))
