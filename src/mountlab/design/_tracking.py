"""Mode tracking and the output columns of a chunk of variants.

Each variant's modes are matched to the nominal system's modes by the mass-weighted modal assurance
criterion of the body motions, MAC = |φᴴ M u|² / ((φᴴ M φ)(uᴴ M u)) with the nominal M (complex vectors
for Methods II/III), so that ``mode[rx]`` names the same physical mode in every variant. A variant whose
matching is not clear (a best MAC below ``TRACKING_MIN_MAC``, a runner-up within ``TRACKING_MARGIN`` of
it, or two nominal modes matched to one mode) is flagged ``tracking_ambiguous``: its values are kept
(best match) but the statistics leave it out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._complex import (
    MOUNT_MODE_PARTICIPATION,
    REAL_EIGENVALUE_TOLERANCE,
    ComplexModes,
)
from mountlab.analysis._modes import modes
from mountlab.design._batched import AssemblyPlan, Solution, Stack
from mountlab.model.study_spec import FrfPeakOutput
from mountlab.model.system import DOF_NAMES, System

__all__ = [
    "TRACKING_MARGIN",
    "TRACKING_MIN_MAC",
    "NominalModes",
    "chunk_columns",
    "needs_adjoint",
    "nominal_modes",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# A tracked mode's best MAC must reach this, and beat the next best by TRACKING_MARGIN; otherwise the
# variant is flagged ambiguous (two modes have exchanged or mixed their shapes).
TRACKING_MIN_MAC = 0.6
TRACKING_MARGIN = 0.2
_ROLL = DOF_NAMES.index("rx")
# Golden-section steps refining an FRF peak between the neighbours of its largest grid point: the
# bracket (two grid steps) shrinks by 0.618 per step, so 60 steps reach round-off.
PEAK_ITERATIONS = 60
# Complex numbers per block of the FRF-peak evaluation (variants x frequencies x states): 16 MB.
PEAK_BLOCK = 1 << 20


@dataclass(frozen=True, eq=False)
class NominalModes:
    """The modes every variant is tracked to.

    Attributes
    ----------
    names : tuple of str
        ``x`` ... ``rz`` for body modes (by their dominant dof; a second mode of the same dof is ``y_2``),
        ``mount1``, ``mount2`` ... for the mounts' internal modes, in frequency order.
    shapes : ndarray, shape (6, n_tracked) complex
        Body motion of each nominal mode.
    dofs : ndarray of int, shape (n_tracked,)
        The dof whose KE fraction is reported as ``mode[NAME].ke_fraction``.
    frequencies_hz : ndarray, shape (n_tracked,)
    """

    names: tuple[str, ...]
    shapes: ComplexArray
    dofs: NDArray[np.int_]
    frequencies_hz: FloatArray


def nominal_modes(system: System, method: str, reference_frequency_hz: float = 0.0) -> NominalModes:
    """Modes of the nominal system (``mountlab.modes``) named for tracking; overdamped ones are left out."""
    result = modes(system, method, reference_frequency_hz=reference_frequency_hz)
    n = result.natural_frequencies_hz.size
    kinds = result.kinds if isinstance(result, ComplexModes) else ("body",) * n
    names: list[str] = []
    keep: list[int] = []
    mounts = 0
    for r in range(n):
        if kinds[r] == "overdamped":
            continue
        if kinds[r] == "mount":
            mounts += 1
            names.append(f"mount{mounts}")
        else:
            base = result.dominant[r]
            count = sum(1 for x in names if x == base or x.startswith(base + "_"))
            names.append(base if count == 0 else f"{base}_{count + 1}")
        keep.append(r)
    index = np.array(keep, dtype=int)
    dofs = np.argmax(result.ke_fractions[index], axis=1)
    return NominalModes(
        names=tuple(names),
        shapes=np.asarray(result.mode_shapes[:, index], dtype=complex),
        dofs=np.asarray(dofs, dtype=int),
        frequencies_hz=np.asarray(result.natural_frequencies_hz[index], dtype=float),
    )


def _mac(weight: FloatArray, nominal: ComplexArray, body: ComplexArray) -> FloatArray:
    """MAC (n, n_tracked, n_modes) between nominal shapes (6, T) and body parts (n, 6, n_modes).

    The products with the constant 6 x 6 weight and the nominal shapes are one matrix product each over
    all variants' modes side by side (6, n·n_modes), not a stack of small ones.
    """
    n, rows, m = body.shape
    wn = weight @ nominal  # (6, T)
    side = np.ascontiguousarray(np.swapaxes(body, 0, 1)).reshape(rows, n * m)  # (6, n·m)
    cross = (wn.conj().T @ side).reshape(-1, n, m)  # (T, n, m)
    self_nominal = np.real(np.sum(nominal.conj() * wn, axis=0))
    # Re(uᴴ M u) with M real and symmetric: the real and imaginary parts separately.
    self_body = np.sum(side.real * (weight @ side.real) + side.imag * (weight @ side.imag), axis=0)
    den = self_nominal[:, None, None] * self_body.reshape(n, m)[None, :, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        mac = (cross.real**2 + cross.imag**2) / den
    return np.swapaxes(np.where(den > 0, mac, 0.0), 0, 1)


def _best_two(mac: FloatArray) -> tuple[NDArray[np.intp], FloatArray, FloatArray]:
    """Per variant and tracked mode: the best-matching mode (the first of equal ones, as a stable sort
    of −MAC), its MAC, and the runner-up's MAC (0 when there is a single mode)."""
    best = np.argmax(mac, axis=2)
    best_mac = np.take_along_axis(mac, best[:, :, None], axis=2)[:, :, 0]
    if mac.shape[2] == 1:
        return best, best_mac, np.zeros_like(best_mac)
    others = mac.copy()
    np.put_along_axis(others, best[:, :, None], -np.inf, axis=2)
    return best, best_mac, np.max(others, axis=2)


def needs_adjoint(outputs: tuple[str, ...], peaks: tuple[FrfPeakOutput, ...]) -> bool:
    """Whether the outputs use the adjoint vectors V (roll purity's participation, FRF peaks)."""
    return "roll_purity" in outputs or bool(peaks)


def _participation(plan: AssemblyPlan, stack: Stack, solution: Solution) -> FloatArray:
    """2|V_rᵀ M u̇_r| over the body velocity rows, shape (n, n_s) (as ``mountlab.complex_modes``)."""
    assert solution.left is not None
    velocity = solution.right[:, plan.velocity_rows, :]
    adjoint = solution.left[:, plan.velocity_rows, :]
    if plan.basis.shape[1] != 6:
        velocity, adjoint = np.matmul(plan.basis, velocity), np.matmul(plan.basis, adjoint)
    return np.asarray(2.0 * np.abs(np.sum(adjoint * np.matmul(stack.mass, velocity), axis=1)), dtype=float)


def chunk_columns(
    plan: AssemblyPlan,
    nominal: NominalModes,
    stack: Stack,
    solution: Solution,
    *,
    outputs: tuple[str, ...],
    peaks: tuple[FrfPeakOutput, ...],
) -> dict[str, NDArray[np.generic]]:
    """The output columns of a solved chunk, each of length n (see the module docstring)."""
    lam = solution.eigenvalues
    n, ns = lam.shape
    if plan.method == "real":
        kept = body_kind = np.ones((n, ns), dtype=bool)
        real = None
    else:
        real = np.abs(lam.imag) <= REAL_EIGENVALUE_TOLERANCE * np.abs(lam)
        kept = real | (lam.imag > 0)
        body_kind = kept
    # LAPACK returns a conjugate pair as neighbours, Im λ > 0 first. When the kept modes of every variant
    # are exactly the first of each pair (no real eigenvalues: the usual case), only those columns are
    # needed: the best and runner-up MAC are the same as over all columns with the others at −1.
    half = (
        plan.method != "real"
        and ns >= 4
        and ns % 2 == 0
        and bool(np.all(kept[:, 0::2]))
        and not bool(np.any(kept[:, 1::2]))
    )
    columns_used = slice(0, None, 2) if half else slice(None)
    lam = lam[:, columns_used]
    u = solution.right[:, :, columns_used]
    kept, body_kind = kept[:, columns_used], body_kind[:, columns_used]
    basis = plan.basis
    identity = basis.shape[1] == 6
    body = u[:, plan.body_rows, :] if identity else np.matmul(basis, u[:, plan.body_rows, :])  # (n, 6, m)
    if plan.method == "real":
        frequency = lam.real / (2.0 * np.pi)
        damping = np.zeros(lam.shape)
        # Real modes: ξ = φ (Mφ) / φᵀMφ with the full M (the inertia's products enter).
        weighted = body.real * np.einsum("nij,njr->nir", stack.mass, body.real)
        ke = weighted / weighted.sum(axis=1, keepdims=True)
    else:
        mass_diag = np.diagonal(stack.mass, axis1=1, axis2=2)  # (n, 6)
        energy = mass_diag[:, :, None] * (body.real**2 + body.imag**2)
        ke = energy / energy.sum(axis=1, keepdims=True)  # (n, 6, m)
        magnitude = np.abs(lam)
        frequency = magnitude / (2.0 * np.pi)
        damping = -lam.real / magnitude
        if "roll_purity" in outputs:
            participation = _participation(plan, stack, solution)[:, columns_used]
            assert real is not None
            body_kind = ~real[:, columns_used] & (participation >= MOUNT_MODE_PARTICIPATION)
    weight = plan.system.body.mass_matrix
    mac = _mac(weight, nominal.shapes, body)
    if not half:
        mac = np.where(kept[:, None, :], mac, -1.0)
    best, best_mac, second_mac = _best_two(mac)
    if half:
        lam_index = 2 * best  # the eigenvalue's column in the solution
    else:
        lam_index = best
    ambiguous = np.any((best_mac < TRACKING_MIN_MAC) | (best_mac - second_mac < TRACKING_MARGIN), axis=1)
    sorted_best = np.sort(lam_index, axis=1)
    ambiguous |= np.any(sorted_best[:, 1:] == sorted_best[:, :-1], axis=1)
    columns: dict[str, NDArray[np.generic]] = {}
    for t, name in enumerate(nominal.names):
        r = best[:, t]
        stem = f"mode[{name}]"
        if "modes" in outputs:
            columns[f"{stem}.frequency_hz"] = frequency[np.arange(n), r]
            columns[f"{stem}.damping_ratio"] = damping[np.arange(n), r]
            columns[f"{stem}.ke_fraction"] = ke[np.arange(n), nominal.dofs[t], r]
            columns[f"{stem}.mac"] = best_mac[:, t]
        if "ke_fractions" in outputs:
            for d, dof in enumerate(DOF_NAMES):
                columns[f"{stem}.ke_{dof}"] = ke[np.arange(n), d, r]
    columns["tracking_ambiguous"] = ambiguous
    if "roll_purity" in outputs:
        roll = np.where(kept, ke[:, _ROLL, :], -np.inf)
        body_roll = np.where(body_kind & kept, roll, -np.inf)
        has_body = np.any(body_kind & kept, axis=1)
        columns["roll_purity"] = np.where(has_body, body_roll.max(axis=1), roll.max(axis=1))
    for peak in peaks:
        frequency_hz, magnitude = frf_peak(plan, stack, solution, peak)
        columns[f"frf_peak[{peak.name}].frequency_hz"] = frequency_hz
        columns[f"frf_peak[{peak.name}].magnitude"] = magnitude
    return columns


def peak_grid(peak: FrfPeakOutput) -> FloatArray:
    """The log-spaced frequencies [Hz] on which an FRF peak is searched."""
    return np.geomspace(peak.f_low_hz, peak.f_high_hz, peak.points)


def frf_peak(
    plan: AssemblyPlan, stack: Stack, solution: Solution, peak: FrfPeakOutput
) -> tuple[FloatArray, FloatArray]:
    """Frequency [Hz] and |H| [m or rad per the file's excitation] of the largest response of one dof.

    H(jω) = C_q U (jωI − Λ)⁻¹ Vᵀ g(ω) with g(ω) = Σ_i (jω)^i G_i f (Vᵀ A U = I), over all 2n modes, on
    :func:`peak_grid`, then refined by a golden-section search between the neighbours of the largest
    grid point (``PEAK_ITERATIONS`` steps; at a band edge the bracket stops at the edge).
    """
    assert solution.left is not None
    f_hz = peak_grid(peak)
    s = 2j * np.pi * f_hz
    basis_row = plan.basis[peak.dof]  # (n_body,)
    shape = np.einsum("k,nkr->nr", basis_row, solution.right[:, plan.body_rows, :])  # (n, n_s)
    factors = np.einsum("nis,nsr->nir", stack.forcing.astype(complex), solution.left)  # (n, orders, n_s)
    lam = solution.eigenvalues
    response = np.zeros((lam.shape[0], f_hz.size), dtype=complex)
    block = max(1, PEAK_BLOCK // (f_hz.size * lam.shape[1]))
    for lo in range(0, lam.shape[0], block):
        poles = 1.0 / (s[None, :, None] - lam[lo : lo + block, None, :])  # (b, n_f, n_s)
        for i in range(factors.shape[1]):
            weights = shape[lo : lo + block] * factors[lo : lo + block, i]  # (b, n_s)
            response[lo : lo + block] += (s**i)[None, :] * np.einsum("nr,nfr->nf", weights, poles)
    magnitude = np.abs(response)
    top = np.argmax(magnitude, axis=1)
    lo_f = np.log(f_hz[np.maximum(top - 1, 0)])
    hi_f = np.log(f_hz[np.minimum(top + 1, f_hz.size - 1)])

    def at(log_f: FloatArray) -> FloatArray:
        s1 = 2j * np.pi * np.exp(log_f)[:, None]  # (n, 1)
        poles = 1.0 / (s1 - lam)  # (n, n_s)
        total = np.zeros(lam.shape[0], dtype=complex)
        for i in range(factors.shape[1]):
            total += s1[:, 0] ** i * np.sum(shape * factors[:, i] * poles, axis=1)
        return np.asarray(np.abs(total), dtype=float)

    # Golden-section search for the maximum of |H| between the neighbours of the largest grid point.
    ratio = 0.5 * (np.sqrt(5.0) - 1.0)
    x1 = hi_f - ratio * (hi_f - lo_f)
    x2 = lo_f + ratio * (hi_f - lo_f)
    h1, h2 = at(x1), at(x2)
    for _ in range(PEAK_ITERATIONS):
        left = h1 >= h2  # the maximum lies in [lo, x2]
        hi_f = np.where(left, x2, hi_f)
        lo_f = np.where(left, lo_f, x1)
        new = np.where(left, hi_f - ratio * (hi_f - lo_f), lo_f + ratio * (hi_f - lo_f))
        hn = at(new)
        x2, h2, x1, h1 = (
            np.where(left, x1, new),
            np.where(left, h1, hn),
            np.where(left, new, x2),
            np.where(left, hn, h2),
        )
    best = np.where(h1 >= h2, x1, x2)
    peak_m = np.maximum(h1, h2)
    rows = np.arange(lam.shape[0])
    grid_m = magnitude[rows, top]
    better = peak_m >= grid_m
    peak_f = np.where(better, np.exp(best), f_hz[top])
    peak_m = np.where(better, peak_m, grid_m)
    return peak_f, peak_m
