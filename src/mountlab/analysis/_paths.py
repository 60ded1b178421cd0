"""Transfer path contributions and their ranking in frequency bands (kernels on arrays).

A mount element j attached to receiver node n(j) along the unit global axis d_j applies the force F_j(ω)
(its K_j(jω) times its coupled deflection) to the receiver. With H_t,n(ω) (1 × 3) the receiver's
receptance from a force at node n (global x, y, z) to target t, the contribution of path j to t is

    c_t,j(ω) = H_t,n(j)(ω) d_j F_j(ω),

and Σ_j c_t,j = H_t,· g with g the sum of the element forces on the receiver's nodes: the coupled target
response. Nothing else loads the receiver, so the paths are complete.

Band ranking (:func:`rank_bands`), for a band [lo, hi] and the grid points f_i inside it:

- RMS of a path, sqrt(∫|c|² df / (f_last − f_first)) by the trapezoidal rule over those points (|c| itself
  if only one point is in the band): a level, independent of the grid's density;
- share of a path, ∫Re(c · conj(y)) df / ∫|y|² df with y the total: the part of the total's energy that
  the path carries in phase with it. Shares sum to 1 over the paths (since Σ c = y); a negative share is
  a path that cancels part of the others.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.errors import InputError

__all__ = ["BandRanking", "octave_bands", "path_contributions", "rank_bands"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Octave bands: centres 1000 · 2^k Hz, edges at centre · 2^(∓1/2) (IEC 61260 base-2 midband frequencies).
OCTAVE_REFERENCE_HZ = 1000.0


def path_contributions(
    h_target_nodes: ArrayLike,
    element_forces: ArrayLike,
    directions: ArrayLike,
    element_node: ArrayLike,
) -> ComplexArray:
    """c_t,j = H_t,n(j) d_j F_j, shape (n_f, n_targets, n_elements) complex [m per unit excitation].

    Parameters
    ----------
    h_target_nodes : array_like, shape (n_f, n_targets, 3 n_nodes) complex [m/N]
        Receptance from a force at each node (x, y, z in global axes, node after node) to each target.
    element_forces : array_like, shape (n_f, n_elements) complex [N]
        Force each element applies to the receiver along its axis.
    directions : array_like, shape (n_elements, 3)
        Each element's unit axis in global axes.
    element_node : array_like of int, shape (n_elements,)
        The node (index into the nodes of ``h_target_nodes``) each element is attached to.
    """
    h = np.asarray(h_target_nodes, dtype=complex)
    force = np.asarray(element_forces, dtype=complex)
    d = np.asarray(directions, dtype=float)
    node = np.asarray(element_node, dtype=int)
    n_f, n_t, width = h.shape
    if width % 3 or force.shape != (n_f, node.size) or d.shape != (node.size, 3):
        raise ValueError(
            f"shapes do not match: H {h.shape}, forces {force.shape}, directions {d.shape}, nodes {node.shape}"
        )
    per_node = h.reshape(n_f, n_t, width // 3, 3)[:, :, node, :]  # (n_f, n_t, n_el, 3)
    transfer = np.einsum("ftjc,jc->ftj", per_node, d)
    return np.asarray(transfer * force[:, None, :], dtype=complex)


@dataclass(frozen=True, eq=False)
class BandRanking:
    """Paths ranked in frequency bands (see the module's notes for RMS and share).

    Attributes
    ----------
    bands_hz : ndarray, shape (n_bands, 2) [Hz]
        Lower and upper edge of each band that holds at least one grid point.
    paths : tuple of str
    rms : ndarray, shape (n_bands, n_paths) [m per unit excitation]
    share : ndarray, shape (n_bands, n_paths)
        Fraction of the total's band energy each path carries in phase with it (sums to 1 per band).
    total_rms : ndarray, shape (n_bands,)
    order : ndarray of int, shape (n_bands, n_paths)
        Path indices by decreasing RMS in each band.
    """

    bands_hz: FloatArray
    paths: tuple[str, ...]
    rms: FloatArray
    share: FloatArray
    total_rms: FloatArray
    order: NDArray[np.int_]

    def to_dict(self) -> dict[str, object]:
        return {
            "bands_hz": self.bands_hz.tolist(),
            "bands": [
                {
                    "band_hz": self.bands_hz[b].tolist(),
                    "total_rms": float(self.total_rms[b]),
                    "paths": [
                        {
                            "path": self.paths[j],
                            "rms": float(self.rms[b, j]),
                            "share": float(self.share[b, j]),
                        }
                        for j in self.order[b]
                    ],
                }
                for b in range(self.bands_hz.shape[0])
            ],
        }


def octave_bands(f_hz: ArrayLike) -> FloatArray:
    """The octave bands (base 2, centres 1000 · 2^k Hz) that overlap the grid, shape (n_bands, 2) [Hz]."""
    f = np.asarray(f_hz, dtype=float)
    positive = f[f > 0]
    if positive.size == 0:
        raise InputError("octave bands need frequencies above 0 Hz")
    lo = int(np.floor(np.log2(positive[0] / OCTAVE_REFERENCE_HZ) + 0.5))
    hi = int(np.ceil(np.log2(positive[-1] / OCTAVE_REFERENCE_HZ) - 0.5))
    centres = OCTAVE_REFERENCE_HZ * 2.0 ** np.arange(lo, hi + 1, dtype=float)
    return np.stack([centres / np.sqrt(2.0), centres * np.sqrt(2.0)], axis=1)


def _band_integral(f: FloatArray, values: FloatArray) -> FloatArray:
    """∫ values df over the grid points by the trapezoidal rule, along axis 0 (one point: the value)."""
    if f.size == 1:
        return np.asarray(values[0], dtype=float)
    return np.asarray(np.trapezoid(values, f, axis=0), dtype=float)


def _bands(bands_hz: ArrayLike) -> FloatArray:
    """The bands as an (n, 2) array of finite edges >= 0 Hz, or an InputError saying what is wrong."""
    try:
        bands = np.asarray(bands_hz, dtype=float)
    except (TypeError, ValueError):
        raise InputError("the bands must be numbers: pairs (low, high) in Hz, e.g. [(20, 50)]") from None
    if bands.shape == (2,):  # one band
        bands = bands.reshape(1, 2)
    if bands.ndim != 2 or bands.shape[1] != 2 or bands.shape[0] == 0:
        raise InputError(f"the bands have shape {bands.shape}; give pairs (low, high) in Hz, e.g. [(20, 50)]")
    if not np.all(np.isfinite(bands)) or np.any(bands < 0):
        raise InputError("a band edge is negative or not finite; give edges from 0 Hz, e.g. [(20, 50)]")
    return bands


def rank_bands(
    f_hz: ArrayLike,
    contributions: ArrayLike,
    total: ArrayLike,
    paths: tuple[str, ...],
    bands_hz: ArrayLike | None = None,
) -> BandRanking:
    """Rank paths by RMS in each band, with each path's in-phase share of the total's energy.

    Parameters
    ----------
    f_hz : array_like, shape (n_f,) [Hz]
    contributions : array_like, shape (n_f, n_paths) complex
    total : array_like, shape (n_f,) complex
    paths : tuple of str
    bands_hz : array_like, shape (n_bands, 2) [Hz], optional
        Default: the octave bands over the grid (:func:`octave_bands`). Bands holding no grid point are
        left out; none holding any is an error.
    """
    f = np.asarray(f_hz, dtype=float)
    c = np.asarray(contributions, dtype=complex)
    y = np.asarray(total, dtype=complex)
    bands = octave_bands(f) if bands_hz is None else _bands(bands_hz)
    if np.any(bands[:, 1] <= bands[:, 0]):
        raise InputError("a band's upper edge must lie above its lower edge")
    kept, rms, share, total_rms = [], [], [], []
    for lo, hi in bands:
        inside = (f >= lo) & (f <= hi)
        if not np.any(inside):
            continue
        fb = f[inside]
        width = fb[-1] - fb[0] if fb.size > 1 else 1.0
        energy = _band_integral(fb, np.abs(y[inside]) ** 2)
        kept.append((lo, hi))
        rms.append(np.sqrt(_band_integral(fb, np.abs(c[inside]) ** 2) / width))
        total_rms.append(float(np.sqrt(energy / width)))
        inphase = _band_integral(fb, (c[inside] * np.conj(y[inside])[:, None]).real)
        share.append(inphase / energy if energy > 0 else np.zeros(len(paths)))
    if not kept:
        raise InputError(
            f"no band holds a frequency of the grid ({f[0]:g}-{f[-1]:g} Hz); give bands inside the grid"
        )
    rms_a = np.array(rms, dtype=float).reshape(len(kept), len(paths))
    return BandRanking(
        bands_hz=np.array(kept, dtype=float),
        paths=paths,
        rms=rms_a,
        share=np.array(share, dtype=float).reshape(len(kept), len(paths)),
        total_rms=np.array(total_rms, dtype=float),
        order=np.argsort(-rms_a, axis=1, kind="stable"),
    )
