"""A receiver given by measured FRFs (receptances between node dofs), for coupling by FBS in Method I.

The data are receptances H_ij(ω) [m/N]: the translation of response dof i (``"NODE.AXIS"``, AXIS x, y or
z in global axes) per unit force at reference dof j, on a measured frequency grid. A file's accelerances
or mobilities are converted by its reader. Pairs are stored as measured; :meth:`MeasuredReceiver.pair`
serves H_ij from H_ij, from H_ji by reciprocity when only that one was measured, and the mean of the two
when both were (the symmetric part: reciprocity errors of a measurement are noise to average out).

Reciprocity is checked where both directions were measured, over the whole grid:
‖H_ij − H_ji‖₂ / max(‖H_ij‖₂, ‖H_ji‖₂) ≤ ``reciprocity_tolerance`` (default
:data:`RECIPROCITY_TOLERANCE`, 5 %; a norm over the grid, since a pointwise test fails at every
anti-resonance of a transfer FRF where both are small and noisy).

Between measured frequencies the receptance is interpolated linearly in its real and imaginary parts;
on a measured frequency it is the measured value; outside the measured range it is an error. Linear
interpolation is exact enough where the grid resolves the half-power bandwidth of every resonance
(Δf ≪ 2 ζ f_r); analyse on the measured grid itself (the ``paths`` command's default for such
receivers) to use the data only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["GRID_TOLERANCE", "RECIPROCITY_TOLERANCE", "MeasuredReceiver", "pair_label"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Default reciprocity tolerance: relative 2-norm difference of H_ij and H_ji over the grid (5 %).
RECIPROCITY_TOLERANCE = 0.05
# A frequency counts as on the measured grid's edge within this relative distance (rounding of Hz ↔ rad/s).
GRID_TOLERANCE = 1.0e-9
_AXES = ("x", "y", "z")


def pair_label(response: str, reference: str) -> str:
    """``"RESPONSE/REFERENCE"``, e.g. ``"seat.z/fl.x"``: the response at ``seat.z`` per force at ``fl.x``."""
    return f"{response}/{reference}"


@dataclass(frozen=True, eq=False)
class MeasuredReceiver:
    """A receiver from measured receptances at named nodes.

    Parameters
    ----------
    name : str
    node_names : tuple of str
    node_positions : ndarray, shape (n_nodes, 3) [m]
        In the system's frame (global axes).
    f_hz : ndarray, shape (n_f,) [Hz]
        The measured grid, strictly increasing, positive.
    responses, references : tuple of str
        ``"NODE.AXIS"`` of each measured pair (equal lengths, n_pairs; a pair appears once).
    data : ndarray, shape (n_f, n_pairs) complex [m/N]
        The receptance of each pair.
    reciprocity_tolerance : float
        See the module notes.
    source : str or None
        The data file, for messages.
    """

    name: str
    node_names: tuple[str, ...]
    node_positions: FloatArray
    f_hz: FloatArray
    responses: tuple[str, ...]
    references: tuple[str, ...]
    data: ComplexArray
    reciprocity_tolerance: float = RECIPROCITY_TOLERANCE
    source: str | None = None

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.node_names)
        object.__setattr__(self, "node_names", names)
        if not self.name or "." in self.name:
            raise ValueError(f"receiver name {self.name!r} must be non-empty and without '.'")
        if not names or len(set(names)) != len(names) or any(not n or "." in n for n in names):
            raise ValueError(f"receiver {self.name!r}: node names must be distinct, non-empty, without '.'")
        positions = np.array(self.node_positions, dtype=float).reshape(len(names), 3)
        f = np.array(self.f_hz, dtype=float).reshape(-1)
        responses = tuple(str(d) for d in self.responses)
        references = tuple(str(d) for d in self.references)
        data = np.array(self.data, dtype=complex).reshape(f.size, len(responses))
        if f.size < 2 or not np.all(np.isfinite(f)) or f[0] <= 0 or np.any(np.diff(f) <= 0):
            raise ValueError(
                f"receiver {self.name!r}: the measured frequencies must be at least two, positive and "
                "strictly increasing"
            )
        if len(references) != len(responses) or not responses:
            raise ValueError(f"receiver {self.name!r}: give one reference dof per response dof (and some)")
        for dof in (*responses, *references):
            self._check_dof(dof)
        labels = [pair_label(a, b) for a, b in zip(responses, references, strict=True)]
        if len(set(labels)) != len(labels):
            twice = sorted({x for x in labels if labels.count(x) > 1})
            raise ValueError(f"receiver {self.name!r}: pairs given twice: {', '.join(twice)}")
        if not np.all(np.isfinite(data)) or not np.all(np.isfinite(positions)):
            raise ValueError(f"receiver {self.name!r}: the data or node positions are not all finite")
        if not 0.0 < float(self.reciprocity_tolerance) < 1.0:
            raise ValueError(f"receiver {self.name!r}: the reciprocity tolerance must lie in (0, 1)")
        for key, value in (("node_positions", positions), ("f_hz", f), ("data", data)):
            value.flags.writeable = False
            object.__setattr__(self, key, value)
        object.__setattr__(self, "responses", responses)
        object.__setattr__(self, "references", references)
        object.__setattr__(self, "reciprocity_tolerance", float(self.reciprocity_tolerance))

    def _check_dof(self, dof: str) -> None:
        node, _, axis = dof.rpartition(".")
        if axis not in _AXES or node not in self.node_names:
            raise ValueError(
                f"receiver {self.name!r}: {dof!r} is no node dof; write NODE.AXIS with NODE one of "
                f"{', '.join(self.node_names)} and AXIS one of x, y, z"
            )

    @property
    def n_nodes(self) -> int:
        return len(self.node_names)

    @property
    def pairs(self) -> tuple[str, ...]:
        """``"RESPONSE/REFERENCE"`` of every measured pair, in data order."""
        return tuple(pair_label(a, b) for a, b in zip(self.responses, self.references, strict=True))

    def node_index(self, name: str) -> int:
        if name not in self.node_names:
            raise ValueError(
                f"receiver {self.name!r} has no node {name!r}; its nodes are: {', '.join(self.node_names)}"
            )
        return self.node_names.index(name)

    def _columns(self) -> dict[str, int]:
        return {label: k for k, label in enumerate(self.pairs)}

    def missing(self, rows: Sequence[str], cols: Sequence[str]) -> tuple[str, ...]:
        """The pairs ``"ROW/COL"`` needed for H[rows, cols] of which neither direction was measured."""
        have = self._columns()
        out: list[str] = []
        for r in rows:
            for c in cols:
                if pair_label(r, c) in have or pair_label(c, r) in have or pair_label(c, r) in out:
                    continue
                out.append(pair_label(r, c))  # once per unordered pair
        return tuple(dict.fromkeys(out))

    def reciprocity_errors(self, dofs: Sequence[str]) -> dict[str, float]:
        """``{"I/J": error}`` for the pairs among ``dofs`` measured both ways (I before J in ``dofs``):
        ‖H_ij − H_ji‖₂ / max(‖H_ij‖₂, ‖H_ji‖₂) over the grid."""
        have = self._columns()
        out: dict[str, float] = {}
        for a, i in enumerate(dofs):
            for j in dofs[a + 1 :]:
                ij, ji = have.get(pair_label(i, j)), have.get(pair_label(j, i))
                if ij is None or ji is None:
                    continue
                hij, hji = self.data[:, ij], self.data[:, ji]
                scale = max(float(np.linalg.norm(hij)), float(np.linalg.norm(hji)))
                out[pair_label(i, j)] = float(np.linalg.norm(hij - hji)) / scale if scale > 0 else 0.0
        return out

    def check(self, rows: Sequence[str], cols: Sequence[str]) -> None:
        """Raise ValueError listing the missing pairs of H[rows, cols], or the pairs among rows and cols
        that break reciprocity beyond the tolerance."""
        for dof in (*rows, *cols):
            self._check_dof(dof)
        gone = self.missing(rows, cols)
        if gone:
            raise ValueError(
                f"receiver {self.name!r} lacks {len(gone)} FRF pair(s) (neither direction measured): "
                f"{', '.join(gone)}; measure them or leave out the mounts or targets that need them"
            )
        dofs = list(dict.fromkeys([*cols, *rows]))
        errors = self.reciprocity_errors(dofs)
        bad = {k: v for k, v in errors.items() if v > self.reciprocity_tolerance}
        if bad:
            listing = ", ".join(f"{k} {100 * v:.1f} %" for k, v in sorted(bad.items(), key=lambda x: -x[1]))
            raise ValueError(
                f"receiver {self.name!r}: the FRFs are not reciprocal within "
                f"{100 * self.reciprocity_tolerance:g} % (‖H_ij − H_ji‖ / max ‖H‖ over the grid): {listing}; "
                "check the measurement or raise reciprocity_tolerance"
            )

    def pair(self, response: str, reference: str) -> ComplexArray:
        """H_ij on the measured grid, shape (n_f,) complex [m/N] (see the module notes for reciprocity)."""
        have = self._columns()
        ij, ji = have.get(pair_label(response, reference)), have.get(pair_label(reference, response))
        if ij is None and ji is None:
            raise ValueError(
                f"receiver {self.name!r}: no FRF {pair_label(response, reference)} (nor its reciprocal)"
            )
        if ij is not None and ji is not None:
            return np.asarray(0.5 * (self.data[:, ij] + self.data[:, ji]), dtype=complex)
        return np.asarray(self.data[:, ij if ij is not None else ji], dtype=complex)

    def receptance(self, omega: ArrayLike, rows: Sequence[str], cols: Sequence[str]) -> ComplexArray:
        """H(ω) between node dofs from the measurement, shape (n, n_rows, n_cols) complex [m/N].

        Parameters
        ----------
        omega : array_like, shape (n,) [rad/s]
            Inside the measured range (see the module notes for the interpolation).
        rows, cols : sequence of str
            ``"NODE.AXIS"``: response and excitation dofs.

        Raises
        ------
        ValueError
            A frequency lies outside the measured range, or a pair is missing both ways.
        """
        f = np.atleast_1d(np.asarray(omega, dtype=float)) / (2.0 * np.pi)
        lo, hi = self.f_hz[0], self.f_hz[-1]
        slack = GRID_TOLERANCE * hi
        if f.size and (not np.all(np.isfinite(f)) or f.min() < lo - slack or f.max() > hi + slack):
            raise ValueError(
                f"receiver {self.name!r} was measured from {lo:g} to {hi:g} Hz; the analysis asks "
                f"{f.min():g}-{f.max():g} Hz: keep the frequencies inside the measured range"
            )
        f = np.clip(f, lo, hi)
        gone = self.missing(rows, cols)
        if gone:
            self.check(rows, cols)  # raises, listing them
        out = np.empty((f.size, len(rows), len(cols)), dtype=complex)
        for a, r in enumerate(rows):
            for b, c in enumerate(cols):
                h = self.pair(r, c)
                out[:, a, b] = np.interp(f, self.f_hz, h.real) + 1j * np.interp(f, self.f_hz, h.imag)
        return out
