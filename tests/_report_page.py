"""Reading a mountlab report page back (shared by the report tests): its data block, its number cells and
its figure specs, with plotly's base64 typed arrays decoded."""

from __future__ import annotations

import base64
import html
import json
import re
from pathlib import Path
from typing import Any

import numpy as np

DATA_BLOCK = re.compile(r'<script type="application/json" id="mountlab-data">(.*?)</script>', re.S)
FIGURE_BLOCK = re.compile(
    r'<script type="application/json" class="ml-figure-spec" data-div="([^"]+)">(.*?)</script>', re.S
)
CELL = re.compile(
    r'<td class="(?:num|text)" data-src="([^"]+)"(?: data-scale="([^"]+)" data-fmt="([^"]+)")?>(.*?)</td>',
    re.S,
)


def page_data(text: str) -> dict[str, Any]:
    match = DATA_BLOCK.search(text)
    assert match is not None, "no data block"
    return json.loads(match.group(1).replace("<\\/", "</"))  # type: ignore[no-any-return]


def figure_specs(text: str) -> dict[str, dict[str, Any]]:
    return {m.group(1): json.loads(m.group(2).replace("<\\/", "</")) for m in FIGURE_BLOCK.finditer(text)}


def cells(text: str) -> list[tuple[str, float | None, str | None, str]]:
    """(source, scale, fmt, shown text) of every cell tied to a source."""
    out = []
    for src, scale, fmt, shown in CELL.findall(text):
        out.append(
            (
                html.unescape(src),
                float(scale) if scale else None,
                html.unescape(fmt) if fmt else None,
                html.unescape(shown),
            )
        )
    return out


def decode(values: Any) -> np.ndarray:
    """A plotly array: a list, or a typed-array spec {"dtype": "f4", "bdata": base64, "shape": ...}."""
    if isinstance(values, dict) and "bdata" in values:
        array = np.frombuffer(base64.b64decode(values["bdata"]), dtype=np.dtype(values["dtype"]))
        if "shape" in values:
            shape = values["shape"]
            shape = tuple(int(s) for s in shape.split(",")) if isinstance(shape, str) else tuple(shape)
            array = array.reshape(shape)
        return array
    return np.asarray(values, dtype=float)


def lookup(document: Any, path: str) -> Any:
    value = document
    for part in path.split("/"):
        value = value[int(part)] if isinstance(value, list) else value[part]
    return value


def read(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def check_cells(text: str, cli_documents: dict[str, Any]) -> int:
    """Assert that every number cell of the page shows ``format(value * scale, fmt)`` of its source value
    (a CLI document, or else the page's own data); return how many cells came from the CLI."""
    data = page_data(text)["data"]
    from_cli = 0
    for src, scale, fmt, shown in cells(text):
        key, path = src.split(":", 1)
        doc = cli_documents.get(key, data.get(key))
        from_cli += key in cli_documents
        value = lookup(doc, path)
        if fmt is None:
            assert shown == value, src
        else:
            assert scale is not None
            assert shown == format(float(value) * scale, fmt), src
    return from_cli
