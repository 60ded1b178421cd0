"""PBUSH, PBUSHT and TABLED1 of a deck as mountlab elements along a CBUSH's axes 1, 2, 3.

Per direction: K alone or with B is Kelvin-Voigt (k + c s); K with GE is hysteretic, k (1 + j GE). A
PBUSHT table (TKID, TBID, TGEID, frequency in cycles per deck time unit) makes the direction a measured
:class:`~mountlab.model.elements.Table` on the union of the tables' frequencies (Nastran's linear
interpolation between table points gives the values at the other tables' points); a direction without
a table of its kind keeps the PBUSH value. mountlab interpolates tables by PCHIP on log f, so between
the points the two programs differ; at the points they agree. Rotational rates K4-K6 (and B4-B6,
GE4-GE6) have no place in a mountlab mount: an error, or dropped with a warning (``ignore_rotational``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation
from mountlab.io.nastran._cards import Card, real_value
from mountlab.io.nastran._units import UnitSystem
from mountlab.model import limits
from mountlab.model.elements import Element, Hysteretic, KelvinVoigt, Table, TableRowError

__all__ = ["PropertyReader", "RotationalRatesWarning"]

FloatArray = NDArray[np.float64]

_KEYS = ("K", "B", "GE")


class RotationalRatesWarning(UserWarning):
    """Rotational CBUSH rates (K4-K6, B4-B6, GE4-GE6) were dropped (``ignore_rotational``)."""


@dataclass(frozen=True)
class _Table:
    x: FloatArray
    y: FloatArray
    card: Card


def _keyword_rows(card: Card) -> dict[str, tuple[list[str], int]]:
    """{keyword: (six value texts, 0-based line of the card)} of a PBUSH/PBUSHT."""
    rows: dict[str, tuple[list[str], int]] = {}
    n_lines = max(1, -(-len(card.fields) // 8))
    for line in range(n_lines):
        start = 1 if line == 0 else 8 * line
        key = card.text(start).upper()
        values = [card.text(start + 1 + j) for j in range(6)]
        if not key:
            if any(values):
                raise card.error(f"line {line + 1} has values but no keyword (K, B, GE, ...)")
            continue
        if key in rows:
            raise card.error(f"the keyword {key} appears twice")
        rows[key] = (values, line)
    return rows


class PropertyReader:
    """Elements of the CBUSH properties of one deck."""

    def __init__(
        self,
        pbush: dict[int, Card],
        pbusht: dict[int, Card],
        tables: dict[int, Card],
        units: UnitSystem,
        ignore_rotational: bool,
    ) -> None:
        self.pbush = pbush
        self.pbusht = pbusht
        self.tables = tables
        self.units = units
        self.ignore_rotational = ignore_rotational
        self._cache: dict[int, tuple[Element, Element, Element]] = {}

    def elements(self, pid: int, cbush: Card) -> tuple[Element, Element, Element]:
        if pid not in self._cache:
            card = self.pbush.get(pid)
            if card is None:
                raise cbush.error(f"property {pid} is not defined (no PBUSH {pid})", "PID")
            self._cache[pid] = self._build(card)
        return self._cache[pid]

    def _nominal(self, card: Card) -> dict[str, list[float]]:
        rows = _keyword_rows(card)
        for key in rows:
            if key not in (*_KEYS, "RCV", "M"):
                raise card.error(f"keyword {key} is not supported (K, B, GE and RCV are)")
        if "M" in rows and any(rows["M"][0]):
            raise card.error("CBUSH mass (M) is not supported: put the mass on the body's CONM2", "M")
        values: dict[str, list[float]] = {}
        for key in _KEYS:
            texts = rows.get(key, ([""] * 6, 0))[0]
            numbers = []
            for j, text in enumerate(texts):
                if not text:
                    numbers.append(0.0)
                    continue
                number = real_value(text)
                if number is None or not np.isfinite(number):
                    raise card.error(f"{text!r} is not a real number", f"{key}{j + 1}")
                if number < 0:
                    raise card.error(f"{number:g} is negative; mount rates must be >= 0", f"{key}{j + 1}")
                numbers.append(number)
            values[key] = numbers
        self._rotational(card, values)
        return values

    def _rotational(self, card: Card, values: dict[str, list[float]]) -> None:
        dropped = [(f"{key}{j + 1}", values[key][j]) for key in _KEYS for j in (3, 4, 5) if values[key][j]]
        if not dropped:
            return
        if not self.ignore_rotational:
            names = ", ".join(name for name, _ in dropped)
            raise card.error(
                f"rotational rates ({names}) cannot be represented: a mountlab mount has three "
                "translational elements; remove them, or drop them with --ignore-rotational (convert, export)"
            )
        translational = max(values["K"][:3])
        k_rot = [v for name, v in dropped if name.startswith("K")]
        if k_rot and translational > 0:
            # A rotational rate [force*length/rad] over a translational one [force/length] is a length
            # squared: its square root is the lever at which the rotational rate equals the translational.
            lever = np.sqrt(max(k_rot) / translational) * self.units.length
            size = (
                f"the largest, {max(k_rot):g}, equals the largest translational rate {translational:g} "
                f"times ({1e3 * lever:.4g} mm)^2"
            )
        else:
            size = "no translational stiffness to compare them with"
        warnings.warn(
            f"{card.file}:{card.line}: {card.label()}: dropped rotational rates "
            f"{', '.join(f'{n}={v:g}' for n, v in dropped)} (deck units); {size}",
            RotationalRatesWarning,
            stacklevel=2,
        )

    def _build(self, card: Card) -> tuple[Element, Element, Element]:
        values = self._nominal(card)
        u = self.units
        tables = self._table_ids(card.integer(0, "PID"))
        elements: list[Element] = []
        for j in range(3):
            k = values["K"][j] * u.stiffness
            c = values["B"][j] * u.damping
            ge = values["GE"][j]
            what = f"direction {j + 1}"
            if k > limits.MAX_STIFFNESS or c > limits.MAX_DAMPING:
                raise card.error(
                    f"K{j + 1} = {k:g} N/m or B{j + 1} = {c:g} N*s/m is beyond the bounds "
                    f"({limits.MAX_STIFFNESS:g} N/m, {limits.MAX_DAMPING:g} N*s/m); check --units"
                )
            if c and ge:
                raise card.error(
                    f"B{j + 1} and GE{j + 1} are both given; mountlab's elements have viscous or hysteretic "
                    "damping, not both: keep one",
                    what,
                )
            ids = {key: tables[key][j] for key in tables if tables[key][j]}
            if ids:
                elements.append(self._table_element(card, j, k, c, ge, ids))
            elif ge:
                elements.append(Hysteretic(k=k, loss_factor=ge))
            else:
                elements.append(KelvinVoigt(k=k, c=c))
        return elements[0], elements[1], elements[2]

    def _table_ids(self, pid: int) -> dict[str, list[int]]:
        card = self.pbusht.get(pid)
        if card is None:
            return {}
        rows = _keyword_rows(card)
        ids: dict[str, list[int]] = {}
        for key, (texts, _) in rows.items():
            if key not in _KEYS:
                raise card.error(
                    f"keyword {key} is not supported (K, B and GE tables of frequency are; KN is nonlinear)"
                )
            numbers = []
            for j, text in enumerate(texts):
                if text and not text.lstrip("+").isdigit():
                    raise card.error(f"{text!r} is not a table id", f"T{key}ID{j + 1}")
                numbers.append(int(text) if text else 0)
            if any(numbers[3:]):
                if not self.ignore_rotational:
                    raise card.error(
                        f"rotational tables (T{key}ID4-6) cannot be represented: a mountlab mount has three "
                        "translational elements; remove them, or drop them with --ignore-rotational (convert, export)"
                    )
                warnings.warn(
                    f"{card.file}:{card.line}: {card.label()}: dropped the rotational {key} tables "
                    f"{', '.join(str(n) for n in numbers[3:] if n)}",
                    RotationalRatesWarning,
                    stacklevel=2,
                )
            ids[key] = numbers
        return ids

    def _table(self, tid: int, owner: Card, what: str) -> _Table:
        card = self.tables.get(tid)
        if card is None:
            raise owner.error(f"table {tid} is not defined (no TABLED1 {tid})", what)
        for axis, index in (("XAXIS", 1), ("YAXIS", 2)):
            text = card.text(index).upper()
            if text not in ("", "LINEAR", "LOG"):
                raise card.error(f"{text!r} must be LINEAR or LOG", axis)
        pairs: list[tuple[float, float]] = []
        index = 8
        while True:
            x_text = card.text(index).upper()
            if x_text == "ENDT":
                break
            if index >= len(card.fields):
                raise card.error("has no ENDT; end the table with ENDT")
            if x_text == "SKIP" or card.text(index + 1).upper() == "SKIP":
                raise card.error("SKIP in a table is not supported; remove the skipped pair")
            pairs.append((card.real(index, f"x{len(pairs) + 1}"), card.real(index + 1, f"y{len(pairs) + 1}")))
            index += 2
        if not pairs:
            raise card.error("has no points; give pairs x1 y1 x2 y2 ... ENDT")
        x = np.array([p[0] for p in pairs]) * self.units.frequency
        y = np.array([p[1] for p in pairs])
        if np.any(np.diff(x) <= 0):
            raise card.error("the frequencies must increase from pair to pair")
        if x[0] <= 0:
            raise card.error(
                "starts at frequency 0; mountlab interpolates tables on log f: start at a frequency > 0"
            )
        return _Table(x, y, card)

    def _table_element(self, card: Card, j: int, k: float, c: float, ge: float, ids: dict[str, int]) -> Table:
        tables = {key: self._table(tid, card, f"T{key}ID{j + 1}") for key, tid in ids.items()}
        if "B" in tables and ("GE" in tables or ge):
            raise card.error(f"direction {j + 1} has both a B table and GE damping; keep one")
        if "GE" in tables and c:
            raise card.error(f"direction {j + 1} has both a GE table and B{j + 1}; keep one")
        f_hz = np.unique(np.concatenate([t.x for t in tables.values()]))

        def sample(key: str, nominal: float, scale: float) -> FloatArray:
            table = tables.get(key)
            if table is None:
                return np.full(f_hz.shape, nominal)
            return np.interp(f_hz, table.x, table.y) * scale  # Nastran's linear interpolation

        k_f = sample("K", k, self.units.stiffness)
        c_f = sample("B", c, self.units.damping)
        if "GE" in tables or ge:
            c_f = sample("GE", ge, 1.0) * k_f / (2 * np.pi * f_hz)
        first = next(iter(tables.values())).card
        source = f"TABLED1 {'/'.join(str(t) for t in ids.values())} ({first.file}:{first.line})"
        try:
            return Table(f_hz, k_f, c_f, extrapolate="error", source=source)
        except TableRowError as exc:
            raise InputError(
                f"direction {j + 1}: at {f_hz[exc.row]:.6g} Hz: {exc}",
                SourceLocation(first.file, first.line, first.label()),
            ) from None
