"""Nastran bulk data as cards: small-field, large-field and free-field lines, continuations, INCLUDE.

A deck is split into its executive and case control part (everything before ``BEGIN BULK``, if that line
is there) and its bulk data (until ``ENDDATA``). Each bulk entry becomes a :class:`Card` with its fields as
text, the file and line where it starts and the comment lines just before it, so that every later error
can name the card, its id and its line.

Field numbering follows the Quick Reference Guide: field 1 is the card name, fields 2-9 the data of the
first line; each continuation adds fields 2-9 of its own line. :meth:`Card.text` takes the 0-based index
into the data fields, ``8 * line + field - 2``.

Not supported (refused with the line): continuation lines that do not follow their parent (sorted by an
explicit continuation marker), and INCLUDE statements continued over several lines.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from mountlab.errors import InputError, SourceLocation
from mountlab.io._files import read_input_text

__all__ = ["DECK_LIMIT", "MAX_INCLUDE_DEPTH", "Card", "Deck", "components", "read_deck", "real_value"]

# Largest total size [bytes] of a deck with its INCLUDE files: a powertrain mount deck is a few kB; a
# deck of this size would be a vehicle model, which mountlab cannot represent anyway.
DECK_LIMIT = 50 * 1024 * 1024
# Deepest nesting of INCLUDE statements.
MAX_INCLUDE_DEPTH = 10

_REAL = re.compile(r"^([+-]?(?:\d+\.\d*|\.\d+|\d+\.?))(?:[eEdD]([+-]?\d+)|([+-]\d+))?$")
_INTEGER = re.compile(r"^[+-]?\d+$")
_INCLUDE = re.compile(r"^\s*include\s+(['\"])(.*?)\1\s*$", re.IGNORECASE)
_BEGIN_BULK = re.compile(r"^\s*begin\s+bulk\b", re.IGNORECASE)
_ENDDATA = re.compile(r"^\s*enddata\b", re.IGNORECASE)


def real_value(text: str) -> float | None:
    """A Nastran real (``1.5``, ``1.5+3``, ``1.5E3``, ``1.5D-3``, ``.5``, ``5.``), or None.

    A real needs a decimal point (Nastran reads ``280`` as an integer, not as a real).
    """
    t = text.strip()
    m = _REAL.match(t)
    if m is None or "." not in m.group(1):
        return None
    exponent = m.group(2) or m.group(3) or "0"
    return float(f"{m.group(1)}e{exponent}")


@dataclass(frozen=True)
class Card:
    """One bulk data entry.

    Attributes
    ----------
    name : str
        Upper case, without the large-field ``*``.
    fields : tuple of str
        The data fields (field 2 of the first line is index 0), stripped; blank fields are ``""``.
    file, line : str, int
        Where the card starts.
    comments : tuple of str
        The ``$`` comment lines just before the card, without the ``$``.
    """

    name: str
    fields: tuple[str, ...]
    file: str
    line: int
    comments: tuple[str, ...] = ()

    def text(self, index: int) -> str:
        return self.fields[index] if index < len(self.fields) else ""

    def label(self) -> str:
        """``CBUSH 12`` (the card and its id, the first field), or the name alone."""
        ident = self.text(0)
        return f"{self.name} {ident}" if ident else self.name

    def error(self, message: str, what: str | None = None) -> InputError:
        """An error at this card's line, naming the card, its id and (optionally) the field."""
        where = self.label() + (f" {what}" if what else "")
        return InputError(message, SourceLocation(file=self.file, line=self.line, field=where))

    def integer(self, index: int, what: str, default: int | None = None) -> int:
        text = self.text(index)
        if not text:
            if default is None:
                raise self.error("is blank; give an integer", what)
            return default
        if not _INTEGER.match(text):
            raise self.error(f"{text!r} is not an integer", what)
        return int(text)

    def optional_integer(self, index: int, what: str) -> int | None:
        return None if not self.text(index) else self.integer(index, what)

    def real(self, index: int, what: str, default: float | None = None) -> float:
        text = self.text(index)
        if not text:
            if default is None:
                raise self.error("is blank; give a real number (with a decimal point, e.g. 1.0)", what)
            return default
        value = real_value(text)
        if value is None:
            hint = f"; Nastran reads {text!r} as an integer: write {text}." if _INTEGER.match(text) else ""
            raise self.error(f"{text!r} is not a real number{hint}", what)
        if value != value or value in (float("inf"), float("-inf")):
            raise self.error(f"{text!r} is not a finite number", what)
        return value


def components(card: Card, index: int, what: str) -> str:
    """The sorted digits 1-6 of a component field (blank or 0: none)."""
    text = card.text(index) or "0"
    if not text.isdigit() or any(ch not in "0123456" for ch in text):
        raise card.error(f"{text!r} is not a component list (digits 1-6)", what)
    return "".join(sorted(set(text) - {"0"}))


@dataclass
class Deck:
    """The cards of a deck, its case control lines and every file it read."""

    cards: list[Card] = field(default_factory=list)
    case_control: list[tuple[str, str, int]] = field(default_factory=list)  # (text, file, line)
    files: list[str] = field(default_factory=list)
    total_bytes: int = 0


def _strip_comment(raw: str) -> tuple[str, str | None]:
    """(data part, comment text or None)."""
    at = raw.find("$")
    if at < 0:
        return raw, None
    return raw[:at], raw[at + 1 :].strip()


def _split_fixed(line: str, large: bool) -> tuple[str, list[str]]:
    line = line.expandtabs(8)
    first = line[:8]
    if large:
        data = [line[8 + 16 * i : 24 + 16 * i] for i in range(4)]
    else:
        data = [line[8 + 8 * i : 16 + 8 * i] for i in range(8)]
    return first, [d.strip() for d in data]


class _Reader:
    def __init__(self, allow_outside: bool) -> None:
        self.deck = Deck()
        self.allow_outside = allow_outside
        self.root: Path | None = None
        self.stack: list[Path] = []
        self.pending: list[str] = []
        self.current: tuple[str, list[str], str, int, tuple[str, ...]] | None = None

    def flush(self) -> None:
        if self.current is not None:
            name, data, file, line, comments = self.current
            self.deck.cards.append(Card(name, tuple(data), file, line, comments))
            self.current = None

    def read(self, path: Path, shown: str, bulk_only: bool) -> None:
        resolved = path.resolve()
        if resolved in self.stack:
            raise InputError("the file includes itself (INCLUDE cycle)", SourceLocation(file=shown))
        if len(self.stack) >= MAX_INCLUDE_DEPTH:
            raise InputError(
                f"INCLUDE files nested more than {MAX_INCLUDE_DEPTH} deep; flatten the deck",
                SourceLocation(file=shown),
            )
        text = read_input_text(path, DECK_LIMIT, shown, what="deck")
        self.deck.total_bytes += len(text)
        if self.deck.total_bytes > DECK_LIMIT:
            raise InputError(
                f"the deck and its INCLUDE files exceed {DECK_LIMIT // (1024 * 1024)} MB in all; "
                "reduce the deck to the powertrain and its mounts",
                SourceLocation(file=shown),
            )
        self.deck.files.append(str(resolved))
        self.stack.append(resolved)
        lines = text.splitlines()
        start = 0
        if not bulk_only:
            begin = next((i for i, t in enumerate(lines) if _BEGIN_BULK.match(t)), None)
            if begin is not None:
                for i in range(begin):
                    self.deck.case_control.append((lines[i], shown, i + 1))
                start = begin + 1
        for number in range(start, len(lines)):
            raw = lines[number]
            if _ENDDATA.match(raw):
                break
            self.line(raw, path, shown, number + 1)
        self.stack.pop()

    def include(self, target: str, path: Path, shown: str, number: int) -> None:
        self.flush()
        where = SourceLocation(file=shown, line=number, field="INCLUDE")
        child = Path(target)
        if not child.is_absolute():
            child = path.parent / child
        root = self.root if self.root is not None else path.parent
        if not self.allow_outside:
            inside = os.path.realpath(child)
            base = os.path.realpath(root)
            if os.path.commonpath([inside, base]) != base:
                raise InputError(
                    f"{target!r} is outside the deck's folder tree; move it inside or allow it "
                    "(mountlab.load(..., allow_outside=True), CLI --allow-outside)",
                    where,
                )
        shown_child = str(Path(shown).parent / target) if not Path(target).is_absolute() else target
        try:
            self.read(child, shown_child, bulk_only=True)
        except InputError as exc:
            if exc.location.file == shown_child and exc.location.line is None:
                raise InputError(f"{target!r}: {exc.message}", where) from None
            raise

    def line(self, raw: str, path: Path, shown: str, number: int) -> None:
        body, comment = _strip_comment(raw)
        if not body.strip():
            if comment is not None and raw.lstrip().startswith("$"):
                self.flush()
                self.pending.append(comment)
            return
        match = _INCLUDE.match(body)
        if match:
            self.include(match.group(2), path, shown, number)
            return
        if body.lstrip().upper().startswith("INCLUDE"):
            raise InputError(
                "write INCLUDE 'file' on one line, with the file name in quotes",
                SourceLocation(file=shown, line=number, field="INCLUDE"),
            )
        if "," in body:
            items = [t.strip() for t in body.split(",")]
            first, data = items[0], items[1:]
        else:
            head = body[:8].strip()
            first, data = _split_fixed(body, large=head.endswith("*") or head.startswith("*"))
            first = first.strip()
        continuation = first == "" or first[0] in "+*"
        large = first.endswith("*") or first.startswith("*")
        per_line = 4 if large else 8
        if len(data) > per_line + 1:
            raise InputError(
                f"{len(data)} data fields on one free-field line, more than {per_line}; continue the card "
                "on the next line",
                SourceLocation(file=shown, line=number, field=first or "continuation"),
            )
        data = (data + [""] * per_line)[:per_line]
        if continuation:
            if self.current is None:
                raise InputError(
                    "a continuation line without a card before it; continuations must follow their card",
                    SourceLocation(file=shown, line=number),
                )
            self.current[1].extend(data)
            return
        self.flush()
        name = first.rstrip("*").strip().upper()
        if not re.match(r"^[A-Z][A-Z0-9]*$", name):
            hint = (
                "; executive and case control (SOL, CEND, TITLE = ...) must come before a BEGIN BULK line"
                if " " in first.strip() or "=" in first or first.strip().upper() in ("CEND", "SOL")
                else ""
            )
            raise InputError(
                f"{first!r} is not a bulk data card name{hint}", SourceLocation(file=shown, line=number)
            )
        self.current = (name, list(data), shown, number, tuple(self.pending))
        self.pending = []


def read_deck(path: str | Path, *, allow_outside: bool = False, shown: str | None = None) -> Deck:
    """Split a deck (and its INCLUDE files) into cards.

    INCLUDE file names are relative to the including file and must lie inside the deck's folder tree
    unless ``allow_outside``. The deck with its includes may be at most :data:`DECK_LIMIT` bytes.
    """
    p = Path(path)
    reader = _Reader(allow_outside)
    reader.root = p.parent
    reader.read(p, str(path) if shown is None else shown, bulk_only=False)
    reader.flush()
    return reader.deck
