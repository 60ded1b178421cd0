"""The bodies of a deck: each rigid set (RBE2 with CM = 123456, chained RBE2 joined) that holds CONM2/CONM1
masses is one body, its masses combined about their common CG (parallel-axis theorem).

Bodies are ordered by their first mass card. mountlab-written decks name them in ``$ mountlab: body NAME``
comments before the CONM2 (``$ mountlab: torque rod NAME`` for a torque rod, rebuilt as a
:class:`~mountlab.model.torque_rod.TorqueRod` from its mass and its two bushings ``NAME.1`` and ``NAME.2``);
other decks' bodies are ``body`` (one) or ``body1``, ``body2``, ... (several).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation
from mountlab.io.nastran._cards import Card
from mountlab.model import limits
from mountlab.model.elements import Element
from mountlab.model.system import GROUND, Mount
from mountlab.model.torque_rod import TorqueRod

__all__ = ["DeckBody", "deck_bodies", "is_tag", "torque_rod"]

FloatArray = NDArray[np.float64]
Mass = tuple[float, FloatArray, FloatArray, Card]  # (mass [kg], CG [deck length], inertia [kg m^2], card)

# A rod's inertia equal to m L²/12 within this relative difference is written back as "slender" (None).
SLENDER_TOLERANCE = 1e-12


def is_tag(comment: str, key: str) -> bool:
    """True for a ``$ mountlab: KEY ...`` comment."""
    head, sep, rest = comment.partition(":")
    return bool(sep) and head.strip().lower() == "mountlab" and rest.strip().lower().startswith(key)


def _tag(card: Card, key: str) -> str | None:
    for comment in card.comments:
        if is_tag(comment, key):
            return comment.split(":", 1)[1].strip()[len(key) :].strip()
    return None


@dataclass(frozen=True, eq=False)
class DeckBody:
    """One body of a deck (SI but for ``cg``, which is in deck length units in the basic system)."""

    name: str
    rod: bool
    mass: float
    cg: FloatArray
    inertia: FloatArray  # about the CG, basic axes [kg m^2]
    members: frozenset[int]
    card: Card  # its first mass card, for messages


def deck_bodies(
    masses: Sequence[Mass],
    sets: dict[int, int],
    cards: tuple[Sequence[Card], Sequence[Card]],
    length: float,
    file: str | None,
) -> list[DeckBody]:
    """The bodies of the mass cards ``masses`` on the rigid sets ``sets`` ({grid: representative});
    ``cards``: the deck's RBE2 and CBUSH cards (every rigid set needs a mass, every body a CBUSH)."""
    rbe2, cbush = cards
    if not masses:
        raise InputError(
            "the deck has no CONM2 or CONM1: mountlab needs the body's mass and inertia", SourceLocation(file)
        )
    groups: dict[int, list[Mass]] = defaultdict(list)
    for item in masses:
        gid = item[3].integer(1, "G")
        groups[sets.get(gid, gid)].append(item)
    roots = set(groups)
    stray = next((c for c in rbe2 if sets.get(c.integer(1, "GN")) not in roots), None)
    if stray is not None:
        raise stray.error(
            "forms a rigid set without mass (no CONM2 or CONM1 on it); each rigid set is a body and needs "
            "its mass: join it to a body's set or give it a CONM2"
        )
    several = len(groups) > 1
    touched = {c.optional_integer(i, n) for c in cbush for i, n in ((2, "GA"), (3, "GB"))}
    bodies = []
    for k, (root, items) in enumerate(groups.items()):
        card = items[0][3]
        members = frozenset({g for g, r in sets.items() if r == root} | {root})
        if several and not members & touched:
            listing = "; ".join(", ".join(c.label() for *_, c in group) for group in groups.values())
            raise card.error(
                f"the masses lie on {len(groups)} separate rigid sets ({listing}), and no CBUSH joins this "
                "one to another body or to ground: join it to a body with RBE2, or mount it with a CBUSH"
            )
        rod = next((n for _, _, _, c in items if (n := _tag(c, "torque rod")) is not None), None)
        tagged = next((n for _, _, _, c in items if (n := _tag(c, "body")) is not None), None)
        name = rod or tagged or (f"body{k + 1}" if several else "body")
        if "." in name:
            raise card.error(
                f"the body name {name!r} holds a '.', which a mount's connects reads as RECEIVER.NODE (and a "
                "rod's bushings are ROD.1, ROD.2); give a name such as 'subframe'"
            )
        mass, cg, inertia = _combined(items, length, "rod" if rod else "body")
        bodies.append(DeckBody(name, rod is not None, mass, cg, inertia, members, card))
    names = [b.name for b in bodies]
    for body in bodies:
        if not body.name or body.name == GROUND or names.count(body.name) > 1:
            why = "is the name of the base" if body.name == GROUND else "names two bodies (or is empty)"
            raise body.card.error(f"the body name {body.name!r} {why}; give each body its own name")
    return bodies


def _combined(items: Sequence[Mass], length: float, what: str) -> tuple[float, FloatArray, FloatArray]:
    """Total mass, CG (deck length) and inertia about it [kg m^2] of one body's masses, checked."""
    card = items[0][3]
    total = sum(m for m, *_ in items)
    if not limits.MIN_MASS <= total <= limits.MAX_MASS:
        raise card.error(
            f"the {what}'s mass {total:g} kg is outside [{limits.MIN_MASS:g}, {limits.MAX_MASS:g}] kg; check --units"
        )
    cg = np.asarray(sum(m * c for m, c, _, _ in items) / total, dtype=float)
    inertia = np.zeros((3, 3))
    for m, c, own, _ in items:
        d = (c - cg) * length
        inertia += own + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    principal = np.linalg.eigvalsh(inertia)
    if principal[-1] > limits.MAX_INERTIA:
        raise card.error(
            f"the {what}'s largest principal moment of inertia {principal[-1]:g} kg m^2 is beyond the bound "
            f"of {limits.MAX_INERTIA:g} kg m^2; check --units"
        )
    if not principal[0] > 0 or principal[0] < limits.MIN_INERTIA:
        raise card.error(
            f"the {what}'s inertia tensor is not positive definite (principal moments {principal} kg m^2); "
            "give I11, I22, I33 (and check the signs of I21, I31, I32)"
        )
    return total, cg, inertia


def torque_rod(body: DeckBody, cg: FloatArray, mounts: Sequence[Mount]) -> TorqueRod:
    """The torque rod of a ``torque rod`` body (CG ``cg`` in the model's frame [m]): its bushings are the
    mounts ``NAME.1`` and ``NAME.2`` from the rod to the bodies at its first and second end."""
    ends: list[FloatArray] = []
    others: list[str] = []
    bushings: list[tuple[Element, Element, Element]] = []
    for end in (1, 2):
        found = next((m for m in mounts if m.name == f"{body.name}.{end}"), None)
        if found is None or found.connects is None or found.connects[0] != body.name:
            raise body.card.error(
                f"torque rod {body.name!r} needs its bushing CBUSH {body.name}.{end} from the rod (GA) to a "
                "body or the ground (GB), tagged '$ mountlab: mount ...'"
            )
        ends.append(found.position)
        others.append(found.connects[1])
        bushings.append(found.elements)
    j = float(np.trace(body.inertia) / 3.0)
    length = float(np.linalg.norm(ends[1] - ends[0]))
    if length == 0 or not np.allclose(body.inertia, j * np.eye(3), rtol=0, atol=1e-12 * j):
        raise body.card.error(
            f"torque rod {body.name!r}: a rod has distinct bushing ends and an isotropic stand-in inertia "
            "(as mountlab writes it)"
        )
    midpoint = 0.5 * (ends[0] + ends[1])
    if np.linalg.norm(cg - midpoint) > 1e-9 * length:
        raise body.card.error(f"torque rod {body.name!r}: the mass lies off the middle of its two bushings")
    slender = body.mass * length**2 / 12.0
    inertia = None if abs(j - slender) <= SLENDER_TOLERANCE * slender else j
    return TorqueRod(
        body.name, (others[0], others[1]), np.array(ends), body.mass, (bushings[0], bushings[1]), inertia
    )
