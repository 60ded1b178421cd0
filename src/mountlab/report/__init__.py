"""HTML reports: one self-contained offline page per system, with interactive plotly figures.

    inputs = mountlab.report.collect(system, file="powertrain.yaml")      # runs the analyses once
    page = mountlab.report.build(inputs)                                   # every section
    page.write("out/report.html")

or a page of one's own, from section renderers (each a function from result objects to a Section)::

    page = Report("mounts").add(modes_section(inputs, "powertrain.yaml"), static_section(inputs))

Needs the ``report`` extra (plotly, jinja2). The load-cases section appears when the system has load
cases (``collect`` solves each case's operating point), the study section when ``collect`` gets a study's
results folder (``study=DIR``, the ``--out`` of ``mountlab study``; reading it needs the ``study`` extra).
"""

from __future__ import annotations

from typing import Any

from mountlab.report._case_sections import load_cases_section
from mountlab.report._collect import ReportInputs, ReportOptions, collect
from mountlab.report._page import MAX_PAGE_BYTES, Figure, Report, Section
from mountlab.report._response_sections import fits_section, frf_section, modes_section, time_section
from mountlab.report._study_sections import study_section
from mountlab.report._system_sections import coupling_section, header_section, static_section, system_section

__all__ = [
    "MAX_PAGE_BYTES",
    "Figure",
    "Report",
    "ReportInputs",
    "ReportOptions",
    "Section",
    "build",
    "collect",
    "coupling_section",
    "fits_section",
    "frf_section",
    "header_section",
    "load_cases_section",
    "modes_section",
    "static_section",
    "study_section",
    "system_section",
    "time_section",
]


def build(
    inputs: ReportInputs,
    *,
    argv: tuple[str, ...] = (),
    point_args: tuple[str, ...] = (),
    input_csv: str | None = None,
) -> Report:
    """The full report of ``inputs``: header, system, static, load cases, modes, FRFs, time, coupling, fits,
    study (load cases, fits and study when there are any).

    ``point_args`` and ``input_csv`` are the CLI arguments (``--point ...``, the history CSV) that make the
    CLI print the same numbers; they are recorded in the page for the check of its numbers.
    """
    file = inputs.file
    title = f"{inputs.system.name or file or 'mounting system'}: mountlab report"
    sections: list[Any] = [
        header_section(inputs, argv),
        system_section(inputs),
        static_section(inputs),
        *(s for s in (load_cases_section(inputs),) if s is not None),
        modes_section(inputs, file),
        frf_section(inputs, file, point_args),
        time_section(inputs, file, point_args, input_csv),
        coupling_section(inputs),
    ]
    fits = fits_section(inputs)
    if fits is not None:
        sections.append(fits)
    study = study_section(inputs)
    if study is not None:
        sections.append(study)
    return Report(title).add(*sections)
