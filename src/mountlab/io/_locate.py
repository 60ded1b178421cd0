"""Map a field path (pydantic ``loc``) to a line in the parsed document and a readable dotted name."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from mountlab._units import FILE_OPT_IN_HINT, QuantityError, parse_quantity
from mountlab.errors import InputError, SourceLocation

__all__ = ["LocatedReader", "Locator"]


class Locator:
    """Finds lines of values in a parsed document (containers with `.lc` line maps: io._yaml, io._toml)."""

    def __init__(self, document: Any, file: str | None) -> None:
        self.document = document
        self.file = file

    def locate(self, loc: Sequence[str | int], skip: frozenset[str] = frozenset()) -> SourceLocation:
        """Location of ``loc``; items in ``skip`` (union tags) that are not keys of the data are dropped."""
        node = self.document
        line: int | None = 1 if _has_lines(node) else None
        names: list[str] = []
        items = list(loc)
        for position, item in enumerate(items):
            last = position == len(items) - 1
            if isinstance(item, int) and isinstance(node, list) and 0 <= item < len(node):
                line = _item_line(node, item, line)
                names.append(f"[{item}]")
                node = node[item]
                continue
            if isinstance(item, str) and item in skip and _sibling_follows(node, item, items[position + 1 :]):
                continue  # a union tag whose model also holds the keys written beside it (``curve:``)
            if isinstance(item, str) and isinstance(node, dict) and item in node:
                value = node[item]
                scalar = value is not None and not isinstance(value, dict | list)
                line = _key_line(node, item, line, value_line=scalar)
                names.append(("." if names else "") + item)
                node = value
                continue
            if isinstance(item, str) and item in skip:
                continue  # a union tag, not a key of the data
            if last:
                # A missing or unknown key: name it, keep the parent's line.
                names.append(("." if names else "") + str(item) if not isinstance(item, int) else f"[{item}]")
            # else: a path step that is not in the data (e.g. inside a converted value): stop descending.
            break
        return SourceLocation(file=self.file, line=line, field="".join(names) or None)


def _sibling_follows(node: Any, tag: str, rest: Sequence[str | int]) -> bool:
    """True when the step after ``tag`` is a key beside it in the data, not inside it: the element's
    tagged model (``hydraulic``) holds the axis keys written next to the tag (``curve``, ``scale_dynamic``)."""
    if not rest or not isinstance(node, dict) or not isinstance(rest[0], str):
        return False
    inner = node.get(tag)
    return rest[0] in node and not (isinstance(inner, dict) and rest[0] in inner)


def _has_lines(node: Any) -> bool:
    return hasattr(node, "lc")


def _key_line(node: Any, key: str, default: int | None, *, value_line: bool) -> int | None:
    lc = getattr(node, "lc", None)
    if lc is None:
        return default
    try:
        pos = lc.value(key) if value_line else lc.key(key)
    except (KeyError, TypeError, AttributeError):
        return default
    return int(pos[0]) + 1 if pos and pos[0] is not None else default


def _item_line(node: Any, index: int, default: int | None) -> int | None:
    lc = getattr(node, "lc", None)
    if lc is None:
        return default
    try:
        pos = lc.item(index)
    except (KeyError, TypeError, AttributeError, IndexError):
        return default
    return int(pos[0]) + 1 if pos and pos[0] is not None else default


class LocatedReader:
    """``error`` and ``quantity`` of a file reader that has a :class:`Locator` and an ``si`` flag (the
    spec and study readers): an :class:`InputError` at a field, and a quantity parsed with its unit."""

    locator: Locator
    si: bool

    def error(self, message: str, *loc: str | int) -> InputError:
        return InputError(message, self.locator.locate(loc))

    def quantity(self, value: Any, kind: str, *loc: str | int) -> float:
        try:
            return parse_quantity(value, kind, si=self.si, hint=FILE_OPT_IN_HINT)
        except QuantityError as exc:
            raise self.error(str(exc), *loc) from None
