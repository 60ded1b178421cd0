"""Ids of the grids, elements and sets of decks mountlab writes (and of the nodes of its UFF files)."""

from __future__ import annotations

CG_GRID = 1  # the (first) body's CG: CONM2, the RBE2's independent grid, the torque's DAREA
BODY_CG = 100  # + body index (1-based after the first, up to 899): that body's CG grid, CONM2, RBE2, CORD2R
EXCITATION_GRID = 2  # where the excitation force acts, when not at the CG
BODY_GRID = 1000  # + mount number (1-based): the mount's point on its first body
GROUND_GRID = 2000  # + mount number: the mount's base (fixed, or on its second body); UFF mount forces
POINT_GRID = 3000  # + point number: body points of a response (UFF files)
BODY_CG_GRID = 4000  # + body number (1-based, from 2): the CG of a body after the first (UFF files)
ELEMENT = 1000  # + mount number: CBUSH, PBUSH, PBUSHT and CORD2R
TABLE = 10000  # + 10 * mount number + 0-2 (k of u, v, w) or 3-5 (c of u, v, w)
RIGID = 1
SPC = 1
EIGRL = 10
FREQ = 20
RLOAD = 30
DAREA = 31
LOAD_TABLE = 32
MAX_BODIES = 900  # bodies a deck can hold (BODY_CG + index stays below BODY_GRID)


def cg_grid(body: int) -> int:
    """The CG grid (and CONM2, RBE2 and CORD2R id) of body ``body`` (0-based)."""
    return CG_GRID if body == 0 else BODY_CG + body
