"""The excitation of a deck: RLOAD1 (through DLOAD) of DAREA, FORCE and MOMENT on the body's grids.

A constant TABLED1 (TC) scales a load; delays, phases, an imaginary part (TD) and enforced motion are
refused: mountlab's excitation is one real load, the same at every frequency. Forces at one grid keep
that grid as their point; forces at several grids are moved to the CG with their moments. With several
bodies every load must act on one body's grids, and moments are taken about that body's CG.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
from numpy.typing import NDArray

from mountlab.io.nastran._cards import Card, components, real_value
from mountlab.io.nastran._geometry import Geometry
from mountlab.io.nastran._units import UnitSystem
from mountlab.model.system import Excitation

__all__ = ["Loads"]

FloatArray = NDArray[np.float64]


class Loads:
    """Reads the load cards of one deck (deck units in, SI out)."""

    def __init__(
        self, by_name: dict[str, list[Card]], geometry: Geometry, tables: dict[int, Card], units: UnitSystem
    ) -> None:
        self.by_name = by_name
        self.geometry = geometry
        self.tables = tables
        self.units = units

    def _unique(self, name: str) -> dict[int, Card]:
        found: dict[int, Card] = {}
        for card in self.by_name[name]:
            ident = card.integer(0, "SID")
            if ident in found:
                raise card.error(f"set {ident} is defined twice")
            found[ident] = card
        return found

    def at(self, gid: int, card: Card, what: str) -> FloatArray:
        return self.geometry.position(gid, card, what)

    def excitation(
        self,
        chosen: int | None,
        bodies: dict[int, int],
        cgs: list[FloatArray],
        rods: frozenset[int] = frozenset(),
    ) -> tuple[Excitation, int]:
        """The excitation of DLOAD/RLOAD1 set ``chosen`` (None: the only one; none: no excitation) and the
        index of the loaded body (``bodies``: grid to body index; ``cgs``: each body's CG, basic; ``rods``:
        the indices of the torque rods, which cannot be loaded)."""
        dloads = self._unique("DLOAD")
        rloads: dict[int, list[Card]] = defaultdict(list)
        for card in self.by_name["RLOAD1"]:
            rloads[card.integer(0, "SID")].append(card)
        if chosen is None:
            candidates = set(dloads) or set(rloads)
            if not candidates:
                return Excitation(), 0
            if len(candidates) > 1:
                card = (list(dloads.values()) or [c for cs in rloads.values() for c in cs])[1]
                raise card.error(
                    "the deck has several load sets and no case control DLOAD = n to choose one; keep one"
                )
            chosen = candidates.pop()
        terms: list[tuple[float, Card]] = []
        if chosen in dloads:
            card = dloads[chosen]
            scale = card.real(1, "S")
            for i in range(2, len(card.fields) - 1, 2):
                if card.text(i):
                    sid = card.integer(i + 1, f"L{i // 2}")
                    terms += [(scale * card.real(i, f"S{i // 2}"), r) for r in rloads.get(sid, [])]
        else:
            terms = [(1.0, r) for r in rloads.get(chosen, [])]
        force, moment = np.zeros(3), np.zeros(3)
        points: list[FloatArray] = []
        loaded: dict[int, Card] = {}
        for scale, rload in terms:
            factor = scale * self._rload_factor(rload)
            f, m, p = self._loads(rload.integer(1, "EXCITEID"), rload, bodies, loaded)
            force, moment = force + factor * f, moment + factor * m
            points += p
        if len(loaded) > 1:
            card = list(loaded.values())[1]
            raise card.error(
                f"loads act on {len(loaded)} bodies; mountlab's excitation acts on one body: keep the loads "
                "of one"
            )
        index = next(iter(loaded), 0)
        if index in rods:
            raise loaded[index].error(
                "loads a torque rod, a link whose spin about its own axis is no coordinate; load a body the rod "
                "joins instead"
            )
        cg = cgs[index]
        moment = moment - np.cross(cg, force)  # about the loaded body's CG
        length = self.units.length
        if len({tuple(p) for p in points}) == 1 and np.any(force):
            point = points[0]
            moment = moment - np.cross(point - cg, force)
            excitation = Excitation(
                torque=moment * self.units.moment, force=force * self.units.force, point=(point - cg) * length
            )
            return excitation, index
        return Excitation(torque=moment * self.units.moment, force=force * self.units.force), index

    def _rload_factor(self, card: Card) -> float:
        for index, what in ((2, "DELAY"), (3, "DPHASE")):
            text = card.text(index)
            if text and (real_value(text) or 0.0) == 0.0 and text.strip("+-0.") == "":
                continue
            if text:
                raise card.error(f"{what} is not supported; leave it blank", what)
        kind = card.text(6).upper()
        if kind not in ("", "0", "L", "LO", "LOA", "LOAD"):
            raise card.error(f"TYPE {kind!r}: only applied loads (TYPE 0, LOAD) are supported", "TYPE")
        tc, td = card.integer(4, "TC", 0), card.integer(5, "TD", 0)
        if td and np.any(self._constant(td, card, "TD")):
            raise card.error("an imaginary part (TD) is not supported; leave TD blank", "TD")
        if not tc:
            return 0.0
        return float(self._constant(tc, card, "TC"))

    def _constant(self, tid: int, owner: Card, what: str) -> float:
        table = self.tables.get(tid)
        if table is None:
            raise owner.error(f"table {tid} is not defined (no TABLED1 {tid})", what)
        ys = [
            table.real(i + 1, "y")
            for i in range(8, len(table.fields) - 1, 2)
            if table.text(i) and table.text(i).upper() != "ENDT"
        ]
        if not ys or max(ys) != min(ys):
            raise owner.error(
                f"TABLED1 {tid} varies with frequency; mountlab's excitation is the same at every "
                "frequency: use a constant table",
                what,
            )
        return ys[0]

    def _loads(
        self, sid: int, owner: Card, bodies: dict[int, int], loaded: dict[int, Card]
    ) -> tuple[FloatArray, FloatArray, list[FloatArray]]:
        """Total force, total moment about the basic origin and the force points of load set ``sid`` (deck
        units); ``loaded`` collects the bodies loaded, with a card of each."""
        force, moment = np.zeros(3), np.zeros(3)
        points: list[FloatArray] = []
        found = False

        def apply(gid: int, card: Card, vector: FloatArray, is_moment: bool) -> None:
            nonlocal force, moment
            if gid not in bodies:
                raise card.error(f"grid {gid} is not on the body; loads must act on the body's grids")
            loaded.setdefault(bodies[gid], card)
            at = self.at(gid, card, "G")
            if is_moment:
                moment = moment + vector
            elif np.any(vector):
                force = force + vector
                moment = moment + np.cross(at, vector)
                points.append(at)

        for card in self.by_name["DAREA"]:
            if card.integer(0, "SID") != sid:
                continue
            found = True
            for slot in (0, 1):
                base = 1 + 3 * slot
                if not card.text(base):
                    continue
                gid = card.integer(base, "P")
                axes = self.geometry.displacement_axes(gid, card, "P")
                amount = card.real(base + 2, "A")
                for comp in components(card, base + 1, "C"):
                    c = int(comp) - 1
                    apply(gid, card, axes[:, c % 3] * amount, c >= 3)
        for name in ("FORCE", "MOMENT"):
            for card in self.by_name[name]:
                if card.integer(0, "SID") != sid:
                    continue
                found = True
                axes = self.geometry.frame(card.integer(2, "CID", 0), card, "CID")[1]
                n = np.array([card.real(4 + j, f"N{j + 1}", 0.0) for j in range(3)])
                apply(card.integer(1, "G"), card, axes @ n * card.real(3, "F"), name == "MOMENT")
        if not found:
            raise owner.error(f"load set {sid} has no DAREA, FORCE or MOMENT", "EXCITEID")
        return force, moment, points
