"""HTML helpers of the section renderers: escaped text, numbers tied to their source, tables, figures.

A number in a table is written by :func:`num` as ``<td data-src="KEY:PATH" data-scale=".." data-fmt="..">``:
KEY names a document of the page's data (the ``--json`` output of one CLI command), PATH the value in it
(``modes/0/frequency_hz``); the text is ``format(value * scale, fmt)``. A test reads every such cell and
checks it against the CLI. A figure's traces carry the same in their ``meta``.
"""

from __future__ import annotations

import html
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = ["Cell", "esc", "figure", "lookup", "num", "table", "text_cell", "trace_meta"]

Cell = str


def esc(value: object) -> str:
    return html.escape(str(value), quote=True)


def lookup(document: Any, path: str) -> Any:
    """The value at ``a/b/0/c`` in nested dicts and lists."""
    value = document
    for part in path.split("/"):
        value = value[int(part)] if isinstance(value, list) else value[part]
    return value


def num(document: Any, key: str, path: str, *, scale: float = 1.0, fmt: str = ".4g") -> Cell:
    """A number cell: ``format(value * scale, fmt)`` of the value at ``path`` in ``document`` (source ``key``)."""
    value = float(lookup(document, path))
    shown = format(value * scale, fmt)
    return (
        f'<td class="num" data-src="{esc(key)}:{esc(path)}" data-scale="{scale!r}" data-fmt="{esc(fmt)}">'
        f"{esc(shown)}</td>"
    )


def text_cell(document: Any, key: str, path: str) -> Cell:
    """A text cell whose text is the string at ``path`` in ``document``."""
    return f'<td class="text" data-src="{esc(key)}:{esc(path)}">{esc(lookup(document, path))}</td>'


def plain(value: object, numeric: bool = False) -> Cell:
    """A cell of an input (a name, a unit), not tied to a computed source."""
    return f'<td class="{"num" if numeric else "text"}">{esc(value)}</td>'


def table(headers: Sequence[str], rows: Iterable[Sequence[Cell]], caption: str = "") -> str:
    head = "".join(f"<th>{esc(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(r) + "</tr>" for r in rows)
    cap = f"<caption>{esc(caption)}</caption>" if caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def trace_meta(
    key: str, path: str, op: str = "value", scale: float = 1.0, x: str | None = None
) -> dict[str, Any]:
    """``meta`` of a trace: y = op(value at ``key:path``) * scale; x from ``key:x`` when given.

    op: ``"value"`` (real series), ``"abs"`` (|re + j im| of a complex series), ``"phase_deg"`` (its phase
    in degrees).
    """
    meta: dict[str, Any] = {"src": f"{key}:{path}", "op": op, "scale": scale}
    if x is not None:
        meta["x_src"] = f"{key}:{x}"
    return meta


def series(document: Any, path: str, op: str, scale: float = 1.0) -> np.ndarray:
    """The series a trace shows: ``op`` applied to the value at ``path`` (see :func:`trace_meta`)."""
    value = lookup(document, path)
    if op == "value":
        out = np.asarray(value, dtype=float)
    else:
        z = np.asarray(value["re"], dtype=float) + 1j * np.asarray(value["im"], dtype=float)
        out = np.abs(z) if op == "abs" else np.degrees(np.angle(z))
    return np.asarray(out * scale, dtype=np.float32)


def figure(fig: Any, div_id: str, height_px: int = 480, css_class: str = "") -> Any:
    """A :class:`~mountlab.report._page.Figure` from a plotly figure."""
    from mountlab.report._page import Figure

    return Figure(div_id=div_id, spec_json=fig.to_json(), height_px=height_px, css_class=css_class)
