"""Read a Nastran bulk data deck (.bdf, .dat, .nas) into a :class:`~mountlab.model.System`.

Each rigid set (RBE2 with CM = 123456, chained RBE2 joined) that holds CONM2/CONM1 masses is a body
(:mod:`mountlab.io.nastran._bodies`); several masses on it are combined about their common CG
(parallel-axis theorem), and the first body's CG is the model's origin. Each CBUSH joins a grid of one
body's set to another body's or to ground (a grid fixed in 123456 by SPC/SPC1 or GRID PS, or a blank GB); its
spring location (S on the line GA-GB, or the OCID offset) is the mount's position and its element axes
(CID, or the X vector / G0 with the x axis GA to GB) are the mount's u, v, w. The excitation is the RLOAD1
(through DLOAD, if any) that case control selects, or the only one, with DAREA/FORCE/MOMENT on body
grids of one body; SPC on a body grid at its CG holds those dofs (``System.dofs``, ``Body.dofs``).

Nastran has no units: the caller states the consistent unit system. mountlab-written decks carry the
system's and the mounts' names in ``$ mountlab: ...`` comments; other decks get the CBUSH ids.
"""

from __future__ import annotations

import dataclasses
import re
from collections import defaultdict
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation, UnrestrainedError
from mountlab.io.nastran._bodies import DeckBody, deck_bodies, torque_rod
from mountlab.io.nastran._bodies import is_tag as _is_tag
from mountlab.io.nastran._cards import Card, Deck, components, read_deck
from mountlab.io.nastran._geometry import DEGENERATE, Geometry
from mountlab.io.nastran._loads import Loads
from mountlab.io.nastran._springs import PropertyReader
from mountlab.io.nastran._units import UnitSystem, unit_system
from mountlab.model import limits
from mountlab.model.body import Body
from mountlab.model.system import DOF_NAMES, GROUND, Mount, System, rod_mounts

__all__ = ["NASTRAN_SUFFIXES", "read_bdf"]

FloatArray = NDArray[np.float64]

NASTRAN_SUFFIXES = (".bdf", ".dat", ".nas")

_READ = {"GRID", "CORD2R", "CORD1R", "CONM2", "CONM1", "RBE2", "CBUSH", "PBUSH", "PBUSHT", "TABLED1"}
_READ |= {"SPC", "SPC1", "DAREA", "FORCE", "MOMENT", "RLOAD1", "DLOAD"}
# Solution control that does not change the system.
_IGNORED = {"PARAM", "EIGRL", "EIGR", "FREQ", "FREQ1", "FREQ2", "FREQ3", "FREQ4", "FREQ5", "MDLPRM", "DTI"}
_WHY = {
    "CELAS": "a scalar spring between two dofs; model the mount as a CBUSH",
    "CDAMP": "a scalar damper between two dofs; model the mount as a CBUSH",
    "CBUSH1D": "a one-dimensional bush; model the mount as a CBUSH",
    "PBUSH1D": "a nonlinear bush property",
    "PBUSH2D": "a nonlinear bush property",
    "CORD2C": "a cylindrical system; mountlab needs rectangular systems (CORD2R, CORD1R)",
    "CORD2S": "a spherical system; mountlab needs rectangular systems (CORD2R, CORD1R)",
    "CORD1C": "a cylindrical system; mountlab needs rectangular systems (CORD2R, CORD1R)",
    "CORD1S": "a spherical system; mountlab needs rectangular systems (CORD2R, CORD1R)",
    "RBE3": "an interpolation element, not a rigid set; join the body's grids with RBE2",
    "RBAR": "a rigid bar; join the body's grids with RBE2",
    "CMASS": "a scalar mass; give the body's mass as CONM2",
    "TABDMP1": "modal damping; mountlab's damping is in the mounts",
}
_FLEXIBLE: tuple[str, ...] = (
    "CQUAD",
    "CTRIA",
    "CHEXA",
    "CPENTA",
    "CTETRA",
    "CBAR",
    "CBEAM",
    "CROD",
    "CONROD",
    "CSHEAR",
)
_FLEXIBLE += ("PSHELL", "PSOLID", "PBAR", "PBEAM", "PROD", "MAT")
# A grid within this distance of the CG (relative to the body's size) counts as at the CG.
AT_CG = 1e-9


def _unsupported(card: Card) -> InputError:
    why = next((w for p, w in _WHY.items() if card.name.startswith(p)), None)
    if why is None and card.name.startswith(_FLEXIBLE):
        why = "part of a flexible structure; mountlab models rigid bodies on mounts"
    if why is None:
        why = "not a card mountlab reads"
    return card.error(
        f"cannot be represented: {why} (mountlab reads GRID, CORD2R/CORD1R, CONM2, CONM1, RBE2, CBUSH, "
        "PBUSH, PBUSHT, TABLED1, SPC/SPC1, DAREA/FORCE/MOMENT, RLOAD1, DLOAD)"
    )


def _case_control(deck: Deck) -> dict[str, tuple[str, str, int]]:
    found: dict[str, tuple[str, str, int]] = {}
    for text, file, line in deck.case_control:
        body = text.split("$", 1)[0]
        m = re.match(r"^\s*(TITLE|SPC|DLOAD)\s*=\s*(.*?)\s*$", body, re.IGNORECASE)
        if m:
            found.setdefault(m.group(1).upper(), (m.group(2), file, line))
    return found


def _selected(cc: dict[str, tuple[str, str, int]], key: str) -> int | None:
    entry = cc.get(key)
    if entry is None:
        return None
    text, file, line = entry
    if not text.strip().isdigit():
        raise InputError(f"{key} = {text!r}: give a set id (an integer)", SourceLocation(file, line, key))
    return int(text)


class _Builder:
    def __init__(self, deck: Deck, units: UnitSystem, ignore_rotational: bool) -> None:
        self.deck = deck
        self.units = units
        self.by_name: dict[str, list[Card]] = defaultdict(list)
        for card in deck.cards:
            if card.name in _IGNORED:
                continue
            if card.name not in _READ:
                raise _unsupported(card)
            self.by_name[card.name].append(card)
        self.cc = _case_control(deck)
        grids = self._unique("GRID")
        coords: dict[int, tuple[Card, int]] = {cid: (card, 0) for cid, card in self._unique("CORD2R").items()}
        for card in self.by_name["CORD1R"]:
            for slot in (0, 1):
                if card.text(4 * slot):
                    cid = card.integer(4 * slot, "CID")
                    if cid in coords:
                        raise card.error(f"coordinate system {cid} is defined twice", "CID")
                    coords[cid] = (card, slot)
        self.geometry = Geometry(grids, coords)
        self.springs = PropertyReader(
            self._unique("PBUSH"), self._unique("PBUSHT"), self._unique("TABLED1"), units, ignore_rotational
        )

    def _unique(self, name: str) -> dict[int, Card]:
        found: dict[int, Card] = {}
        for card in self.by_name[name]:
            ident = card.integer(0, "ID")
            if ident in found:
                other = found[ident]
                raise card.error(f"id {ident} is already used by the {name} at {other.file}:{other.line}")
            found[ident] = card
        return found

    def at(self, gid: int, card: Card, what: str) -> FloatArray:
        return self.geometry.position(gid, card, what)

    # -- constraints ---------------------------------------------------------------------------------
    def constraints(self) -> dict[int, tuple[str, Card]]:
        """{grid: (constrained components, the card that says so)} of the selected SPC set and GRID PS."""
        chosen = _selected(self.cc, "SPC")
        found: dict[int, tuple[str, Card]] = {}

        def add(gid: int, comps: str, card: Card) -> None:
            old = found.get(gid, ("", card))[0]
            found[gid] = ("".join(sorted(set(old) | set(comps))), card)

        for gid, grid in self.geometry.grids.items():
            comps = components(grid, 6, "PS")
            if comps:
                add(gid, comps, grid)
        for card in self.by_name["SPC"]:
            if chosen is not None and card.integer(0, "SID") != chosen:
                continue
            for slot in (0, 1):
                base = 1 + 3 * slot
                if card.text(base):
                    if card.real(base + 2, f"D{slot + 1}", 0.0) != 0:
                        raise card.error("enforced displacements are not supported; D must be 0", "D")
                    add(card.integer(base, f"G{slot + 1}"), components(card, base + 1, f"C{slot + 1}"), card)
        for card in self.by_name["SPC1"]:
            if chosen is not None and card.integer(0, "SID") != chosen:
                continue
            comps = components(card, 1, "C")
            texts = [t for t in card.fields[2:] if t]
            if len(texts) == 3 and texts[1].upper() == "THRU":
                first, last = card.integer(2, "G1"), card.integer(4, "G2")
                gids = [g for g in self.geometry.grids if first <= g <= last]
            else:
                gids = [card.integer(2 + i, f"G{i + 1}") for i, t in enumerate(card.fields[2:]) if t]
            for gid in gids:
                add(gid, comps, card)
        return found

    # -- the body ------------------------------------------------------------------------------------
    def rigid_sets(self) -> dict[int, int]:
        """{grid: representative} of the grids joined by RBE2."""
        parent: dict[int, int] = {}

        def find(g: int) -> int:
            parent.setdefault(g, g)
            while parent[g] != g:
                parent[g] = parent[parent[g]]
                g = parent[g]
            return g

        for card in self.by_name["RBE2"]:
            gn = card.integer(1, "GN")
            self.geometry.grid(gn, card, "GN")
            if components(card, 2, "CM") != "123456":
                raise card.error(
                    f"CM = {card.text(2)!r}: only a fully rigid RBE2 (CM = 123456) makes a rigid body"
                )
            members = []
            for i, text in enumerate(card.fields[3:], start=3):
                if not text:
                    continue
                if "." in text:  # ALPHA (or TREF), the real fields after the grids
                    if card.real(i, "ALPHA") != 0:
                        raise card.error("thermal expansion (ALPHA, TREF) is not supported", "ALPHA")
                    continue
                members.append(card.integer(i, f"GM{i - 2}"))
            for gm in members:
                self.geometry.grid(gm, card, "GM")
                parent[find(gm)] = find(gn)
        return {g: find(g) for g in list(parent)}

    def masses(self) -> list[tuple[float, FloatArray, FloatArray, Card]]:
        """(mass [kg], CG [deck length, basic], inertia about the CG [kg m^2, basic], card) per mass card."""
        u = self.units
        found = []
        for card in self.by_name["CONM2"]:
            gid = card.integer(1, "G")
            grid_at = self.at(gid, card, "G")
            cid = card.integer(2, "CID", 0)
            m = card.real(3, "M")
            offset = np.array([card.real(4 + j, f"X{j + 1}", 0.0) for j in range(3)])
            i11, i21, i22, i31, i32, i33 = (card.real(8 + j, n, 0.0) for j, n in enumerate(_CONM2_I))
            _check_mass(card, "M", m * u.mass)
            for name, value in zip(_CONM2_I, (i11, i21, i22, i31, i32, i33), strict=True):
                _check_inertia(card, name, value * u.inertia, diagonal=name[1] == name[2])
            # Remark 6 of CONM2: the off-diagonal terms enter the matrix with a minus sign (I21 = ∫x1 x2 dm).
            local = np.array([[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]])
            if cid == -1:
                cg, axes = offset, np.eye(3)
            else:
                axes = self.geometry.frame(cid, card, "CID")[1]
                cg = grid_at + axes @ offset
            found.append((m * u.mass, cg, axes @ local @ axes.T * u.inertia, card))
        for card in self.by_name["CONM1"]:
            found.append(self._conm1(card))
        return found

    def _conm1(self, card: Card) -> tuple[float, FloatArray, FloatArray, Card]:
        gid = card.integer(1, "G")
        grid_at = self.at(gid, card, "G")
        axes = self.geometry.frame(card.integer(2, "CID", 0), card, "CID")[1]
        local = np.zeros((6, 6))
        k = 0
        for i in range(6):
            for j in range(i + 1):  # M11, M21, M22, M31, ..., M66: the lower triangle by rows
                name = f"M{i + 1}{j + 1}"
                local[i, j] = local[j, i] = value = card.real(3 + k, name, 0.0)
                if i == j == 0:
                    _check_mass(card, name, value * self.units.mass)
                elif i >= 3 and j >= 3:
                    _check_inertia(card, name, value * self.units.inertia, diagonal=i == j)
                k += 1
        t = np.kron(np.eye(2), axes)
        mm = t @ local @ t.T  # about the grid, basic axes, deck units
        m = mm[0, 0]
        scale = max(abs(m), 1e-300)
        if np.max(np.abs(mm[:3, :3] - m * np.eye(3))) > 1e-9 * scale:
            raise card.error("the translational block is not m times the identity: not a rigid-body mass")
        cross = -mm[:3, 3:] / m if m else np.zeros((3, 3))  # [d]x, the CG offset's cross-product matrix
        if np.max(np.abs(cross + cross.T)) > 1e-9 * max(np.max(np.abs(cross)), 1e-300):
            raise card.error("the mass-inertia coupling block is not skew: not a rigid-body mass")
        d = np.array([cross[2, 1], cross[0, 2], cross[1, 0]])
        inertia = mm[3:, 3:] + m * (cross @ cross)
        return m * self.units.mass, grid_at + d, inertia * self.units.inertia, card

    def bodies(self, sets: dict[int, int]) -> list[DeckBody]:
        file = self.deck.files[0] if self.deck.files else None
        cards = self.by_name
        return deck_bodies(self.masses(), sets, (cards["RBE2"], cards["CBUSH"]), self.units.length, file)

    # -- mounts --------------------------------------------------------------------------------------
    def mounts(
        self, bodies: list[DeckBody], fixed: dict[int, tuple[str, Card]], origin: FloatArray
    ) -> tuple[Mount, ...]:
        """The CBUSHes as mounts (positions relative to ``origin``, the first body's CG); with several
        bodies each names the bodies it joins (``connects``), GA's first."""
        mounts = []
        names: dict[str, Card] = {}
        owner = {g: k for k, b in enumerate(bodies) for g in b.members}
        for card in self.by_name["CBUSH"]:
            mount = self._mount(card, owner, fixed, origin, [b.name for b in bodies])
            if mount.name in names:
                raise card.error(f"mount name {mount.name!r} is used twice")
            names[mount.name] = card
            mounts.append(mount)
        if not mounts:
            raise InputError(
                "the deck has no CBUSH: a mounting system needs mounts",
                SourceLocation(self.deck.files[0] if self.deck.files else None),
            )
        return tuple(mounts)

    def _ground(self, gid: int | None, card: Card, what: str, fixed: dict[int, tuple[str, Card]]) -> bool:
        if gid is None:
            return True
        self.geometry.grid(gid, card, what)
        comps = fixed.get(gid, ("", card))[0]
        if comps == "123456":
            return True
        if comps:
            raise card.error(
                f"grid {gid} is fixed in components {comps} only; the base of a mount is fixed: SPC 123456",
                what,
            )
        return False

    def _mount(
        self,
        card: Card,
        owner: dict[int, int],
        fixed: dict[int, tuple[str, Card]],
        cg: FloatArray,
        body_names: list[str],
    ) -> Mount:
        ga = card.integer(2, "GA")
        gb = card.optional_integer(3, "GB")
        a, b = owner.get(ga), None if gb is None else owner.get(gb)
        ga_ground = self._ground(ga, card, "GA", fixed)
        gb_ground = self._ground(gb, card, "GB", fixed)
        grounded = (a is not None and gb_ground) or (b is not None and ga_ground)
        if not (grounded or (a is not None and b is not None and a != b)):
            side = (
                "both on one body"
                if a is not None and a == b
                else "not between two bodies or a body and ground"
            )
            raise card.error(
                f"joins grids {ga} and {gb if gb is not None else '(blank)'}, {side}: each CBUSH must join a "
                "grid of a body's rigid set (RBE2 with the CONM2) to another body's or to a grid fixed by "
                "SPC 123456 (or a blank GB); other grids would make a flexible structure"
            )
        pa = self.at(ga, card, "GA")
        pb = None if gb is None else self.at(gb, card, "GB")
        size = max(float(np.linalg.norm(pa)), 1.0)
        length = 0.0 if pb is None else float(np.linalg.norm(pb - pa))
        axes = self._axes(card, ga, pa, pb, length > DEGENERATE * size)
        ocid = card.integer(9, "OCID", -1)
        if ocid == -1:
            s = card.real(8, "S", 0.5)
            if not 0.0 <= s <= 1.0:
                raise card.error(f"S = {s:g} must lie in [0, 1]", "S")
            where = pa if pb is None else pa + s * (pb - pa)
        else:
            offset = np.array([card.real(10 + j, f"S{j + 1}", 0.0) for j in range(3)])
            where = pa + self.geometry.frame(ocid, card, "OCID")[1] @ offset
        position = (where - cg) * self.units.length
        if np.max(np.abs(position)) > limits.MAX_POSITION:
            raise card.error(f"the spring lies {np.max(np.abs(position)):g} m from the CG; check --units")
        elements = self.springs.elements(card.integer(1, "PID"), card)
        name = next(
            (
                c.split(":", 1)[1].strip()[len("mount") :].strip()
                for c in card.comments
                if _is_tag(c, "mount")
            ),
            card.text(0),
        )
        connects = None
        if len(body_names) > 1:
            first = a if a is not None else b
            assert first is not None
            second = GROUND if grounded else body_names[b if first == a and b is not None else first]
            connects = (body_names[first], second)
        return Mount(name, position, axes, elements, connects=connects)

    def _axes(
        self, card: Card, ga: int, pa: FloatArray, pb: FloatArray | None, has_length: bool
    ) -> FloatArray:
        cid = card.optional_integer(7, "CID")
        if cid is not None:
            return self.geometry.frame(cid, card, "CID")[1]
        if pb is None or not has_length:
            raise card.error(
                "GA and GB coincide (or GB is blank) and CID is blank: give CID for the element axes", "CID"
            )
        x = (pb - pa) / np.linalg.norm(pb - pa)
        first = card.text(4)
        if not first:
            raise card.error("give an orientation vector (X1, X2, X3 or G0) or CID", "X1")
        if re.fullmatch(r"[+-]?\d+", first):
            v = self.at(card.integer(4, "G0"), card, "G0") - pa
        else:
            local = np.array([card.real(4 + j, f"X{j + 1}", 0.0) for j in range(3)])
            v = self.geometry.displacement_axes(ga, card, "GA") @ local
        z = np.cross(x, v)
        norm = float(np.linalg.norm(z))
        if not norm > DEGENERATE * max(float(np.linalg.norm(v)), 1e-300):
            raise card.error("the orientation vector is parallel to GA-GB; it must define the xy plane", "X1")
        z = z / norm
        return np.column_stack([x, np.cross(z, x), z])

    # -- held dofs -----------------------------------------------------------------------------------
    def dofs(self, body: DeckBody, fixed: dict[int, tuple[str, Card]]) -> tuple[str, ...]:
        """The body's kept dofs: SPC on a grid at its CG in basic axes holds the others; a torque rod's
        spin (SPC 4 at its CG, in the rod's axes) is no dof of the rod."""
        held = ""
        cg = body.cg
        for gid, (comps, card) in fixed.items():
            if gid not in body.members:
                continue
            at = self.at(gid, card, "G")
            grid = self.geometry.grids[gid]
            far = np.linalg.norm(at - cg) > AT_CG * max(float(np.linalg.norm(cg)), 1.0)
            if body.rod:
                if far or comps != "4":
                    raise card.error(
                        f"constrains grid {gid} of torque rod {body.name} in {comps}; a rod's grids are held "
                        "only at its CG in component 4 (its spin, in the rod's axes)"
                    )
                continue
            if far or grid.integer(5, "CD", 0):
                raise card.error(
                    f"constrains grid {gid} of the body, which is not at the CG in basic axes; mountlab "
                    "holds body dofs at the CG only (put the SPC on a grid at the CG)"
                )
            held += comps
        return tuple(d for i, d in enumerate(DOF_NAMES) if str(i + 1) not in held)


_CONM2_I = ("I11", "I21", "I22", "I31", "I32", "I33")


def _check_mass(card: Card, name: str, mass_kg: float) -> None:
    """One mass card's mass against the system file's bound (the body's total is checked in ``body``)."""
    if not 0.0 <= mass_kg <= limits.MAX_MASS:
        raise card.error(
            f"the mass is {mass_kg:g} kg; give a mass of 0 to {limits.MAX_MASS:g} kg, as a system file "
            "(check --units)",
            name,
        )


def _check_inertia(card: Card, name: str, inertia: float, *, diagonal: bool) -> None:
    """One moment (``diagonal``) or product of inertia [kg m^2] against the system file's bounds."""
    if not abs(inertia) <= limits.MAX_INERTIA or (diagonal and inertia < 0):
        kind = "moment" if diagonal else "product"
        bound = f"0 to {limits.MAX_INERTIA:g}" if diagonal else f"at most {limits.MAX_INERTIA:g} in magnitude"
        raise card.error(
            f"the {kind} of inertia is {inertia:g} kg m^2; give {bound} kg m^2, as a system file (check --units)",
            name,
        )


def read_bdf(
    path: str | Path,
    *,
    units: str | None,
    allow_outside: bool = False,
    ignore_rotational: bool = False,
) -> System:
    """Read a Nastran bulk data deck into a :class:`~mountlab.model.System` (SI inside).

    Parameters
    ----------
    path : path
        The deck (.bdf, .dat or .nas); INCLUDE files relative to it, inside its folder tree unless
        ``allow_outside``.
    units : str
        The deck's consistent unit system (see :data:`~mountlab.io.nastran.UNIT_SYSTEMS`); required.
    ignore_rotational : bool
        Drop CBUSH rotational rates (K4-K6, B4-B6, GE4-GE6) with a warning instead of refusing them.

    Raises
    ------
    InputError
        Naming the file, the line, the card and its id.
    """
    system_units = unit_system(units)
    shown = str(path)
    deck = read_deck(path, allow_outside=allow_outside, shown=shown)
    builder = _Builder(deck, system_units, ignore_rotational)
    fixed = builder.constraints()
    sets = builder.rigid_sets()
    found = builder.bodies(sets)
    origin = found[0].cg  # the model's frame: the first body's CG
    mounts = builder.mounts(found, fixed, origin)
    loads = Loads(builder.by_name, builder.geometry, builder.springs.tables, system_units)
    owner = {g: k for k, b in enumerate(found) for g in b.members}
    rod_bodies = frozenset(k for k, b in enumerate(found) if b.rod)
    excitation, loaded = loads.excitation(
        _selected(builder.cc, "DLOAD"), owner, [b.cg for b in found], rod_bodies
    )
    if len(found) > 1:
        excitation = dataclasses.replace(excitation, body=found[loaded].name)
    bodies, rods = [], []
    for item in found:
        cg = (item.cg - origin) * system_units.length
        dofs = builder.dofs(item, fixed)
        if not dofs:
            raise InputError(
                f"the SPCs hold every dof of body {item.name}; leave at least one free", SourceLocation(shown)
            )
        if item.rod:
            rods.append(torque_rod(item, cg, mounts))
            bodies.append(rods[-1].body())
        else:
            bodies.append(Body(mass=item.mass, inertia=item.inertia, name=item.name, cg=cg, dofs=dofs))
    # A rod's bushings as the rod model makes them (its axes, from its ends) in the deck's places.
    rebuilt = {m.name: m for rod in rods for m in rod_mounts(rod)}
    mounts = tuple(rebuilt.get(m.name, m) for m in mounts)
    dofs = bodies[0].dofs
    tagged = [c for card in deck.cards for c in card.comments if _is_tag(c, "name")]
    title = builder.cc.get("TITLE", ("",))[0]
    name = tagged[0].split(":", 1)[1].strip()[len("name") :].strip() if tagged else title or Path(path).stem
    system = System(
        body=dataclasses.replace(bodies[0], dofs=DOF_NAMES),
        other_bodies=tuple(bodies[1:]),
        mounts=mounts,
        excitation=excitation,
        name=name,
        source=shown,
        dofs=dofs,
        input_files=tuple(deck.files),
        torque_rods=tuple(rods),
    )
    from mountlab.assembly._checks import free_motions

    free = free_motions(system)
    if free:
        raise UnrestrainedError(
            "the mounts leave the body free or nearly free to move: "
            + "; ".join(f"motion {m}" for m in free)
            + ". Give the CBUSHes stiffness in that direction (or add one)",
            SourceLocation(shown),
        )
    return system
