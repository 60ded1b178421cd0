"""Grids and rectangular coordinate systems of a deck, resolved into the basic system (deck units).

CORD2R (origin A, B on the z axis, C in the xz plane, given in system RID) and CORD1R (the same from
three grids) may refer to each other and to grids in any order; cycles are refused. Cylindrical and
spherical systems are refused: a mount's axes must be a fixed rectangular frame.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mountlab.io.nastran._cards import Card

__all__ = ["Frame", "Geometry"]

FloatArray = NDArray[np.float64]

# Nastran's own threshold for a degenerate coordinate system or element axis is relative; this one is
# relative to the distances involved.
DEGENERATE = 1e-9

Frame = tuple[FloatArray, FloatArray]  # (origin in basic, rotation with the axes as columns)


def _unit(vector: FloatArray, scale: float) -> FloatArray | None:
    norm = float(np.linalg.norm(vector))
    if not norm > DEGENERATE * max(scale, 1e-300):
        return None
    return np.asarray(vector / norm, dtype=float)


class Geometry:
    """Positions of grids and frames of coordinate systems in the basic system."""

    def __init__(self, grids: dict[int, Card], coords: dict[int, tuple[Card, int]]) -> None:
        self.grids = grids
        self.coords = coords  # cid -> (card, position of the system on the card: 0, or 1 for CORD1R's second)
        self._frames: dict[int, Frame] = {0: (np.zeros(3), np.eye(3))}
        self._positions: dict[int, FloatArray] = {}
        self._busy: set[tuple[str, int]] = set()

    def grid(self, gid: int, card: Card, what: str) -> Card:
        found = self.grids.get(gid)
        if found is None:
            raise card.error(f"grid {gid} is not defined (no GRID {gid} in the deck)", what)
        return found

    def frame(self, cid: int, card: Card, what: str) -> Frame:
        """Origin and axes of rectangular system ``cid`` (0: basic)."""
        if cid in self._frames:
            return self._frames[cid]
        entry = self.coords.get(cid)
        if entry is None:
            raise card.error(f"coordinate system {cid} is not defined (no CORD2R or CORD1R {cid})", what)
        if ("cord", cid) in self._busy:
            raise card.error(f"coordinate system {cid} is defined in terms of itself (a cycle)", what)
        self._busy.add(("cord", cid))
        try:
            frame = self._build_frame(*entry)
        finally:
            self._busy.discard(("cord", cid))
        self._frames[cid] = frame
        return frame

    def _build_frame(self, card: Card, slot: int) -> Frame:
        if card.name == "CORD2R":
            rid = card.integer(1, "RID", 0)
            origin, axes = self.frame(rid, card, "RID")
            a, b, c = (
                np.array([card.real(2 + 3 * k + j, f"{p}{j + 1}", 0.0) for j in range(3)])
                for k, p in enumerate("ABC")
            )
            a, b, c = (origin + axes @ v for v in (a, b, c))
        else:  # CORD1R: CID G1 G2 G3 (twice per card)
            base = 4 * slot
            a, b, c = (
                self.position(card.integer(base + 1 + j, f"G{j + 1}"), card, f"G{j + 1}") for j in range(3)
            )
        scale = max(float(np.linalg.norm(b - a)), float(np.linalg.norm(c - a)), 1.0)
        z = _unit(b - a, scale)
        y = None if z is None else _unit(np.cross(z, c - a), scale)
        if z is None or y is None:
            raise card.error(
                "the three points do not define a system (B coincides with A, or C lies on the z axis AB)"
            )
        x = np.cross(y, z)
        return a, np.column_stack([x, y, z])

    def position(self, gid: int, card: Card, what: str) -> FloatArray:
        """Location of grid ``gid`` in the basic system [deck length]."""
        if gid in self._positions:
            return self._positions[gid]
        grid = self.grid(gid, card, what)
        if ("grid", gid) in self._busy:
            raise grid.error("its location depends on itself through coordinate systems (a cycle)", "CP")
        self._busy.add(("grid", gid))
        try:
            cp = grid.integer(1, "CP", 0)
            origin, axes = self.frame(cp, grid, "CP")
            local = np.array([grid.real(2 + j, f"X{j + 1}", 0.0) for j in range(3)])
        finally:
            self._busy.discard(("grid", gid))
        point = np.asarray(origin + axes @ local, dtype=float)
        self._positions[gid] = point
        return point

    def displacement_axes(self, gid: int, card: Card, what: str) -> FloatArray:
        """Axes of the displacement system CD of grid ``gid`` (columns, basic)."""
        grid = self.grid(gid, card, what)
        return self.frame(grid.integer(5, "CD", 0), grid, "CD")[1]
