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

import gc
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
_STR_TAG, _INT_TAG, _FLOAT_TAG, _MERGE_TAG = (_TAG + n for n in ("str", "int", "float", "merge"))
_CONTAINER_TAGS = frozenset((_TAG + "seq", _TAG + "map"))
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
    # The cyclic garbage collector is paused while the document is composed and built: the parse makes
    # millions of small objects and no cycles, and a 1 MB file took twice as long with the collector
    # running (benchmarks/load.py). The collector's previous state is restored, also on an error.
    paused = gc.isenabled()
    gc.disable()
    try:
        return _parse_yaml(text, file)
    finally:
        if paused:
            gc.enable()


def _parse_yaml(text: str, file: str | None) -> Any:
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
    from ruamel.yaml.reader import ReaderError

    yaml = YAML(typ="safe", pure=False)
    try:
        node = yaml.compose(text)
        if node is not None and _RUAMEL_BREAKS.search(text):
            _fix_marks(node, text)
        return node
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = " ".join(str(exc.problem or "syntax error").split())
        if "another document" in problem:
            problem = (
                "the file holds more than one document (a second '---' or '...'); keep one document per file"
            )
        raise InputError(f"not valid YAML: {problem}", SourceLocation(file, _mark_line(text, mark))) from None
    except ReaderError as exc:
        raise InputError(
            f"not valid YAML: unacceptable character #x{exc.character:04x} (column "
            f"{exc.position - _line_start(text, exc.position) + 1}); special characters are not allowed, "
            "remove it",
            SourceLocation(file, _line_at(text, exc.position)),
        ) from None
    except RecursionError:
        raise InputError(
            f"the document nests deeper than {MAX_DEPTH} levels; flatten it", SourceLocation(file)
        ) from None
    except YAMLError as exc:
        first = " ".join((str(exc).strip().splitlines() or ["syntax error"])[0].split())
        raise InputError(f"not valid YAML: {first}", SourceLocation(file)) from None


_BREAK = re.compile(r"\r\n|\r|\n")
# Characters ruamel's reader counts as line breaks but YAML 1.2 does not.
_RUAMEL_BREAKS = re.compile("[\x85\u2028\u2029]")


def _fix_marks(root: Any, text: str) -> None:
    """Set the line (and column) of every node's start mark from its index, counting YAML 1.2 breaks."""
    stack = [root]
    seen: set[int] = set()
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        mark = node.start_mark
        index = getattr(mark, "index", None)
        if isinstance(index, int):
            mark.line = _line_at(text, index) - 1
            mark.column = index - _line_start(text, index)
        if node.id == "sequence":
            stack.extend(node.value)
        elif node.id == "mapping":
            for key, value in node.value:
                stack.extend((key, value))


def _line_at(text: str, index: int) -> int:
    """1-based line of ``text[index]``, counting only the line breaks of YAML 1.2 (\\n, \\r\\n, \\r)."""
    return len(_BREAK.findall(text, 0, max(index, 0))) + 1


def _line_start(text: str, index: int) -> int:
    return max(text.rfind("\n", 0, index), text.rfind("\r", 0, index)) + 1


def _mark_line(text: str, mark: Any) -> int | None:
    """The 1-based line of a ruamel mark (from its index where it has one: ruamel also breaks lines at
    \\x85, \\u2028 and \\u2029, YAML 1.2 does not)."""
    if mark is None:
        return None
    index = getattr(mark, "index", None)
    if isinstance(index, int) and 0 <= index <= len(text):
        return _line_at(text, index)
    return int(mark.line) + 1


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
        if str(node.tag) not in _CONTAINER_TAGS:
            raise self.fail(
                f"the tag {_shown_tag(node.tag)} is not supported; write a plain value", node, path
            )
        mark = node.start_mark
        lc = LineCol(mark.line, mark.column)
        build = self.build
        if kind == "sequence":
            items = LinedList()
            items.lc = lc
            lines = lc.items
            for index, child in enumerate(node.value):
                mark = child.start_mark
                lines.append((mark.line, mark.column))
                items.append(build(child, (path, index), depth + 1))
            return items
        if kind == "mapping":
            mapping = LinedDict()
            mapping.lc = lc
            for key_node, value_node in node.value:
                if key_node.id != "scalar":
                    raise self.fail("a key must be a plain name, not a mapping or a list", key_node, path)
                if key_node.tag == _MERGE_TAG:
                    raise self.fail("merge keys ('<<') are not supported; write the keys out", key_node, path)
                key = self.scalar(key_node, path)
                field = (path, str(key))
                if key in mapping:
                    raise self.fail(
                        f"duplicate key {short_repr(key)}; each key may appear once in a mapping (remove or rename one)",
                        key_node,
                        field,
                    )
                mark = key_node.start_mark
                lc.keys[key] = (mark.line, mark.column)
                mark = value_node.start_mark
                lc.values[key] = (mark.line, mark.column)
                mapping[key] = build(value_node, field, depth + 1)
            return mapping
        raise self.fail(f"unsupported YAML node {type(node).__name__}", node, path)

    def scalar(self, node: Any, path: Any) -> Any:
        text = str(node.value)
        tag = str(node.tag)
        if tag == _STR_TAG:
            return text
        if _DIGIT_RUN.search(text):
            raise self.fail(
                f"a number with more than {MAX_DIGITS} digits; write it with an exponent, e.g. 1.5e3",
                node,
                path,
            )
        if tag in (_INT_TAG, _FLOAT_TAG) and "_" in text:
            # YAML 1.1 (and ruamel) read '1_0' as 10: a typo would become another number.
            raise self.fail(
                f"{short_repr(text)} has a '_' inside the number; write the number with digits only, e.g. "
                f"{text.replace('_', '')} (or quote the text if it is a name)",
                node,
                path,
            )
        plain_text = text
        try:
            if tag == _INT_TAG:
                try:
                    return int(plain_text, 0)
                except ValueError:
                    return int(plain_text, 10)
            if tag == _FLOAT_TAG:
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
        raise self.fail(f"the tag {_shown_tag(tag)} is not supported; write a plain value", node, path)


def _shown_tag(tag: Any) -> str:
    """A tag as the file writes it (``!!python/object``), cut if long."""
    text = str(tag)
    return short_repr("!!" + text[len(_TAG) :] if text.startswith(_TAG) else text)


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
