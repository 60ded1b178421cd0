"""Sections on the system itself: header, system (body, mounts, axes, 3-D view), static response, coupling.

Each function takes result objects (a :class:`~mountlab.report._collect.ReportInputs` or its parts) and
returns a :class:`~mountlab.report._page.Section`; none computes an analysis.
"""

from __future__ import annotations

import platform
from datetime import UTC, datetime
from importlib import metadata
from typing import Any

import numpy as np

from mountlab.report._bodies_sections import (
    bodies_document,
    bodies_table,
    coupling_bodies_section,
    static_bodies_table,
)
from mountlab.report._geometry import system_view
from mountlab.report._html import esc, figure, num, plain, table, text_cell
from mountlab.report._page import Section

__all__ = ["coupling_section", "header_section", "static_section", "system_document", "system_section"]

DOFS = ("x", "y", "z", "rx", "ry", "rz")
# Display scale and unit of each dof: mm and mrad.
DOF_UNITS = {"x": "mm", "y": "mm", "z": "mm", "rx": "mrad", "ry": "mrad", "rz": "mrad"}
VERSIONED = ("mountlab", "numpy", "scipy", "pint", "pydantic", "plotly", "jinja2")


def _version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def header_section(inputs: Any, argv: tuple[str, ...] = ()) -> Section:
    """System name, file and its SHA-256, versions, date, the methods used, and any notes."""
    system = inputs.system
    methods = {
        "modes": ", ".join(inputs.modes) or "none",
        "frequency response": ", ".join(inputs.frf) or "none",
        "impulse response": inputs.impulse.method if inputs.impulse is not None else "none",
    }
    if inputs.transient is not None:
        methods["transient"] = inputs.transient.method
    facts = [
        ("system", system.name or "(unnamed)"),
        ("file", inputs.file or "(built in Python)"),
        ("SHA-256", inputs.sha256 or "-"),
        ("date", datetime.now(UTC).strftime("%Y-%m-%d %H:%M:%S UTC")),
        (
            "versions",
            ", ".join(f"{n} {_version(n)}" for n in VERSIONED) + f", Python {platform.python_version()}",
        ),
        *((f"methods: {k}", v) for k, v in methods.items()),
    ]
    if argv:
        facts.append(("command", " ".join(argv)))
    body = '<dl class="facts">' + "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>" for k, v in facts) + "</dl>"
    if inputs.notes:
        body += '<ul class="note">' + "".join(f"<li>{esc(n)}</li>" for n in inputs.notes) + "</ul>"
    return Section(id="header", title="Report", body_html=body)


def system_document(system: Any) -> dict[str, Any]:
    """The system's inputs as shown (SI): body (every body for several), and per mount position, local
    axes, the bodies it joins and static rates."""
    several = {"bodies": bodies_document(system)} if system.n_bodies > 1 else {}
    return several | {
        "name": system.name,
        "mass_kg": float(system.body.mass),
        "inertia_kg_m2": np.asarray(system.body.inertia).tolist(),
        "mounts": [
            {
                "name": m.name,
                "connects": list(m.connects or (system.body.name, "ground")),
                "position_m": np.asarray(m.position).tolist(),
                "axes": np.asarray(m.rotation).T.tolist(),
                "elements": [
                    {
                        "kind": e.kind,
                        "describe": e.describe(),
                        "static_rate_n_per_m": float(np.real(e.dynamic_stiffness(np.array([0.0])))[0]),
                    }
                    for e in m.elements
                ],
            }
            for m in system.mounts
        ],
    }


def system_section(inputs: Any) -> Section:
    """Body mass and inertia, mounts table, TRA, elastic centre and principal elastic axes, 3-D view."""
    system, c = inputs.system, inputs.coupling
    doc = system_document(system)
    several = system.n_bodies > 1
    # For several bodies the axes shown are the first body's, on its own mounts (others held fixed).
    first = None if c is None else (c.bodies[0].blocked if several else c)
    root = f"bodies/{system.body.name}/" if several else ""
    parts = [
        "<h3>Body</h3>",
        table(
            ["mass [kg]", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"],
            [
                [
                    num(doc, "system", "mass_kg"),
                    *(
                        num(doc, "system", f"inertia_kg_m2/{i}/{j}")
                        for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
                    ),
                ]
            ],
            caption="inertia tensor about the CG [kg m²]",
        ),
        "<h3>Mounts</h3>",
    ]
    if several:
        parts[:2] = ["<h3>Bodies</h3>", bodies_table(doc)]
    rows = []
    for i, m in enumerate(doc["mounts"]):
        cells = [plain(m["name"])] + ([plain(" – ".join(m["connects"]))] if several else [])
        cells += [num(doc, "system", f"mounts/{i}/position_m/{a}", scale=1e3, fmt=".1f") for a in range(3)]
        cells += [
            plain(", ".join(f"{v:.3f}" for v in m["axes"][2]), numeric=True),  # w axis in global
        ]
        for a in range(3):
            cells.append(plain(m["elements"][a]["describe"]))
            cells.append(
                num(doc, "system", f"mounts/{i}/elements/{a}/static_rate_n_per_m", scale=1e-3, fmt=".4g")
            )
        rows.append(cells)
    headers = ["mount", *(["connects"] if several else []), "x [mm]", "y [mm]", "z [mm]", "w axis (global)"]
    for axis in "uvw":
        headers += [f"{axis} element", f"{axis} static rate [N/mm]"]
    parts.append(table(headers, rows))
    sources: dict[str, tuple[str, ...]] = {}
    data: dict[str, Any] = {"system": doc}
    figures = []
    if c is not None and first is not None:
        cd = c.to_dict()
        data["coupling"] = cd
        sources["coupling"] = ("coupling", inputs.file)
        parts.append("<h3>Torque roll axis, elastic centre and principal elastic axes</h3>")
        if several:
            parts.append(
                f'<p class="note">Of the first body, {esc(system.body.name)}, on its own mounts with the other '
                "bodies held fixed; positions from its CG. The coupling section gives every body's.</p>"
            )
        parts.append(
            table(
                ["", "x", "y", "z", "note"],
                [
                    [
                        plain("TRA direction"),
                        *(num(cd, "coupling", f"{root}tra/direction/{a}", fmt=".4f") for a in range(3)),
                        plain("through the CG"),
                    ],
                    [
                        plain("elastic centre [mm]"),
                        *(
                            num(cd, "coupling", f"{root}elastic_centre/position_m/{a}", scale=1e3, fmt=".2f")
                            for a in range(3)
                        ),
                        plain("exact" if first.elastic_centre.exact else "least-squares best point"),
                    ],
                    *(
                        [
                            plain(f"elastic axis {k + 1}"),
                            *(
                                num(cd, "coupling", f"{root}elastic_centre/principal_axes/{k}/{a}", fmt=".4f")
                                for a in range(3)
                            ),
                            plain("through the elastic centre"),
                        ]
                        for k in range(len(first.elastic_centre.principal_axes.T))
                    ),
                ],
            )
        )
        parts.append(
            table(
                ["TRA angle to x [deg]", "EC distance to TRA [mm]", "coupling at EC", "coupling at CG"],
                [
                    [
                        num(
                            cd,
                            "coupling",
                            f"{root}tra/angle_to_x_rad",
                            scale=float(np.degrees(1.0)),
                            fmt=".2f",
                        ),
                        num(cd, "coupling", f"{root}elastic_centre/distance_to_tra_m", scale=1e3, fmt=".2f"),
                        num(cd, "coupling", f"{root}elastic_centre/coupling", fmt=".3g"),
                        num(cd, "coupling", f"{root}elastic_centre/coupling_at_cg", fmt=".3g"),
                    ]
                ],
            )
        )
    view = figure(system_view(system, first), "fig-system", height_px=640)
    figures.append(view)
    parts.append(
        '<h3>3-D view</h3><p class="note">Drag to rotate, scroll to zoom. The body is drawn as its inertia '
        "ellipsoid (the uniform solid ellipsoid with its mass and principal moments); mount axes u, v, w in "
        "red, green, blue; lengths in mm.</p>" + view.html()
    )
    return Section(
        id="system",
        title="System",
        body_html="".join(parts),
        figures=tuple(figures),
        data=data,
        sources=sources,
    )


def static_section(inputs: Any) -> Section:
    """Static response to the file's excitation: body displacement and mount deflections and forces."""
    if inputs.static is None:
        return Section(
            id="static", title="Static response", body_html="<p>No excitation: no static response.</p>"
        )
    doc = inputs.static.to_dict()
    key = "static"
    body = table(
        [f"{d} [{DOF_UNITS[d]}]" for d in DOFS],
        [[num(doc, key, f"displacement/{d}", scale=1e3, fmt=".4g") for d in DOFS]],
        caption="static body displacement at the CG under the file's excitation",
    )
    rows = []
    for i in range(len(doc["mounts"])):
        rows.append(
            [text_cell(doc, key, f"mounts/{i}/name")]
            + [num(doc, key, f"mounts/{i}/deflection/{a}", scale=1e3, fmt=".4g") for a in "uvw"]
            + [num(doc, key, f"mounts/{i}/force/{a}", fmt=".4g") for a in "uvw"]
        )
    if "bodies" in doc:
        body = static_bodies_table(doc, key)
    body += table(
        ["mount", "d_u [mm]", "d_v [mm]", "d_w [mm]", "F_u [N]", "F_v [N]", "F_w [N]"],
        rows,
        caption="mount deflection and force along local u, v, w",
    )
    return Section(
        id="static",
        title="Static response",
        body_html=body,
        data={key: doc},
        sources={key: ("static", inputs.file)},
    )


def coupling_section(inputs: Any) -> Section:
    """Modal coupling indices (real and richest modes), roll purity, and the TRA decoupling check."""
    c = inputs.coupling
    if c is None:
        return Section(id="coupling", title="Coupling", body_html="<p>No torque: no coupling indices.</p>")
    if inputs.system.n_bodies > 1:
        return coupling_bodies_section(inputs)
    cd = c.to_dict()
    key = "coupling"
    parts = []
    blocks = [("real", c.real)] + ([("modal", c.modal)] if c.modal is not c.real else [])
    for name, result in blocks:
        rows = []
        for r in range(len(result.natural_frequencies_hz)):
            base = f"{name}/modes/{r}"
            rows.append(
                [
                    plain(r + 1, numeric=True),
                    num(cd, key, f"{base}/frequency_hz", fmt=".3f"),
                    text_cell(cd, key, f"{base}/kind"),
                ]
                + [num(cd, key, f"{base}/ke_fraction/{d}", scale=100.0, fmt=".1f") for d in DOFS]
                + [num(cd, key, f"{base}/tra_alignment", fmt=".4f")]
            )
        parts.append(
            table(
                ["mode", "f [Hz]", "kind", *(f"KE {d} %" for d in DOFS), "TRA alignment"],
                rows,
                caption=f"{result.method} modes: kinetic-energy fractions and alignment with the TRA",
            )
        )
        parts.append(
            table(
                ["roll mode", "roll purity (right) %", "roll purity (adjoint) %"],
                [
                    [
                        plain(result.roll_mode + 1, numeric=True),
                        num(cd, key, f"{name}/roll_purity", scale=100.0, fmt=".2f"),
                        num(cd, key, f"{name}/roll_purity_adjoint", scale=100.0, fmt=".2f"),
                    ]
                ],
            )
        )
    check = c.decoupling
    verdict = "decoupled" if check.decoupled else "not decoupled"
    parts.append(
        f"<h3>TRA decoupling check ({esc(check.method)})</h3>"
        f'<p class="{"verdict-ok" if check.decoupled else "verdict-bad"}">{esc(verdict)}</p>'
        + table(
            [
                "best-aligned mode",
                "f [Hz]",
                "off-TRA energy (right)",
                "off-TRA energy (adjoint)",
                "tolerance",
            ],
            [
                [
                    plain(check.mode + 1, numeric=True),
                    num(cd, key, "decoupling/frequency_hz", fmt=".3f"),
                    num(cd, key, "decoupling/off_axis_energy", fmt=".3g"),
                    num(cd, key, "decoupling/off_axis_energy_adjoint", fmt=".3g"),
                    num(cd, key, "decoupling/tolerance", fmt=".3g"),
                ]
            ],
        )
    )
    return Section(
        id="coupling",
        title="Coupling",
        body_html="".join(parts),
        data={key: cd},
        sources={key: ("coupling", inputs.file)},
    )
