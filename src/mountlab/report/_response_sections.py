"""Sections on responses: modes (table, KE heat map, methods side by side, animation), frequency
responses, time responses, fitted elements. Each takes result objects and returns a Section.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from mountlab.report._bodies_sections import first_body_note, mode_tables_by_body
from mountlab.report._geometry import mode_animation
from mountlab.report._html import esc, figure, num, plain, series, table, text_cell, trace_meta
from mountlab.report._page import Figure, Section

__all__ = ["fits_section", "frf_document", "frf_section", "modes_section", "time_document", "time_section"]

DOFS = ("x", "y", "z", "rx", "ry", "rz")
METHOD_NAMES = {
    "real": "real (undamped)",
    "tf": "Method II (tf)",
    "mechanical": "Method III (mechanical)",
    "direct": "Method I (direct)",
}
METHOD_COLOURS = {"direct": "#1f77b4", "tf": "#d62728", "mechanical": "#2ca02c", "real": "#7f7f7f"}
METHOD_DASH = {"direct": "solid", "tf": "dash", "mechanical": "dot", "real": "solid"}
FONT = {"size": 15}
# Colours of curves named by mount, point or dof (the same name has the same colour in every panel).
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")


def _mode_rows(doc: dict[str, Any], key: str, full: bool) -> list[list[str]]:
    rows = []
    for r in range(len(doc["modes"])):
        base = f"modes/{r}"
        row = [
            plain(r + 1, numeric=True),
            num(doc, key, f"{base}/frequency_hz", fmt=".3f"),
            num(doc, key, f"{base}/damping_ratio", scale=100.0, fmt=".2f"),
            text_cell(doc, key, f"{base}/kind"),
            text_cell(doc, key, f"{base}/dominant"),
        ]
        if full:
            row += [num(doc, key, f"{base}/ke_fraction/{d}", scale=100.0, fmt=".1f") for d in DOFS]
        rows.append(row)
    return rows


def _heat_map(doc: dict[str, Any], key: str) -> Any:
    import plotly.graph_objects as go

    z = np.array([[100.0 * m["ke_fraction"][d] for d in DOFS] for m in doc["modes"]], dtype=np.float32)
    labels = [f"{r + 1}: {m['frequency_hz']:.2f} Hz" for r, m in enumerate(doc["modes"])]
    fig = go.Figure(
        go.Heatmap(
            z=z,
            x=list(DOFS),
            y=labels,
            colorscale="Blues",
            zmin=0,
            zmax=100,
            texttemplate="%{z:.1f}",
            textfont={"size": 15},
            colorbar={"title": {"text": "KE %"}},
            meta={"src": f"{key}:modes", "op": "ke_percent", "scale": 1.0},
        )
    )
    fig.update_layout(
        font=FONT,
        yaxis={"autorange": "reversed", "title": {"text": "mode"}},
        xaxis={"title": {"text": "dof"}},
        margin={"t": 30},
    )
    return fig


def modes_section(inputs: Any, file: str) -> Section:
    """The richest method's table, a KE heat map, the methods side by side and the animated shapes."""
    if not inputs.modes:
        return Section(id="modes", title="Modes", body_html="<p>No modes.</p>")
    docs = {m: r.to_dict() for m, r in inputs.modes.items()}
    sources = {f"modes.{m}": ("modes", file, "--method", m) for m in docs}
    richest = inputs.richest_modes
    key = f"modes.{richest}"
    parts = [
        f"<h3>{esc(METHOD_NAMES.get(richest, richest))}</h3>",
        table(
            ["mode", "f [Hz]", "ζ [%]", "kind", "dominant", *(f"KE {d} %" for d in DOFS)],
            _mode_rows(docs[richest], key, True),
        ),
    ]
    several = inputs.system.n_bodies > 1
    if several:
        parts.append(mode_tables_by_body(docs[richest], key, richest))
    heat = figure(_heat_map(docs[richest], key), "fig-ke", height_px=60 * len(docs[richest]["modes"]) + 160)
    first = f" of the first body, {inputs.system.body.name}, within it" if several else ""
    parts.append(f"<h3>Kinetic-energy fractions{esc(first)}</h3>" + heat.html())
    parts.append('<h3>Methods side by side</h3><div class="side-by-side">')
    for method, doc in docs.items():
        parts.append(
            f"<div><h4>{esc(METHOD_NAMES.get(method, method))}</h4>"
            + table(
                ["mode", "f [Hz]", "ζ [%]", "kind", "dominant"], _mode_rows(doc, f"modes.{method}", False)
            )
            + "</div>"
        )
    parts.append("</div>")
    if several:
        parts.append(
            '<h3>Mode shapes</h3><p class="note">Several bodies: the animated mode shape draws one body '
            "on its mounts, so it is not shown; each body's share and KE fractions are in the tables above "
            "and every body's coordinates in the <code>mode_shapes</code> of <code>mountlab.modes</code>.</p>"
        )
        return Section(
            id="modes",
            title="Modes",
            body_html="".join(parts),
            figures=(heat,),
            data={f"modes.{m}": d for m, d in docs.items()},
            sources=sources,
        )
    fig, anim = mode_animation(inputs.system, inputs.modes[richest], "fig-mode-animation")
    view = figure(fig, "fig-mode-animation", height_px=620)
    options = "".join(f'<option value="{r}">{esc(m["label"])}</option>' for r, m in enumerate(anim["modes"]))
    anim_json = json.dumps(anim, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")
    parts.append(
        f"<h3>Mode shapes ({esc(METHOD_NAMES.get(richest, richest))})</h3>"
        '<div class="ml-animation" data-frame="0" data-playing="0">'
        '<div class="controls"><button type="button" class="ml-play">Play</button>'
        f'<label>mode <select class="ml-mode">{options}</select></label>'
        '<label>amplitude <input type="range" class="ml-amplitude" min="1" max="120" value="40"></label>'
        '<span class="ml-amplitude-value">40 mm</span></div>'
        '<p class="ml-caption note"></p>'
        f"{view.html()}"
        f'<script type="application/json" class="ml-anim-data">{anim_json}</script></div>'
        '<p class="note">Largest displacement of the body surface and mounts scaled to the amplitude; the grey '
        "ellipsoid is the body at rest. Complex shapes move with their phase (Re φ e<sup>jθ</sup>).</p>"
    )
    return Section(
        id="modes",
        title="Modes",
        body_html="".join(parts),
        figures=(heat, view),
        data={f"modes.{m}": d for m, d in docs.items()},
        sources=sources,
    )


def _excitation_unit(system: Any) -> str:
    e = system.excitation
    torque, force = float(np.linalg.norm(e.torque)), float(np.linalg.norm(e.force))
    if force == 0 and np.isclose(torque, 1.0, rtol=1e-12):
        return "/(N·m)"
    if torque == 0 and np.isclose(force, 1.0, rtol=1e-12):
        return "/N"
    return ""


def frf_document(result: Any) -> dict[str, Any]:
    """What ``mountlab frf --forces [--point ..] --json`` prints for this response (without warnings)."""
    data: dict[str, Any] = {"method": result.method, "frequency_hz": result.f_hz.tolist()}
    data["response"] = {
        d: {"re": result.response[:, i].real.tolist(), "im": result.response[:, i].imag.tolist()}
        for i, d in enumerate(DOFS)
    }
    if result.point_names:
        pd = result.point_displacement
        data["points"] = {
            n: {
                a: {"re": pd[:, p, k].real.tolist(), "im": pd[:, p, k].imag.tolist()}
                for k, a in enumerate("xyz")
            }
            for p, n in enumerate(result.point_names)
        }
    mf = result.mount_force
    data["mount_force"] = {
        n: {
            a: {"re": mf[:, m, k].real.tolist(), "im": mf[:, m, k].imag.tolist()} for k, a in enumerate("xyz")
        }
        for m, n in enumerate(result.mount_names)
    }
    return data


def _grid(rows: int, cols: int, titles: list[str]) -> Any:
    from plotly.subplots import make_subplots

    fig = make_subplots(
        rows=rows, cols=cols, subplot_titles=titles, horizontal_spacing=0.07, vertical_spacing=0.14
    )
    fig.update_layout(font=FONT, margin={"t": 50, "l": 60, "r": 20, "b": 50}, legend={"font": FONT})
    fig.update_annotations(font={"size": 16})
    return fig


def _series_figure(
    curves: list[tuple[str, str, dict[str, Any], str, str, float, str]],
    panels: list[tuple[str, str]],
    x_title: str,
    log_x: bool,
    log_y: bool,
    cols: int,
) -> Any:
    """Subplots, one per (panel title, y title); curves: (panel, name, doc, key, path, scale, op) with the
    x series at ``x_path`` of the curve's doc."""
    import plotly.graph_objects as go

    rows = (len(panels) + cols - 1) // cols
    fig = _grid(rows, cols, [t for t, _ in panels])
    index = {t: i for i, (t, _) in enumerate(panels)}
    shown: set[str] = set()
    names = list(dict.fromkeys(c[1] for c in curves))
    for panel, name, doc, key, path, scale, op in curves:
        i = index[panel]
        x_path = doc["_x_path"]
        x = np.asarray(doc[x_path], dtype=np.float32)
        method = name.split(" ")[0]
        colour = METHOD_COLOURS.get(method, PALETTE[names.index(name) % len(PALETTE)])
        fig.add_trace(
            go.Scatter(
                x=x,
                y=series(doc, path, op, scale),
                mode="lines",
                name=name.removeprefix(method + " ") if method in METHOD_COLOURS else name,
                legendgroup=name,
                showlegend=name not in shown,
                line={"color": colour, "dash": METHOD_DASH.get(method, "solid"), "width": 2.5},
                meta=trace_meta(key, path, op, scale, x=x_path),
            ),
            row=i // cols + 1,
            col=i % cols + 1,
        )
        shown.add(name)
    for i, (_, y_title) in enumerate(panels):
        r, c = i // cols + 1, i % cols + 1
        fig.update_xaxes(type="log" if log_x else "linear", title_text=x_title, row=r, col=c)
        fig.update_yaxes(
            type="log" if log_y else "linear",
            title_text=y_title,
            row=r,
            col=c,
            exponentformat="power" if log_y else "B",
        )
    return fig


def frf_section(inputs: Any, file: str, point_args: tuple[str, ...] = ()) -> Section:
    """|response| and phase of the CG per dof by each method, mount forces and body points."""
    if not inputs.frf:
        return Section(id="frf", title="Frequency responses", body_html="<p>No frequency response.</p>")
    o = inputs.options
    unit = _excitation_unit(inputs.system)
    docs = {}
    sources = {}
    for method, result in inputs.frf.items():
        key = f"frf.{method}"
        doc = frf_document(result)
        doc["_x_path"] = "frequency_hz"
        docs[method] = doc
        sources[key] = (
            "frf",
            file,
            "--fmin",
            repr(o.fmin_hz),
            "--fmax",
            repr(o.fmax_hz),
            "--points",
            str(o.points),
            "--spacing",
            "log",
            "--method",
            method,
            "--forces",
            *point_args,
        )
    mag, phase = [], []
    for d in DOFS:
        scale = 1e3  # m -> mm, rad -> mrad
        for method, doc in docs.items():
            label = f"{method} {METHOD_NAMES[method]}"
            mag.append((d, label, doc, f"frf.{method}", f"response/{d}", scale, "abs"))
            phase.append((d, label, doc, f"frf.{method}", f"response/{d}", 1.0, "phase_deg"))
    panels = [(d, f"|{d}| [{'mm' if d in 'xyz' else 'mrad'}{unit}]") for d in DOFS]
    figs = [
        figure(_series_figure(mag, panels, "f [Hz]", True, True, 3), "fig-frf-magnitude", height_px=700),
        figure(
            _series_figure(phase, [(d, f"phase of {d} [deg]") for d in DOFS], "f [Hz]", True, False, 3),
            "fig-frf-phase",
            height_px=700,
        ),
    ]
    richest = list(docs)[-1]
    doc = docs[richest]
    forces = [
        (a, f"mount {n}", doc, f"frf.{richest}", f"mount_force/{n}/{a}", 1.0, "abs")
        for a in "xyz"
        for n in doc["mount_force"]
    ]
    figs.append(
        figure(
            _series_figure(
                forces,
                [(a, f"|F_{a}| [N{unit}]") for a in "xyz"],
                "f [Hz]",
                True,
                True,
                3,
            ),
            "fig-frf-forces",
            height_px=420,
        )
    )
    if "points" in doc:
        pts = [
            (a, f"point {n}", doc, f"frf.{richest}", f"points/{n}/{a}", 1e3, "abs")
            for a in "xyz"
            for n in doc["points"]
        ]
        figs.append(
            figure(
                _series_figure(pts, [(a, f"|{a}| [mm{unit}]") for a in "xyz"], "f [Hz]", True, True, 3),
                "fig-frf-points",
                height_px=420,
            )
        )
    body = (
        f"<p>Response of the CG to the file's excitation, {o.points} log-spaced frequencies "
        f"{o.fmin_hz:g}-{o.fmax_hz:g} Hz, by {', '.join(METHOD_NAMES[m] for m in docs)}.</p>"
        + (first_body_note(inputs.system, "the curves are") if inputs.system.n_bodies > 1 else "")
        + figs[0].html()
        + figs[1].html()
        + f'<h3>Mount forces ({esc(METHOD_NAMES[richest])})</h3><p class="note">Force each mount transmits to the '
        "base, global x, y, z.</p>"
        + figs[2].html()
        + ("<h3>Body points</h3>" + figs[3].html() if len(figs) > 3 else "")
    )
    return Section(
        id="frf", title="Frequency responses", body_html=body, figures=tuple(figs), sources=sources
    )


def time_document(result: Any) -> dict[str, Any]:
    """What ``mountlab impulse|transient --forces [--point ..] --json`` prints (without warnings)."""
    data: dict[str, Any] = {
        "method": result.method,
        "time_s": result.time_s.tolist(),
        "response": {d: result.response[:, i].tolist() for i, d in enumerate(DOFS)},
    }
    if result.point_names:
        data["points"] = {
            n: {a: result.point_displacement[:, p, k].tolist() for k, a in enumerate("xyz")}
            for p, n in enumerate(result.point_names)
        }
    data["mount_force"] = {
        n: {a: result.mount_force[:, m, k].tolist() for k, a in enumerate("xyz")}
        for m, n in enumerate(result.mount_names)
    }
    return data


def _time_figures(result: Any, key: str, prefix: str) -> list[Figure]:
    doc = time_document(result)
    doc["_x_path"] = "time_s"
    body = [("translations", d, doc, key, f"response/{d}", 1e3, "value") for d in ("x", "y", "z")] + [
        ("rotations", d, doc, key, f"response/{d}", 1e3, "value") for d in ("rx", "ry", "rz")
    ]
    figs = [
        figure(
            _series_figure(
                body, [("translations", "[mm]"), ("rotations", "[mrad]")], "t [s]", False, False, 2
            ),
            f"fig-{prefix}-body",
            height_px=420,
        ),
    ]
    forces = [
        (a, f"mount {n}", doc, key, f"mount_force/{n}/{a}", 1.0, "value")
        for a in "xyz"
        for n in doc["mount_force"]
    ]
    figs.append(
        figure(
            _series_figure(forces, [(a, f"F_{a} [N]") for a in "xyz"], "t [s]", False, False, 3),
            f"fig-{prefix}-forces",
            height_px=420,
        )
    )
    if "points" in doc:
        pts = [
            (a, f"point {n}", doc, key, f"points/{n}/{a}", 1e3, "value") for a in "xyz" for n in doc["points"]
        ]
        figs.append(
            figure(
                _series_figure(pts, [(a, f"{a} [mm]") for a in "xyz"], "t [s]", False, False, 3),
                f"fig-{prefix}-points",
                height_px=420,
            )
        )
    return figs


def time_section(
    inputs: Any, file: str, point_args: tuple[str, ...] = (), input_csv: str | None = None
) -> Section:
    """The impulse response (body, mount forces, points) and, with a load history, the transient."""
    figs: list[Figure] = []
    sources: dict[str, tuple[str, ...]] = {}
    parts = []
    o = inputs.options
    if inputs.system.n_bodies > 1:
        parts.append(first_body_note(inputs.system, "the body curves are"))
    if inputs.impulse is not None:
        r = inputs.impulse
        sources["impulse"] = (
            "impulse",
            file,
            "--duration",
            repr(o.duration_s),
            "--dt",
            repr(o.dt_s),
            "--method",
            r.method,
            "--forces",
            *point_args,
        )
        new = _time_figures(r, "impulse", "impulse")
        parts.append(
            f'<h3>Impulse response (method {esc(r.method)})</h3><p class="note">Response to a unit '
            "impulse of the file's excitation (N·s or N·m·s).</p>" + "".join(f.html() for f in new)
        )
        figs += new
    else:
        parts.append("<p>No impulse response: no element has a time-domain model.</p>")
    if inputs.transient is not None:
        r = inputs.transient
        if input_csv is not None:
            sources["transient"] = (
                "transient",
                file,
                "--input",
                input_csv,
                "--method",
                r.method,
                "--forces",
                *point_args,
            )
        new = _time_figures(r, "transient", "transient")
        parts.append(f"<h3>Transient response (method {esc(r.method)})</h3>" + "".join(f.html() for f in new))
        figs += new
    return Section(
        id="time", title="Time responses", body_html="".join(parts), figures=tuple(figs), sources=sources
    )


def fits_section(inputs: Any) -> Section | None:
    """Each fitted element: data and fit (|K|, loss angle), the residual and the Kramers-Kronig verdict."""
    if not inputs.fits:
        return None
    import plotly.graph_objects as go

    parts, figs, data = [], [], {}
    for n, (label, result) in enumerate(inputs.fits):
        key = f"fit.{label}"
        data[key] = result.to_dict()
        fig = _grid(1, 3, ["|K| [N/mm]", "loss angle [deg]", "|K_fit − K| / |K| [%]"])
        f = np.asarray(result.f_hz, dtype=np.float32)
        for name, k, dash in (("data", result.K_data, "solid"), ("fit", result.K_fit, "dash")):
            mode = "markers" if name == "data" else "lines"
            common = {
                "x": f,
                "mode": mode,
                "legendgroup": name,
                "line": {"dash": dash, "width": 2.5},
                "marker": {"size": 5},
            }
            fig.add_trace(go.Scatter(y=np.abs(k).astype(np.float32) / 1e3, name=name, **common), row=1, col=1)
            fig.add_trace(
                go.Scatter(
                    y=np.degrees(np.angle(k)).astype(np.float32), name=name, showlegend=False, **common
                ),
                row=1,
                col=2,
            )
        fig.add_trace(
            go.Scatter(
                x=f,
                y=(100 * np.asarray(result.error)).astype(np.float32),
                name="residual",
                mode="lines",
                meta=trace_meta(key, "error", "value", 100.0, x="frequency_hz"),
            ),
            row=1,
            col=3,
        )
        fig.update_xaxes(type="log", title_text="f [Hz]")
        fig.update_yaxes(type="log", row=1, col=1)
        fig.update_yaxes(type="log", row=1, col=3)
        view = figure(fig, f"fig-fit-{n}", height_px=420)
        figs.append(view)
        kk = result.check.kk
        if kk is None:
            verdict, cls = "Kramers-Kronig check not possible (too few or unordered points)", "verdict-bad"
        else:
            verdict = (
                f"Kramers-Kronig: {'consistent (causal)' if kk.causal else 'NOT consistent'}, residual "
                f"{kk.residual:.3g} against threshold {kk.threshold:.3g}"
                + ("" if kk.conclusive else " (inconclusive: the band is too narrow)")
            )
            cls = "verdict-ok" if kk.causal else "verdict-bad"
        params = table(
            ["parameter", "value", "unit"],
            [
                [plain(p), plain(f"{v:.6g}", numeric=True), plain(u)]
                for p, (v, u) in result.parameters.items()
            ],
        )
        parts.append(
            f"<h3>{esc(label)}: {esc(result.model)} fit to {esc(result.source)}</h3>"
            f'<p class="{cls}">{esc(verdict)}</p>'
            + table(
                ["rms error %", "max error %", "passivity margin"],
                [
                    [
                        num(data[key], key, "rms_error", scale=100.0, fmt=".3g"),
                        num(data[key], key, "max_error", scale=100.0, fmt=".3g"),
                        num(data[key], key, "passivity_margin", fmt=".3g"),
                    ]
                ],
            )
            + params
            + view.html()
        )
    return Section(
        id="fits", title="Fitted elements", body_html="".join(parts), figures=tuple(figs), data=data
    )
