"""Report parts for a system of several bodies: the bodies table, static rows and mode tables per body, and
the coupling of each body (on its own mounts, and the system's modes seen from it).

Each cell is tied to the ``--json`` document of the CLI command that prints it (``static``, ``modes``,
``coupling``), as in the one-body sections; nothing here computes an analysis.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mountlab.report._html import esc, num, plain, table, text_cell
from mountlab.report._page import Section

__all__ = [
    "bodies_document",
    "bodies_table",
    "coupling_bodies_section",
    "first_body_note",
    "mode_tables_by_body",
    "static_bodies_table",
]

DOFS = ("x", "y", "z", "rx", "ry", "rz")
DOF_UNITS = {"x": "mm", "y": "mm", "z": "mm", "rx": "mrad", "ry": "mrad", "rz": "mrad"}


def first_body_note(system: Any, what: str) -> str:
    """The note of a section that shows the first body only."""
    return (
        f"<p class=\"note\">Several bodies: {esc(what)} the first body's ({esc(system.body.name)}); every body's "
        "is in the command's --json (<code>bodies</code>) and in its --csv (columns BODY.DOF).</p>"
    )


def bodies_document(system: Any) -> list[dict[str, Any]]:
    """Every body's name, mass, inertia and CG (SI), for the page's ``system`` document."""
    rods = {rod.name for rod in system.torque_rods}
    return [
        {
            "name": b.name,
            "mass_kg": float(b.mass),
            "inertia_kg_m2": np.asarray(b.inertia).tolist(),
            "cg_m": np.asarray(b.cg).tolist(),
            "torque_rod": b.name in rods,
        }
        for b in system.bodies
    ]


def bodies_table(doc: dict[str, Any]) -> str:
    """One row per body: mass, inertia tensor, CG [mm]."""
    rows = []
    for i, b in enumerate(doc["bodies"]):
        rows.append(
            [plain(b["name"] + (" (torque rod)" if b["torque_rod"] else ""))]
            + [num(doc, "system", f"bodies/{i}/mass_kg")]
            + [
                num(doc, "system", f"bodies/{i}/inertia_kg_m2/{r}/{c}")
                for r, c in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
            ]
            + [num(doc, "system", f"bodies/{i}/cg_m/{a}", scale=1e3, fmt=".1f") for a in range(3)]
        )
    return table(
        [
            "body",
            "mass [kg]",
            "Ixx",
            "Iyy",
            "Izz",
            "Ixy",
            "Ixz",
            "Iyz",
            "CG x [mm]",
            "CG y [mm]",
            "CG z [mm]",
        ],
        rows,
        caption="inertia tensor about each body's CG [kg m²] (a torque rod's about its u, v, w)",
    )


def static_bodies_table(doc: dict[str, Any], key: str) -> str:
    """The static displacement of every body's CG (``static --json``'s ``bodies``)."""
    rows = [
        [plain(name)] + [num(doc, key, f"bodies/{name}/{d}", scale=1e3, fmt=".4g") for d in DOFS]
        for name in doc["bodies"]
    ]
    return table(
        ["body", *(f"{d} [{DOF_UNITS[d]}]" for d in DOFS)],
        rows,
        caption="static displacement of each body's CG under the file's excitation",
    )


def mode_tables_by_body(doc: dict[str, Any], key: str, method: str) -> str:
    """Per body: its share of each mode and its dofs' KE, as % of the mode's total body kinetic energy."""
    names = list(doc["modes"][0]["body_share"]) if doc["modes"] else []
    parts = []
    for name in names:
        rows = []
        for r in range(len(doc["modes"])):
            base = f"modes/{r}"
            rows.append(
                [
                    plain(r + 1, numeric=True),
                    num(doc, key, f"{base}/frequency_hz", fmt=".3f"),
                    text_cell(doc, key, f"{base}/dominant"),
                    num(doc, key, f"{base}/body_share/{name}", scale=100.0, fmt=".1f"),
                ]
                + [
                    num(doc, key, f"{base}/ke_fraction_bodies/{name}/{d}", scale=100.0, fmt=".1f")
                    for d in DOFS
                ]
            )
        parts.append(
            f"<h4>{esc(name)}</h4>"
            + table(
                ["mode", "f [Hz]", "dominant", f"{name} share %", *(f"KE {d} %" for d in DOFS)],
                rows,
                caption=f"{method} modes: {name}'s share and its dofs' KE, % of the mode's body kinetic energy",
            )
        )
    return "<h3>Kinetic energy per body</h3>" + "".join(parts)


def _modal_rows(cd: dict[str, Any], key: str, base: str, count: int, share: bool) -> list[list[str]]:
    rows = []
    for r in range(count):
        path = f"{base}/modes/{r}"
        row = [
            plain(r + 1, numeric=True),
            num(cd, key, f"{path}/frequency_hz", fmt=".3f"),
            text_cell(cd, key, f"{path}/kind"),
        ]
        if share:
            row.append(num(cd, key, f"{path}/body_share", scale=100.0, fmt=".1f"))
        row += [num(cd, key, f"{path}/ke_fraction/{d}", scale=100.0, fmt=".1f") for d in DOFS]
        row.append(num(cd, key, f"{path}/tra_alignment", fmt=".4f"))
        rows.append(row)
    return rows


def _one_body(entry: Any, cd: dict[str, Any], key: str) -> str:
    name = entry.body
    root = f"bodies/{name}"
    parts = [f"<h3>{esc(name)}</h3>"]
    parts.append(
        table(
            ["", "x", "y", "z", "note"],
            [
                [plain("TRA direction")]
                + [num(cd, key, f"{root}/tra/direction/{a}", fmt=".4f") for a in range(3)]
                + [plain(f"through the CG of {name}")],
                [plain("elastic centre [mm]")]
                + [
                    num(cd, key, f"{root}/elastic_centre/position_m/{a}", scale=1e3, fmt=".2f")
                    for a in range(3)
                ]
                + [
                    plain(
                        f"from the CG of {name}; "
                        + ("exact" if entry.blocked.elastic_centre.exact else "least-squares best point")
                    )
                ],
            ],
            caption=f"{name} on its own mounts, the other bodies held fixed",
        )
    )
    blocked = entry.blocked
    blocks = [("real", blocked.real)] + (
        [("modal", blocked.modal)] if blocked.modal is not blocked.real else []
    )
    for sub, result in blocks:
        parts.append(
            table(
                ["mode", "f [Hz]", "kind", *(f"KE {d} %" for d in DOFS), "TRA alignment"],
                _modal_rows(cd, key, f"{root}/{sub}", len(result.natural_frequencies_hz), False),
                caption=f"{name} blocked, {result.method} modes: KE fractions and alignment with its TRA",
            )
        )
    check = blocked.decoupling
    parts.append(
        table(
            ["roll mode (blocked)", "roll purity %", "TRA decoupling", "off-TRA energy", "at f [Hz]"],
            [
                [
                    plain(blocked.modal.roll_mode + 1, numeric=True),
                    num(cd, key, f"{root}/modal/roll_purity", scale=100.0, fmt=".2f"),
                    plain("decoupled" if check.decoupled else "not decoupled"),
                    num(cd, key, f"{root}/decoupling/off_axis_energy", fmt=".3g"),
                    num(cd, key, f"{root}/decoupling/frequency_hz", fmt=".3f"),
                ]
            ],
        )
    )
    seen = entry.modal
    parts.append(
        table(
            ["mode", "f [Hz]", "kind", f"{name} share %", *(f"KE {d} %" for d in DOFS), "TRA alignment"],
            _modal_rows(cd, key, f"{root}/in_system/modal", len(seen.natural_frequencies_hz), True),
            caption=f"the system's {seen.method} modes seen from {name}: its share, KE within it, alignment "
            "with its TRA",
        )
    )
    parts.append(
        table(
            ["roll mode (system)", f"roll within {name} %", f"{name} share of it %"],
            [
                [
                    plain(seen.roll_mode + 1, numeric=True),
                    num(cd, key, f"{root}/in_system/modal/roll_purity", scale=100.0, fmt=".2f"),
                    num(cd, key, f"{root}/in_system/modal/roll_share", scale=100.0, fmt=".1f"),
                ]
            ],
        )
    )
    return "".join(parts)


def coupling_bodies_section(inputs: Any) -> Section:
    """Each body's coupling (a :class:`~mountlab.design._body_coupling.BodiesCoupling`)."""
    c = inputs.coupling
    cd = c.to_dict()
    key = "coupling"
    intro = (
        f'<p class="note">Several bodies: {esc(cd["blocked"])}. The torque roll axis is each body\'s own '
        "(its inertia and the file's torque). Torque rods are links and have no coupling of their own.</p>"
    )
    return Section(
        id="coupling",
        title="Coupling",
        body_html=intro + "".join(_one_body(entry, cd, key) for entry in c.bodies),
        data={key: cd},
        sources={key: ("coupling", inputs.file)},
    )
