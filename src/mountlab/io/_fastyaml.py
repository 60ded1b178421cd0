"""A fast composer for the plain subset of YAML that system files use, with ruamel's nodes and marks.

ruamel.yaml's pure-Python parser reads about 0.1 MB/s; this one reads the common subset (block
mappings and sequences, flow collections (also over several lines, so JSON), plain and quoted one-line
scalars, comments) tens
of times faster and builds the same nodes (tags from ruamel's own YAML 1.2 resolver), so that values,
lines and every check downstream are the same. Anything outside the subset (anchors, aliases, tags,
block scalars, multi-line quoted scalars, documents, tabs, escapes) raises
:class:`Unsupported`, and the caller composes the text with ruamel instead. So do, before any parsing,
characters where str methods and YAML disagree (:data:`_OUTSIDE`: control characters, tabs, and every
whitespace or line break other than space, ``\n`` and ``\r``, such as a no-break space, a form feed or
``\u2028``), empty entries of flow collections (``[1, , 2]``), ``?`` and ``:`` inside flow scalars, and
comments inside a flow collection over several lines. Lines are split on ``\n``, ``\r\n`` and ``\r``
only, as YAML does.
"""

from __future__ import annotations

import bisect
import re
from typing import Any

__all__ = ["Unsupported", "compose"]


class Unsupported(Exception):
    """The text uses YAML outside the fast subset: compose it with ruamel."""


_KEY = re.compile(
    r"""^(?:"([^"\\]*)"|'((?:[^']|'')*)'|([^\s\-?:,\[\]{}#&*!|>'"%@`][^:#]*?|-[^\s:#][^:#]*?))\s*:(?:\s+|$)"""
)
_START_BAD = set("&*!|>%@`")
# Characters the fast subset leaves to ruamel: C0 and C1 controls (tab included) except \n and \r,
# DEL, the BOM and non-characters, and the Unicode whitespace and line breaks that str.split, strip and
# splitlines treat as such but YAML does not (or treats otherwise).
_OUTSIDE = re.compile(
    "[\x00-\x09\x0b\x0c\x0e-\x1f\x7f-\xa0\u1680\u2000-\u200a\u2028\u2029\u202f\u205f\u3000\ufeff\ufffe\uffff]"
)
_LINE_BREAK = re.compile(r"\r\n|\r|\n")
# A plain scalar in a flow collection: up to , ] } or a ':' that ends a key (followed by space, , ] } or
# the end of the line).
_FLOW_PLAIN = re.compile(r"[^,\]}\[{:]*(?::(?![ ,\]}]|$)[^,\]}\[{:]*)*")


class Node:
    """A composed node with ruamel's interface: ``id`` (scalar, sequence, mapping), ``tag``, ``value``,
    and ``start_mark`` (itself: ``line`` and ``column``, 0-based)."""

    __slots__ = ("column", "id", "line", "tag", "value")

    def __init__(self, kind: str, tag: str, value: Any, line: int, column: int) -> None:
        self.id = kind
        self.tag = tag
        self.value = value
        self.line = line
        self.column = column

    @property
    def start_mark(self) -> Node:
        return self


_STR = "tag:yaml.org,2002:str"
# YAML limits an implicit (simple) key to 1024 characters; ruamel reports the error.
_MAX_SIMPLE_KEY = 1024


class _Composer:
    def __init__(self, text: str) -> None:
        from ruamel.yaml.resolver import VersionedResolver

        table = VersionedResolver(version=(1, 2)).versioned_resolver
        self.resolvers: dict[str, list[tuple[str, Any]]] = {
            key: [(str(tag), rx) for tag, rx in (table.get(key, []) + table.get(None, []))]
            for key in table
            if key is not None
        }
        self.tags: dict[str, str] = {}
        self.lines: list[tuple[int, int, str]] = []
        if _OUTSIDE.search(text):
            raise Unsupported("a control character, tab or special whitespace")
        # Lines with a comment (also comment-only lines): a flow collection over several lines that holds
        # one is left to ruamel.
        self.commented: list[int] = []
        for number, raw in enumerate(_LINE_BREAK.split(text)):
            stripped = raw.strip()
            if not stripped or stripped.startswith("#"):
                if stripped:
                    self.commented.append(number)
                continue
            if (stripped.startswith(("---", "...", "%")) and number == 0) or stripped in ("---", "..."):
                raise Unsupported("document markers")
            content = _strip_comment(raw)
            if len(content) < len(raw.rstrip()):
                self.commented.append(number)
            indent = len(raw) - len(raw.lstrip(" "))
            self.lines.append((number, indent, content.lstrip(" ")))
        self.pos = 0
        self.depth = 0

    def resolve(self, text: str) -> str:
        """The implicit tag of a plain scalar, by ruamel's YAML 1.2 resolver table (cached)."""
        tag = self.tags.get(text)
        if tag is None:
            tag = _STR
            for candidate, regexp in self.resolvers.get(text[:1], []):
                if regexp.match(text):
                    tag = candidate
                    break
            self.tags[text] = tag
        return tag

    # -- nodes
    def scalar(self, text: str, line: int, column: int, quoted: bool) -> Any:
        if quoted:
            tag = _STR
        else:
            if text and (text[0] in _START_BAD or text.startswith(("? ", "- ")) or text in ("?", "-")):
                raise Unsupported("special scalar")
            tag = self.resolve(text)
        return Node("scalar", tag, text, line, column)

    def compose(self) -> Any:
        if not self.lines:
            return None
        node = self.block(self.lines[0][1])
        if self.pos != len(self.lines):
            raise Unsupported("trailing content")
        return node

    def block(self, indent: int) -> Any:
        line, col, content = self.lines[self.pos]
        if col != indent:
            raise Unsupported("indentation")
        if content == "-" or content.startswith("- "):
            return self.sequence(indent)
        if _KEY.match(content):
            return self.mapping(indent)
        self.pos += 1
        return self.inline(content, line, col)

    def sequence(self, indent: int) -> Any:
        first_line, _, _ = self.lines[self.pos]
        items = []
        while self.pos < len(self.lines):
            line, col, content = self.lines[self.pos]
            if col != indent or not (content == "-" or content.startswith("- ")):
                break
            rest = content[1:].lstrip(" ")
            if not rest:
                self.pos += 1
                items.append(self.child(indent, line, col + 1))
                continue
            offset = col + len(content) - len(rest)
            self.lines[self.pos] = (line, offset, rest)
            items.append(self.block(offset))
        return Node("sequence", "tag:yaml.org,2002:seq", items, first_line, indent)

    def child(self, indent: int, line: int, column: int) -> Any:
        """The value that follows a key or dash with nothing after it on its line."""
        if self.pos < len(self.lines):
            col = self.lines[self.pos][1]
            if col > indent:
                return self.block(col)
        return Node("scalar", "tag:yaml.org,2002:null", "", line, column)

    def mapping(self, indent: int) -> Any:
        first_line = self.lines[self.pos][0]
        pairs = []
        while self.pos < len(self.lines):
            line, col, content = self.lines[self.pos]
            if col != indent:
                if col > indent:
                    raise Unsupported("indentation")
                break
            match = _KEY.match(content)
            if match is None:
                break
            key_text = match.group(1) if match.group(1) is not None else match.group(2)
            quoted = key_text is not None
            if match.group(2) is not None:
                key_text = match.group(2).replace("''", "'")
            if key_text is None:
                key_text = match.group(3).rstrip()
            if len(key_text) > _MAX_SIMPLE_KEY:
                raise Unsupported("a key longer than YAML allows")
            key = self.scalar(key_text, line, col, quoted)
            rest = content[match.end() :]
            self.pos += 1
            if rest:
                value = self.inline(rest, line, col + match.end())
            elif (
                self.pos < len(self.lines)
                and self.lines[self.pos][1] == indent
                and (self.lines[self.pos][2] == "-" or self.lines[self.pos][2].startswith("- "))
            ):
                value = self.sequence(indent)
            else:
                value = self.child(indent, line, col + match.end())
            pairs.append((key, value))
        return Node("mapping", "tag:yaml.org,2002:map", pairs, first_line, indent)

    # -- a value on one line, or a flow collection over several: a flow collection or a scalar
    def inline(self, text: str, line: int, column: int) -> Any:
        where = _Where(line, column)
        if text[:1] in "[{" and _open_brackets(text) > 0:
            depth = _open_brackets(text)
            parts = [text]
            length = len(text)
            while depth > 0:  # a flow collection continued on the next lines (e.g. JSON)
                if self.pos >= len(self.lines):
                    raise Unsupported("unclosed flow collection")
                next_line, next_col, content = self.lines[self.pos]
                self.pos += 1
                where.add(length + 1, next_line, next_col)
                parts.append(content)
                length += len(content) + 1
                depth += _open_brackets(content)
            first = bisect.bisect_left(self.commented, line)
            if first < len(self.commented) and self.commented[first] <= next_line:
                raise Unsupported("a comment inside a flow collection over several lines")
            text = " ".join(parts)
        node, end = self.flow(text, 0, where, block=True)
        if text[end:].strip():
            raise Unsupported("content after a value")
        return node

    def flow(self, text: str, i: int, where: _Where, *, block: bool = False) -> tuple[Any, int]:
        n = len(text)
        i = _skip(text, i)
        if i >= n:
            raise Unsupported("missing value")
        char = text[i]
        if char in "[{":
            if self.depth > 200:
                raise Unsupported("deep nesting")
            return self.collection(text, i, where)
        if char in "'\"":
            value, end = _quoted(text, i)
            return self.scalar(value, *where.at(i), True), end
        if block:
            value = text[i:].rstrip()
            if ": " in value or value.endswith(":") or " #" in value:
                raise Unsupported("mapping in a scalar")
            return self.scalar(value, *where.at(i), False), n
        match = _FLOW_PLAIN.match(text, i)
        end = match.end() if match else i
        if end < n and text[end] in "[{":
            raise Unsupported("bracket in a flow scalar")
        value = text[i:end].rstrip()
        if not value or ":" in value or "?" in value:
            raise Unsupported("an empty flow entry, or '?' or ':' in a flow scalar")
        return self.scalar(value, *where.at(i), False), end

    def collection(self, text: str, i: int, where: _Where) -> tuple[Any, int]:
        """A flow sequence ``[...]`` or mapping ``{...}`` starting at ``text[i]``."""
        mapping = text[i] == "{"
        close = "}" if mapping else "]"
        self.depth += 1
        start = i
        i += 1
        items: list[Any] = []
        while True:
            i = _skip(text, i)
            if i >= len(text):
                raise Unsupported("unclosed flow collection")
            if text[i] == close:
                i += 1
                break
            node, i = self.flow(text, i, where)
            if mapping:
                i = _skip(text, i)
                if i >= len(text) or text[i] != ":":
                    raise Unsupported("flow mapping key without value")
                value, i = self.flow(text, i + 1, where)
                items.append((node, value))
            else:
                items.append(node)
            i = _skip(text, i)
            if i < len(text) and text[i] == ",":
                i += 1
            elif not (i < len(text) and text[i] == close):
                raise Unsupported("flow collection")
        self.depth -= 1
        kind, tag = ("mapping", "tag:yaml.org,2002:map") if mapping else ("sequence", "tag:yaml.org,2002:seq")
        return Node(kind, tag, items, *where.at(start)), i


class _Where:
    """Line and column of an offset in a value joined from one or more lines."""

    __slots__ = ("columns", "lines", "starts")

    def __init__(self, line: int, column: int) -> None:
        self.starts = [0]
        self.lines = [line]
        self.columns = [column]

    def add(self, start: int, line: int, column: int) -> None:
        self.starts.append(start)
        self.lines.append(line)
        self.columns.append(column)

    def at(self, offset: int) -> tuple[int, int]:
        k = bisect.bisect_right(self.starts, offset) - 1 if len(self.starts) > 1 else 0
        return self.lines[k], self.columns[k] + offset - self.starts[k]


def _open_brackets(text: str) -> int:
    """Opening minus closing flow brackets outside quotes on one line."""
    depth = 0
    quote = ""
    for index, char in enumerate(text):
        if quote:
            if char == quote:
                quote = ""
        elif char in "'\"" and (index == 0 or text[index - 1] in " [{,:"):
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
    if quote:
        raise Unsupported("a quoted scalar over several lines")
    return depth


def _skip(text: str, i: int) -> int:
    while i < len(text) and text[i] == " ":
        i += 1
    return i


def _quoted(text: str, i: int) -> tuple[str, int]:
    quote = text[i]
    j = i + 1
    out = []
    while j < len(text):
        char = text[j]
        if quote == '"' and char == "\\":
            raise Unsupported("escape")
        if char == quote:
            if quote == "'" and j + 1 < len(text) and text[j + 1] == "'":
                out.append("'")
                j += 2
                continue
            return "".join(out), j + 1
        out.append(char)
        j += 1
    raise Unsupported("multi-line quoted scalar")


def _strip_comment(raw: str) -> str:
    """The line without its comment; quotes are followed where a quoted scalar can start."""
    if "#" not in raw:
        if "\\" in raw and '"' in raw:
            raise Unsupported("escape")
        return raw.rstrip()
    quote = ""
    for index, char in enumerate(raw):
        previous = raw[index - 1] if index else " "
        if quote:
            if char == quote:
                quote = ""
            elif quote == '"' and char == "\\":
                raise Unsupported("escape")
        elif char in "'\"" and previous in " [{,:":
            quote = char
        elif char == "#" and previous == " ":
            return raw[:index].rstrip()
    if quote:
        raise Unsupported("unclosed quote")
    return raw.rstrip()


def compose(text: str) -> Any:
    """Root node of ``text`` as ruamel would compose it, or :class:`Unsupported`."""
    return _Composer(text).compose()
