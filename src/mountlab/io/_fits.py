"""Fitted elements of system files (``fit:``), cached per data file, content and fit options.

Moved from :mod:`mountlab.io.system_file` (which re-exports these names) to keep that module under 600
lines.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mountlab.model.elements import Element
from mountlab.model.system import System

__all__ = ["fit_results", "fitted_element"]


# Fits by (data file, SHA-256 of its content, fit options): a fit runs once per process, file and content;
# the path is in the key so that a fit's recorded source is the file this system named.
_FIT_CACHE: dict[tuple[Any, ...], Any] = {}


def fit_results(system: System) -> tuple[tuple[str, Any], ...]:
    """The fits behind the fitted elements of ``system`` loaded in this process, as ("MOUNT.AXIS",
    FitResult) in mount order (for reports: the element keeps no reference to its data)."""
    by_element = {id(result.element): result for result in _FIT_CACHE.values()}
    return tuple((f"{m.name}.{a}", by_element[id(e)]) for m, a, e in system.elements() if id(e) in by_element)


def fitted_element(
    path: Path,
    model: str,
    order: int | None,
    branches: int | None,
    terms: str,
    band: tuple[float, float] | None,
    sheet: str | None,
) -> Element:
    """Fit (or take from the cache) the element for measured data in ``path``."""
    import hashlib

    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    key = (str(path.resolve()), digest, path.suffix.lower(), model, order, branches, terms, band, sheet)
    if key not in _FIT_CACHE:
        from mountlab.fitting import fit
        from mountlab.io.measured import read_measured

        data = read_measured(path, sheet=sheet)
        result = fit(data, model, order=order, branches=branches, terms=terms, f_range_hz=band)  # type: ignore[arg-type]
        _FIT_CACHE[key] = result
    return _FIT_CACHE[key].element
