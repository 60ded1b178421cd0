"""The study section: a finished study's statistics, histograms of its requirement outputs with the bands,
the probability of meeting each requirement, and the sensitivities.

Takes :class:`~mountlab.io.study_folder.StudyFolder` (``ReportInputs.study``, read from the ``--out``
folder of ``mountlab study``); computes no analysis. The numbers shown are those of the folder's
``summary.json`` (the ``mountlab study --json`` document, data key ``study``); the histograms are counts of
the stored variants (data key ``study.histograms``), binned here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mountlab.report._html import esc, figure, num, plain, table, text_cell
from mountlab.report._page import Figure, Section

__all__ = ["histogram_bins", "histogram_document", "histogram_outputs", "study_section"]

KEY = "study"
HIST_KEY = "study.histograms"
# Bins of a histogram: Rice's rule ceil(2 n^(1/3)) for n variants, kept within 10..40 (a fixed page cost;
# 40 bins show the shape of 8,000 and more variants).
MIN_BINS, MAX_BINS = 10, 40
# Histograms drawn when the study has no requirements: its first mode frequencies.
UNREQUIRED_HISTOGRAMS = 4
FONT = {"size": 15}
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")


def histogram_outputs(summary: dict[str, Any]) -> list[str]:
    """The outputs histogrammed: each requirement's (in order, once), else the first mode frequencies."""
    wanted: list[str] = []
    for r in summary["summary"]["requirements"]:
        if r["output"] not in wanted:
            wanted.append(r["output"])
    if wanted:
        return wanted
    stats = summary["summary"]["statistics"]
    return [name for name in stats if name.endswith(".frequency_hz")][:UNREQUIRED_HISTOGRAMS]


def histogram_bins(n: int) -> int:
    """Bins for ``n`` values: Rice's rule, within ``MIN_BINS`` to ``MAX_BINS``."""
    return int(min(MAX_BINS, max(MIN_BINS, math.ceil(2.0 * n ** (1.0 / 3.0) - 1e-9))))


def histogram_document(study: Any) -> dict[str, Any]:
    """Per histogrammed output: bin ``edges``, ``centres`` and ``counts`` of the unambiguous variants
    (``numpy.histogram`` with :func:`histogram_bins` equal bins from the smallest to the largest value)."""
    used = study.unambiguous
    out: dict[str, Any] = {}
    for name in histogram_outputs(study.summary):
        if name not in study.columns:
            continue
        values = np.asarray(study.columns[name], dtype=float)[used]
        if values.size == 0:
            continue
        counts, edges = np.histogram(values, bins=histogram_bins(values.size))
        out[name] = {
            "edges": edges.tolist(),
            "centres": (0.5 * (edges[1:] + edges[:-1])).tolist(),
            "counts": counts.tolist(),
        }
    return out


def _unit(output: str) -> str:
    if output.endswith("frequency_hz"):
        return " [Hz]"
    if output.endswith(".magnitude"):
        return " [rad]" if "[r" in output else " [m]"
    return ""


def _histogram(name: str, hist: dict[str, Any], bounds: list[dict[str, Any]], probs: dict[str, float]) -> Any:
    import plotly.graph_objects as go

    edges = hist["edges"]
    fig = go.Figure(
        go.Bar(
            x=hist["centres"],
            y=hist["counts"],
            width=edges[1] - edges[0],
            marker={"color": PALETTE[0], "opacity": 0.85, "line": {"width": 0}},
            name="variants",
            meta={
                "src": f"{HIST_KEY}:{name}/counts",
                "op": "value",
                "scale": 1.0,
                "x_src": f"{HIST_KEY}:{name}/centres",
            },
        )
    )
    labels = []
    for b in bounds:
        if b["output"] != name:
            continue
        p = probs.get(b["requirement"])
        labels.append(b["requirement"] + ("" if p is None else f": P = {p:.3f}"))
        low = edges[0] if b["low"] is None else max(b["low"], edges[0])
        high = edges[-1] if b["high"] is None else min(b["high"], edges[-1])
        if low < high:
            fig.add_vrect(x0=low, x1=high, fillcolor=PALETTE[2], opacity=0.2, line_width=0, layer="below")
    n = int(sum(hist["counts"]))
    title = f"{n:,} variants" + (f" (band: {'; '.join(labels)})" if labels else "")
    fig.update_layout(
        font=FONT,
        title={"text": title, "font": {"size": 15}},
        bargap=0,
        showlegend=False,
        margin={"t": 50, "l": 70, "r": 20, "b": 60},
        xaxis={"title": {"text": name + _unit(name)}},
        yaxis={"title": {"text": "variants"}},
    )
    return fig


def _probabilities(summary: dict[str, Any]) -> Any:
    import plotly.graph_objects as go

    reqs = list(summary["requirements"])
    if summary["all_requirements"] is not None:
        reqs.append({**summary["all_requirements"], "requirement": "all requirements"})
    p = np.array([r["probability"] for r in reqs])
    fig = go.Figure(
        go.Bar(
            x=[r["requirement"] for r in reqs],
            y=p.tolist(),
            error_y={
                "type": "data",
                "symmetric": False,
                "array": (np.array([r["ci_high"] for r in reqs]) - p).tolist(),
                "arrayminus": (p - np.array([r["ci_low"] for r in reqs])).tolist(),
            },
            marker={"color": PALETTE[0]},
            meta={"src": f"{KEY}:summary/requirements", "op": "probability", "scale": 1.0},
        )
    )
    fig.update_layout(
        font=FONT,
        margin={"t": 30, "l": 70, "r": 20, "b": 120},
        yaxis={"title": {"text": "probability (95 % Wilson interval)"}, "range": [0, 1.05]},
    )
    return fig


def _sensitivity_rows(summary: dict[str, Any]) -> list[int]:
    """Indices of the sensitivities shown: those of the requirement outputs (as the CLI prints), else all."""
    wanted = {r["output"] for r in summary["requirements"]}
    sens = summary["sensitivities"]
    return [i for i, s in enumerate(sens) if not wanted or s["output"] in wanted]


def _sensitivities(summary: dict[str, Any], rows: list[int]) -> Any:
    import plotly.graph_objects as go

    sens = summary["sensitivities"]
    sobol = summary["sensitivity_method"] == "sobol"
    outputs = list(dict.fromkeys(sens[i]["output"] for i in rows))
    parameters = list(dict.fromkeys(sens[i]["parameter"] for i in rows))
    fig = go.Figure()
    for j, param in enumerate(parameters):
        picked = [i for i in rows if sens[i]["parameter"] == param]
        x = [sens[i]["output"] for i in picked]
        for field, suffix, pattern in (
            (("first", " (first-order)", ""), ("total", " (total)", "/"))
            if sobol
            else (("spearman", "", ""),)
        ):
            err = {"type": "data", "array": [sens[i][f"{field}_conf"] for i in picked]} if sobol else None
            fig.add_trace(
                go.Bar(
                    x=x,
                    y=[sens[i][field] for i in picked],
                    name=param + suffix,
                    error_y=err,
                    marker={"color": PALETTE[j % len(PALETTE)], "pattern": {"shape": pattern}},
                    meta={"src": f"{KEY}:summary/sensitivities", "op": field, "rows": picked},
                )
            )
    title = "Sobol index (95 % bootstrap interval)" if sobol else "Spearman rank correlation"
    fig.update_layout(
        font=FONT,
        barmode="group",
        margin={"t": 30, "l": 70, "r": 20, "b": 120},
        xaxis={"categoryorder": "array", "categoryarray": outputs},
        yaxis={"title": {"text": title}},
        legend={"font": FONT},
    )
    return fig


def _statistics_table(doc: dict[str, Any]) -> str:
    stats = doc["summary"]["statistics"]
    rows = []
    for name in stats:
        if name.endswith((".mac", ".ke_fraction")) or ".ke_" in name:
            continue  # as the CLI's table: tracking quality and energy fractions are in the Parquet files
        rows.append(
            [plain(name + _unit(name))]
            + [
                num(doc, KEY, f"summary/statistics/{name}/{q}", fmt=".5g")
                for q in ("mean", "std", "q05", "q50", "q95", "minimum", "maximum")
            ]
        )
    return table(
        ["output", "mean", "std", "5 %", "50 %", "95 %", "min", "max"],
        rows,
        caption="over the unambiguous variants",
    )


def _requirements_table(doc: dict[str, Any]) -> str:
    summary = doc["summary"]
    rows = []
    paths = [f"summary/requirements/{i}" for i in range(len(summary["requirements"]))]
    if summary["all_requirements"] is not None:
        paths.append("summary/all_requirements")
    for path in paths:
        rows.append(
            [
                text_cell(doc, KEY, f"{path}/requirement")
                if path != "summary/all_requirements"
                else plain("all requirements"),
                num(doc, KEY, f"{path}/probability", fmt=".4f"),
                num(doc, KEY, f"{path}/ci_low", fmt=".4f"),
                num(doc, KEY, f"{path}/ci_high", fmt=".4f"),
                num(doc, KEY, f"{path}/met", fmt=",.0f"),
                num(doc, KEY, f"{path}/n", fmt=",.0f"),
            ]
        )
    return table(
        ["requirement", "P", "95 % low", "95 % high", "met", "of"],
        rows,
        caption="probability of meeting each requirement (Wilson score interval)",
    )


def _sensitivity_table(doc: dict[str, Any], rows: list[int]) -> str:
    summary = doc["summary"]
    sobol = summary["sensitivity_method"] == "sobol"
    out = []
    for i in rows:
        base = f"summary/sensitivities/{i}"
        cells = [text_cell(doc, KEY, f"{base}/output"), text_cell(doc, KEY, f"{base}/parameter")]
        if sobol:
            cells += [
                num(doc, KEY, f"{base}/{f}", fmt=".3f")
                for f in ("first", "first_conf", "total", "total_conf")
            ]
        else:
            cells.append(num(doc, KEY, f"{base}/spearman", fmt="+.3f"))
        out.append(cells)
    headers = ["output", "parameter"] + (
        ["first-order", "± (95 %)", "total", "± (95 %)"] if sobol else ["Spearman rank correlation"]
    )
    return table(headers, out)


def study_section(inputs: Any) -> Section | None:
    """The study passed with ``--study DIR`` (None without one)."""
    study = inputs.study
    if study is None:
        return None
    doc = study.summary
    summary = doc["summary"]
    hist = histogram_document(study)
    folder = str(study.folder)
    facts = [
        ("results folder", folder),
        ("study identity", str(study.manifest.get("identity", ""))),
        ("method", str(doc.get("method", ""))),
        ("parameters", ", ".join(doc.get("parameters", []))),
    ]
    parts = [
        '<dl class="facts">' + "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>" for k, v in facts) + "</dl>",
        table(
            ["variants", "ambiguous tracking (left out)"],
            [
                [
                    num(doc, KEY, "summary/n_variants", fmt=",.0f"),
                    num(doc, KEY, "summary/n_ambiguous", fmt=",.0f"),
                ]
            ],
        ),
    ]
    parts.append(
        '<p class="note">A study folder does not name its system file, so this report does not check that the '
        "study varied the system above; its identity is a digest of the study file, the files it reads, "
        "the sample count and the mountlab version.</p>"
    )
    if summary["notes"]:
        parts.append('<ul class="note">' + "".join(f"<li>{esc(n)}</li>" for n in summary["notes"]) + "</ul>")
    figures: list[Figure] = []
    bounds = list(doc.get("requirement_bounds", []))
    probs = {r["requirement"]: r["probability"] for r in summary["requirements"]}
    if hist:
        parts.append("<h3>Histograms</h3>")
        if summary["requirements"] and not bounds:
            parts.append(
                '<p class="note">This study\'s summary.json has no requirement bounds (written by an '
                "older mountlab); the bands are not drawn.</p>"
            )
    for k, (name, h) in enumerate(hist.items()):
        fig = figure(_histogram(name, h, bounds, probs), f"fig-study-hist-{k}", height_px=380)
        figures.append(fig)
        parts.append(fig.html())
    if summary["requirements"]:
        parts.append("<h3>Probability of meeting the requirements</h3>" + _requirements_table(doc))
        fig = figure(_probabilities(summary), "fig-study-probabilities", height_px=420)
        figures.append(fig)
        parts.append(fig.html())
    rows = _sensitivity_rows(summary)
    if rows:
        kind = (
            "Sobol first-order and total indices"
            if summary["sensitivity_method"] == "sobol"
            else "Spearman rank correlations"
        )
        parts.append(f"<h3>Sensitivities ({esc(kind)})</h3>" + _sensitivity_table(doc, rows))
        fig = figure(_sensitivities(summary, rows), "fig-study-sensitivities", height_px=440)
        figures.append(fig)
        parts.append(fig.html())
    parts.append("<h3>Statistics</h3>" + _statistics_table(doc))
    return Section(
        id="study",
        title="Study",
        body_html="".join(parts),
        figures=tuple(figures),
        data={KEY: doc, HIST_KEY: hist},
        files={KEY: str(study.folder / "summary.json")},
    )
