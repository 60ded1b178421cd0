"""The page: sections (HTML fragments with their figures and data) assembled into one offline HTML file.

A :class:`Section` is what a section renderer returns: an HTML fragment, the ids of the plotly figures in
it (each figure's spec travels as a JSON script block, drawn by the page's loader, so that the number of
figures the page declares can be checked against the number a browser drew), and the data whose numbers
the fragment shows, keyed by the source that reproduces them (``"modes.mechanical"`` is
``mountlab modes FILE --method mechanical --json``). A :class:`Report` is an immutable list of sections;
``Report(...).add(section)`` returns a new report, so a user can build a page of their own from Python.
"""

from __future__ import annotations

import dataclasses
import html
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

__all__ = ["MAX_PAGE_BYTES", "Figure", "Report", "Section"]

# Largest page the report writes (plotly.js alone is about 4.8 MB): a bound on what a report may cost, and
# the size the bundled example must stay under (issue 15). The message names the options that shrink it.
MAX_PAGE_BYTES = 50_000_000


@dataclass(frozen=True)
class Figure:
    """A plotly figure of a section: its div id and its spec (``plotly.graph_objects.Figure.to_json()``)."""

    div_id: str
    spec_json: str
    height_px: int = 480
    css_class: str = ""

    def html(self) -> str:
        """The figure's div and its spec block; the page's loader draws every spec block once loaded."""
        spec = self.spec_json.replace("</", "<\\/")
        cls = f"figure {self.css_class}".strip()
        return (
            f'<div class="{cls}"><div id="{self.div_id}" class="ml-figure" style="height:{self.height_px}px">'
            f'</div><script type="application/json" class="ml-figure-spec" data-div="{self.div_id}">{spec}'
            "</script></div>"
        )


@dataclass(frozen=True)
class Section:
    """One section of a report.

    Attributes
    ----------
    id : str
        Anchor of the section (``#modes``).
    title : str
    body_html : str
        The HTML fragment (figures included through :meth:`Figure.html`).
    figures : tuple of Figure
        The figures in ``body_html``, in order.
    data : mapping of str to object
        Source key -> the document (JSON-compatible) whose numbers the section shows.
    sources : mapping of str to tuple of str
        Source key -> the ``mountlab`` CLI arguments that print that document with ``--json``.
    files : mapping of str to str
        Source key -> the file the document was read from as it stands (a study's ``summary.json``),
        for documents no CLI command reprints.
    """

    id: str
    title: str
    body_html: str
    figures: tuple[Figure, ...] = ()
    data: Mapping[str, Any] = field(default_factory=dict)
    sources: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    files: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Report:
    """An HTML report: a title, header lines and sections. Immutable: :meth:`add` returns a new report.

    Example
    -------
    >>> page = Report("my mounts").add(section_a).add(section_b)   # doctest: +SKIP
    >>> page.write("out/report.html")                               # doctest: +SKIP
    """

    title: str
    sections: tuple[Section, ...] = ()

    def add(self, *sections: Section) -> Report:
        """A new report with ``sections`` appended (section ids must stay unique)."""
        ids = [s.id for s in (*self.sections, *sections)]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise ValueError(f"section ids must be unique; repeated: {', '.join(dup)}")
        return dataclasses.replace(self, sections=(*self.sections, *sections))

    @property
    def figures(self) -> tuple[Figure, ...]:
        return tuple(f for s in self.sections for f in s.figures)

    @property
    def data(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for section in self.sections:
            out.update(section.data)
        return out

    @property
    def sources(self) -> dict[str, list[str]]:
        return {key: list(argv) for s in self.sections for key, argv in s.sources.items()}

    @property
    def files(self) -> dict[str, str]:
        return {key: path for s in self.sections for key, path in s.files.items()}

    def html(self) -> str:
        """The whole page: plotly.js embedded once, no network access."""
        import jinja2
        from plotly.offline import get_plotlyjs

        ids = [f.div_id for f in self.figures]
        if len(set(ids)) != len(ids):
            raise ValueError("figure div ids must be unique within a report")
        folder = resources.files("mountlab.report") / "templates"
        env = jinja2.Environment(autoescape=False, undefined=jinja2.StrictUndefined)
        template = env.from_string((folder / "page.html.j2").read_text(encoding="utf-8"))
        payload = {
            "figure_count": len(ids),
            "figure_ids": ids,
            "sources": self.sources,
            "files": self.files,
            "data": self.data,
        }
        data_json = json.dumps(payload, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")
        return template.render(
            title=html.escape(self.title),
            sections=self.sections,
            figure_count=len(ids),
            data_json=data_json,
            plotly_js=get_plotlyjs(),
            css=(folder / "style.css").read_text(encoding="utf-8"),
            page_js=(folder / "page.js").read_text(encoding="utf-8"),
        )

    def write(self, path: str | Path) -> Path:
        """Write the page to ``path`` whole or not at all; returns the path."""
        from mountlab.errors import InputError
        from mountlab.io.results import write_atomic

        text = self.html()
        size = len(text.encode("utf-8"))
        if size > MAX_PAGE_BYTES:
            raise InputError(
                f"the report would be {size / 1e6:.1f} MB, more than the bound of {MAX_PAGE_BYTES / 1e6:.0f} MB; "
                "use fewer frequencies (--points) or a coarser time step (--dt)"
            )
        write_atomic(path, text)
        return Path(path)
