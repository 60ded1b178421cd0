"""TOML with line information: tomllib for the values, a line scan for where each key stands.

tomllib gives neither the lines of values nor, in Python 3.11, the line of a syntax error as an
attribute; both are recovered here so that TOML errors name their line like YAML ones.
"""

from __future__ import annotations

import re
from typing import Any

from mountlab.errors import InputError, SourceLocation
from mountlab.io._yaml import LineCol, LinedDict, LinedList

__all__ = ["key_lines", "parse_toml"]

_AT_LINE = re.compile(r"\(at line (\d+), column (\d+)\)")
_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(
    r"^\s*((?:[A-Za-z0-9_-]+|\"[^\"]*\"|'[^']*')(?:\s*\.\s*(?:[A-Za-z0-9_-]+|\"[^\"]*\"|'[^']*'))*)\s*="
)
_INLINE_KEY = re.compile(r"(?:[{,]\s*)([A-Za-z0-9_-]+|\"[^\"]*\")\s*=")
# Strings and comments of TOML (multi-line forms first), blanked before numbers are looked for.
_STRING_OR_COMMENT = re.compile(
    r'"""(?:[^\\]|\\.)*?"""|\'\'\'.*?\'\'\'|"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\'|#[^\n]*', re.DOTALL
)
# A bare word of TOML outside strings: a key, a number, a boolean or a date.
_WORD = re.compile(r"[A-Za-z0-9_+\-.:]+")


def _parts(dotted: str) -> tuple[str, ...]:
    return tuple(
        p.strip().strip("\"'") for p in re.split(r"\.(?=(?:[^\"']*[\"'][^\"']*[\"'])*[^\"']*$)", dotted)
    )


def parse_toml(text: str, file: str | None) -> Any:
    import tomllib

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        message = str(exc.args[0] if exc.args else exc)
        line = getattr(exc, "lineno", None)
        match = _AT_LINE.search(message)
        if line is None and match:
            line = int(match.group(1))
        message = _AT_LINE.sub("", message).strip()
        raise InputError(f"not valid TOML: {message}", SourceLocation(file, line)) from None
    _refuse_underscore_numbers(text, file)
    return _attach(data, (), key_lines(text), 0)


def _refuse_underscore_numbers(text: str, file: str | None) -> None:
    """Refuse a number written with '_' between digits (``k = 1_0``). TOML reads it as 10, as YAML 1.1 and
    Python do; mountlab refuses it in every format, so that one typo does not become another number.

    Run on valid TOML only (after tomllib): there a bare word outside strings and comments is a key when
    ``=`` or ``.`` follows it or it stands in a table header (a line that opens with ``[`` outside any
    array), and a value (number, boolean, date) otherwise."""
    blank = _STRING_OR_COMMENT.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)
    depth = 0  # open arrays at the start of the line
    for number, line in enumerate(blank.split("\n"), start=1):
        header = depth == 0 and _HEADER.match(line) is not None and _KEY.match(line) is None
        depth += line.count("[") - line.count("]")
        if header:
            continue
        for word in _WORD.finditer(line):
            key = line[word.end() :].lstrip().startswith(("=", "."))
            if "_" in word.group(0) and not key and any(c.isdigit() for c in word.group(0)):
                value = word.group(0)
                raise InputError(
                    f"{value!r} has a '_' inside the number; write the number with digits only, e.g. "
                    f"{value.replace('_', '')}",
                    SourceLocation(file, number, _field_at(text, number - 1, line[: word.start()])),
                )


def _field_at(text: str, line: int, before: str) -> str | None:
    """The dotted path (``mounts[0].u.k``) of the last key written on 0-based ``line`` before a value."""
    keys = re.findall(r"([A-Za-z0-9_-]+)\s*=", before)
    if not keys:
        return None
    paths = [path for path, at in key_lines(text).items() if at == line and path and path[-1] == keys[-1]]
    if not paths:
        return keys[-1]
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in paths[-1]).lstrip(".")


def key_lines(text: str) -> dict[tuple[Any, ...], int]:
    """0-based line of each key path (array-of-tables entries as indices) found by a line scan."""
    lines: dict[tuple[Any, ...], int] = {}
    counts: dict[tuple[Any, ...], int] = {}
    current: tuple[Any, ...] = ()

    def resolve(names: tuple[str, ...]) -> tuple[Any, ...]:
        path: tuple[Any, ...] = ()
        for name in names:
            path = (*path, name)
            if path in counts:
                path = (*path, counts[path] - 1)
        return path

    for number, raw in enumerate(text.splitlines()):
        header = _HEADER.match(raw)
        if header and not _KEY.match(raw):
            names = _parts(header.group(2))
            if header.group(1) == "[[":
                base = (*resolve(names[:-1]), names[-1])
                counts[base] = counts.get(base, 0) + 1
                lines.setdefault(base, number)
                current = (*base, counts[base] - 1)
            else:
                current = resolve(names)
            lines.setdefault(current, number)
            continue
        key = _KEY.match(raw)
        if key:
            path = (*current, *_parts(key.group(1)))
            lines.setdefault(path, number)
            rest = raw[key.end() :]
            for inner in _INLINE_KEY.finditer(rest):
                lines.setdefault((*path, inner.group(1).strip('"')), number)
    return lines


def _attach(value: Any, path: tuple[Any, ...], lines: dict[tuple[Any, ...], int], default: int) -> Any:
    here = lines.get(path, default)
    if isinstance(value, dict):
        mapping = LinedDict()
        mapping.lc = LineCol(here, 0)
        for key, item in value.items():
            line = lines.get((*path, key), here)
            mapping.lc.keys[key] = (line, 0)
            mapping.lc.values[key] = (line, 0)
            mapping[key] = _attach(item, (*path, key), lines, line)
        return mapping
    if isinstance(value, list):
        items = LinedList()
        items.lc = LineCol(here, 0)
        for index, item in enumerate(value):
            line = lines.get((*path, index), here)
            items.lc.items.append((line, 0))
            items.append(_attach(item, (*path, index), lines, line))
        return items
    return value
