"""Parsing of YAML 1.2 (and JSON) and TOML documents with line information, shared by the file readers.

YAML is *composed* into ruamel.yaml nodes with marks, by :mod:`mountlab.io._fastyaml` for the plain
subset that system files use (about 1 s per 10 MB) and by ruamel.yaml's safe parser for anything else
(its C parser when ruamel.yaml.clib is installed), and the values are built here, so that

- every mapping and sequence carries the lines of its keys and items (``.lc``, as ruamel's round-trip
  containers, read by :class:`~mountlab.io._locate.Locator`);
- a duplicate key is an error at its second occurrence, with the dotted path of its mapping;
- input that would cost more than it says is refused before it is built: alias expansion beyond
  :data:`MAX_ALIAS_NODES` nodes (billion laughs), nesting deeper than :data:`MAX_DEPTH` levels, more
  than :data:`MAX_NODES` values, and numbers with more than :data:`~mountlab._units.MAX_DIGITS` digits.
"""

from __future__ import annotations

import math
import re
from typing import Any

from mountlab._units import MAX_DIGITS, short_repr
from mountlab.errors import InputError, SourceLocation

__all__ = ["MAX_ALIAS_NODES", "MAX_DEPTH", "MAX_NODES", "LinedDict", "LinedList", "parse_document", "plain"]

# Deepest nesting of mappings and sequences in a document.
MAX_DEPTH = 100
# Most nodes built a second time through aliases (a few shared mounts are fine; a billion laughs is not).
MAX_ALIAS_NODES = 10_000
# Most values in one document (a 20 MB file of short scalars holds a few million).
MAX_NODES = 5_000_000

_DIGIT_RUN = re.compile(rf"\d{{{MAX_DIGITS + 1},}}")
_TAG = "tag:yaml.org,2002:"
# Longest field path shown in a message (deeply nested paths are cut).
_FIELD_SHOWN = 60


class LineCol:
    """0-based (line, column) of a container, its keys, values and items (ruamel's ``.lc`` interface)."""

    __slots__ = ("col", "items", "keys", "line", "values")

    def __init__(self, line: int, col: int) -> None:
        self.line = line
        self.col = col
        self.keys: dict[Any, tuple[int, int]] = {}
        self.values: dict[Any, tuple[int, int]] = {}
        self.items: list[tuple[int, int]] = []

    def key(self, key: Any) -> tuple[int, int]:
        return self.keys[key]

    def value(self, key: Any) -> tuple[int, int]:
        return self.values[key]

    def item(self, index: int) -> tuple[int, int]:
        return self.items[index]


class LinedDict(dict[Any, Any]):
    """A dict with the lines of its keys and values."""

    lc: LineCol


class LinedList(list[Any]):
    """A list with the lines of its items."""

    lc: LineCol


def parse_document(text: str, fmt: str, file: str | None) -> Any:
    if fmt == "toml":
        from mountlab.io._toml import parse_toml

        return parse_toml(text, file)
    from mountlab.io._fastyaml import Unsupported, compose

    aliases = False
    try:
        node = compose(text)
    except (Unsupported, RecursionError):
        node = _compose_full(text, file)  # the full YAML parser for anything outside the fast subset
        aliases = True
    if node is None:
        return None
    return _Builder(file, aliases=aliases).build(node, None, 0)


def _compose_full(text: str, file: str | None) -> Any:
    from ruamel.yaml import YAML
    from ruamel.yaml.error import MarkedYAMLError, YAMLError

    yaml = YAML(typ="safe", pure=False)
    try:
        return yaml.compose(text)
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or "syntax error"
        raise InputError(
            f"not valid YAML: {problem}", SourceLocation(file, mark.line + 1 if mark else None)
        ) from None
    except RecursionError:
        raise InputError(
            f"the document nests deeper than {MAX_DEPTH} levels; flatten it", SourceLocation(file)
        ) from None
    except YAMLError as exc:
        raise InputError(f"not valid YAML: {exc}", SourceLocation(file)) from None


class _Builder:
    def __init__(self, file: str | None, *, aliases: bool = True) -> None:
        self.aliases = aliases  # False: the fast composer, which shares no nodes
        self.file = file
        self.seen: set[int] = set()
        self.count = 0
        self.again = 0

    def fail(self, message: str, node: Any, path: Any = None) -> InputError:
        field = _dotted(path)
        if field and len(field) > _FIELD_SHOWN:
            field = field[:_FIELD_SHOWN] + "..."
        return InputError(message, SourceLocation(self.file, node.start_mark.line + 1, field or None))

    def build(self, node: Any, path: Any, depth: int) -> Any:
        """Plain value of ``node``; ``path`` is a linked pair (parent path, key or index), or None."""
        self.count += 1
        if self.count > MAX_NODES:
            raise self.fail(f"the document holds more than {MAX_NODES} values; split it", node)
        if self.aliases and id(node) in self.seen:
            self.again += 1
            if self.again > MAX_ALIAS_NODES:
                raise self.fail(
                    f"aliases expand to more than {MAX_ALIAS_NODES} repeated values (an alias bomb?); "
                    "write the values out or use fewer aliases",
                    node,
                    path,
                )
        if self.aliases:
            self.seen.add(id(node))
        kind = node.id
        if kind == "scalar":
            return self.scalar(node, path)
        if depth >= MAX_DEPTH:
            raise self.fail(f"the document nests deeper than {MAX_DEPTH} levels; flatten it", node, path)
        lc = LineCol(node.start_mark.line, node.start_mark.column)
        if kind == "sequence":
            items = LinedList()
            items.lc = lc
            for index, child in enumerate(node.value):
                lc.items.append((child.start_mark.line, child.start_mark.column))
                items.append(self.build(child, (path, index), depth + 1))
            return items
        if kind == "mapping":
            mapping = LinedDict()
            mapping.lc = lc
            for key_node, value_node in node.value:
                if key_node.id != "scalar":
                    raise self.fail("a key must be a plain name, not a mapping or a list", key_node, path)
                if key_node.tag == _TAG + "merge":
                    raise self.fail("merge keys ('<<') are not supported; write the keys out", key_node, path)
                key = self.scalar(key_node, path)
                field = (path, str(key))
                if key in mapping:
                    raise self.fail(
                        f"duplicate key {short_repr(key)}; each key may appear once in a mapping (remove or rename one)",
                        key_node,
                        field,
                    )
                lc.keys[key] = (key_node.start_mark.line, key_node.start_mark.column)
                lc.values[key] = (value_node.start_mark.line, value_node.start_mark.column)
                mapping[key] = self.build(value_node, field, depth + 1)
            return mapping
        raise self.fail(f"unsupported YAML node {type(node).__name__}", node, path)

    def scalar(self, node: Any, path: Any) -> Any:
        text = str(node.value)
        tag = str(node.tag)
        if tag == _TAG + "str":
            return text
        if _DIGIT_RUN.search(text):
            raise self.fail(
                f"a number with more than {MAX_DIGITS} digits; write it with an exponent, e.g. 1.5e3",
                node,
                path,
            )
        plain_text = text.replace("_", "")
        try:
            if tag == _TAG + "int":
                try:
                    return int(plain_text, 0)
                except ValueError:
                    return int(plain_text, 10)
            if tag == _TAG + "float":
                lowered = plain_text.lower()
                if lowered.lstrip("+-") in (".inf", "inf"):
                    return -math.inf if lowered.startswith("-") else math.inf
                if lowered.lstrip("+-") in (".nan", "nan"):
                    return math.nan
                return float(plain_text)
        except ValueError:
            return text
        if tag == _TAG + "bool":
            return text.lower() == "true"
        if tag == _TAG + "null":
            return None
        raise self.fail(f"the tag {short_repr(tag)} is not supported; write a plain value", node, path)


def _dotted(path: Any) -> str:
    """``a.b[0].c`` from the linked path of :meth:`_Builder.build`."""
    parts: list[str] = []
    while path is not None:
        path, item = path
        parts.append(f"[{item}]" if isinstance(item, int) else f".{item}")
    return "".join(reversed(parts)).lstrip(".")


def plain(node: Any) -> Any:
    """Lined containers and scalars -> plain Python (keeps pydantic's error messages clean)."""
    if isinstance(node, dict):
        return {str(k): plain(v) for k, v in node.items()}
    if isinstance(node, list):
        return [plain(v) for v in node]
    return node
