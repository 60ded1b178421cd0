"""The load-cases section: for each load case of the system its operating point (pose, and per mount axis
the deflection, force, tangent rate and travel left to the stops), after an overview of every case.

Takes :class:`~mountlab.analysis._operating.OperatingPoint` objects (``ReportInputs.operating_points``);
computes nothing. Each case's numbers come from ``OperatingPoint.to_dict()``, the document that
``mountlab static FILE --case NAME --json`` prints, and are recorded with that command.
"""

from __future__ import annotations

from typing import Any

from mountlab.report._html import esc, num, plain, table, text_cell
from mountlab.report._page import Section

__all__ = ["case_key", "load_cases_section"]

DOFS = ("x", "y", "z", "rx", "ry", "rz")
AXES = ("u", "v", "w")
SIDES = ("negative", "positive")
# Displayed in mm and mrad (lengths, angles), N and N m (loads), N/mm (rates).
MM = 1e3


def case_key(index: int) -> str:
    """Data key of the ``index``-th load case (names may hold any character; the index cannot clash)."""
    return f"case.{index}"


def _largest(doc: dict[str, Any]) -> tuple[int, str]:
    """(mount index, axis) of the largest |deflection|."""
    best = (0, "u")
    value = -1.0
    for m, mount in enumerate(doc["mounts"]):
        for a in AXES:
            d = abs(float(mount["deflection"][a]))
            if d > value:
                best, value = (m, a), d
    return best


def _nearest(doc: dict[str, Any]) -> tuple[int, str, int] | None:
    """(mount index, axis, side index) of the smallest travel left to a stop, or None without stops."""
    best: tuple[int, str, int] | None = None
    value = float("inf")
    for m, mount in enumerate(doc["mounts"]):
        for a in AXES:
            pair = mount["travel"][a]
            for s in (0, 1):
                if pair is not None and pair[s] is not None and float(pair[s]) < value:
                    best, value = (m, a, s), float(pair[s])
    return best


def _travel_cell(doc: dict[str, Any], key: str, m: int, axis: str, side: int) -> str:
    pair = doc["mounts"][m]["travel"][axis]
    if pair is None or pair[side] is None:
        return plain("-", numeric=True)
    return num(doc, key, f"mounts/{m}/travel/{axis}/{side}", scale=MM, fmt=".3g")


def _state(doc: dict[str, Any], m: int, axis: str) -> str:
    pair = doc["mounts"][m]["travel"][axis]
    if pair is None:
        return "no stops"
    engaged = [SIDES[s] for s in (0, 1) if pair[s] is not None and float(pair[s]) < 0.0]
    return f"on the {engaged[0]} stop" if engaged else "free"


def _overview(docs: list[dict[str, Any]]) -> str:
    rows = []
    for i, doc in enumerate(docs):
        key = case_key(i)
        m, a = _largest(doc)
        near = _nearest(doc)
        # |d| as ``static --all`` prints it: the scale carries the sign, so the cell's text is still
        # format(value * scale, fmt) of the signed deflection it points to.
        sign = -1.0 if float(doc["mounts"][m]["deflection"][a]) < 0 else 1.0
        row = [
            text_cell(doc, key, "case"),
            num(doc, key, f"mounts/{m}/deflection/{a}", scale=sign * MM, fmt=".3g"),
            plain(f"{doc['mounts'][m]['name']}.{a}"),
        ]
        if near is None:
            row += [plain("-"), plain("-", numeric=True)]
        else:
            nm, na, ns = near
            row += [
                plain(f"{doc['mounts'][nm]['name']}.{na} {SIDES[ns]}"),
                num(doc, key, f"mounts/{nm}/travel/{na}/{ns}", scale=MM, fmt=".3g"),
            ]
        row += [num(doc, key, f"displacement/{d}", scale=MM, fmt=".3g") for d in DOFS]
        row += [num(doc, key, "iterations", fmt=".0f"), num(doc, key, "residual", fmt=".1e")]
        rows.append(row)
    headers = [
        "case",
        "largest |d| [mm]",
        "at",
        "nearest stop",
        "travel left [mm]",
        *(f"{d} [{'mm' if len(d) == 1 else 'mrad'}]" for d in DOFS),
        "iterations",
        "residual",
    ]
    return table(
        headers,
        rows,
        caption="operating point of every load case (travel left < 0: the stop is engaged by that much)",
    )


def _case_tables(doc: dict[str, Any], key: str) -> str:
    pose = table(
        ["", *(f"{d} [{'mm' if len(d) == 1 else 'mrad'}]" for d in DOFS)],
        [
            [
                plain("CG displacement"),
                *(num(doc, key, f"displacement/{d}", scale=MM, fmt=".4g") for d in DOFS),
            ]
        ],
    )
    load = table(
        [
            *(f"F{d} [N]" for d in "xyz"),
            *(f"T{d} [N m]" for d in "xyz"),
            "iterations",
            "load steps",
            "residual",
        ],
        [
            [
                *(num(doc, key, f"load/{d}", fmt=".5g") for d in DOFS),
                num(doc, key, "iterations", fmt=".0f"),
                num(doc, key, "load_steps", fmt=".0f"),
                num(doc, key, "residual", fmt=".1e"),
            ]
        ],
        caption="dead load at the CG, and the Newton solve",
    )
    rows = []
    for m in range(len(doc["mounts"])):
        for a in AXES:
            rows.append(
                [
                    text_cell(doc, key, f"mounts/{m}/name") if a == "u" else plain(""),
                    plain(a),
                    num(doc, key, f"mounts/{m}/deflection/{a}", scale=MM, fmt=".4g"),
                    num(doc, key, f"mounts/{m}/force/{a}", fmt=".5g"),
                    num(doc, key, f"mounts/{m}/rate/{a}", scale=1e-3, fmt=".4g"),
                    num(doc, key, f"mounts/{m}/scale/{a}", fmt=".4g"),
                    _travel_cell(doc, key, m, a, 0),
                    _travel_cell(doc, key, m, a, 1),
                    plain(_state(doc, m, a)),
                ]
            )
    axes = table(
        [
            "mount",
            "axis",
            "deflection [mm]",
            "force [N]",
            "tangent rate [N/mm]",
            "dynamic scale",
            "travel to negative stop [mm]",
            "travel to positive stop [mm]",
            "state",
        ],
        rows,
        caption="per mount axis (local u, v, w): deflection, force on the base, tangent rate f'(δ), the factor "
        "on the dynamic element, travel left to each stop",
    )
    return pose + load + axes


def load_cases_section(inputs: Any) -> Section | None:
    """The operating points of the load cases (None when the system has none; a case that reached no
    equilibrium is named, its reason is in the header's notes)."""
    points = inputs.operating_points
    cases = [c.name for c in inputs.system.load_cases]
    if not cases:
        return None
    shown = {p.case for p in points}
    missing = [c for c in cases if c not in shown]
    if not points:
        return Section(
            id="load-cases",
            title="Load cases",
            body_html=f"<p>No load case reached an equilibrium ({esc(', '.join(missing))}); see the notes at "
            "the top.</p>",
        )
    docs = [p.to_dict() for p in points]
    data: dict[str, Any] = {}
    sources: dict[str, tuple[str, ...]] = {}
    parts = [
        '<p class="note">Static equilibrium under each load case of the file (exact kinematics, the mounts\' '
        "static curves); the dynamic elements of the modes and responses above are those of the unloaded "
        "system. Each case: <code>mountlab static FILE --case NAME</code>.</p>",
        _overview(docs),
    ]
    if missing:
        parts.append(
            f'<p class="verdict-bad">Not shown, no equilibrium: {esc(", ".join(missing))} (see the notes at the '
            "top).</p>"
        )
    for i, doc in enumerate(docs):
        key = case_key(i)
        data[key] = doc
        sources[key] = ("static", inputs.file, "--case", points[i].case)
        parts.append(f'<h3 id="case-{i}">Load case {esc(points[i].case)}</h3>')
        parts.append(_case_tables(doc, key))
    return Section(id="load-cases", title="Load cases", body_html="".join(parts), data=data, sources=sources)
