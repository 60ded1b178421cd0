"""Parsing of YAML 1.2 (and JSON) and TOML documents with line information, shared by the file readers."""

from __future__ import annotations

from typing import Any

from mountlab.errors import InputError, SourceLocation

__all__ = ["parse_document", "plain"]


def parse_document(text: str, fmt: str, file: str | None) -> Any:
    if fmt == "toml":
        import tomllib

        try:
            return tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            line = getattr(exc, "lineno", None)
            raise InputError(
                f"not valid TOML: {exc.args[0] if exc.args else exc}", SourceLocation(file, line)
            ) from None
    from ruamel.yaml import YAML
    from ruamel.yaml.constructor import DuplicateKeyError
    from ruamel.yaml.error import MarkedYAMLError, YAMLError

    yaml = YAML(typ="rt")
    yaml.allow_duplicate_keys = False
    try:
        return yaml.load(text)
    except DuplicateKeyError as exc:
        mark = exc.problem_mark
        key = _duplicate_key_name(exc)
        parent = _mapping_path(text, exc.context_mark)
        field = f"{parent}.{key}" if parent else key
        raise InputError(
            f"duplicate key {key!r}; each key may appear once in a mapping (remove or rename one)",
            SourceLocation(file, mark.line + 1 if mark else None, field),
        ) from None
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or "syntax error"
        raise InputError(
            f"not valid YAML: {problem}", SourceLocation(file, mark.line + 1 if mark else None)
        ) from None
    except YAMLError as exc:
        raise InputError(f"not valid YAML: {exc}", SourceLocation(file)) from None


def _mapping_path(text: str, mark: Any) -> str:
    """Dotted path of the mapping that starts at ``mark`` (re-parsed with duplicates allowed)."""
    if mark is None:
        return ""
    from ruamel.yaml import YAML

    yaml = YAML(typ="rt")
    yaml.allow_duplicate_keys = True
    try:
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            document = yaml.load(text)
    except Exception:
        return ""

    def walk(node: Any, path: str) -> str | None:
        lc = getattr(node, "lc", None)
        if isinstance(node, dict):
            if lc is not None and (lc.line, lc.col) == (mark.line, mark.column):
                return path
            for key, value in node.items():
                found = walk(value, f"{path}.{key}" if path else str(key))
                if found is not None:
                    return found
        elif isinstance(node, list):
            for index, value in enumerate(node):
                found = walk(value, f"{path}[{index}]")
                if found is not None:
                    return found
        return None

    return walk(document, "") or ""


def _duplicate_key_name(exc: Exception) -> str:
    problem = getattr(exc, "problem", "") or ""
    if '"' in problem:
        return problem.split('"')[1]
    return problem.replace("found duplicate key", "").strip() or "?"


def plain(node: Any) -> Any:
    """ruamel containers and scalars -> plain Python (keeps pydantic's error messages clean)."""
    if isinstance(node, dict):
        return {str(k): plain(v) for k, v in node.items()}
    if isinstance(node, list):
        return [plain(v) for v in node]
    if isinstance(node, bool):
        return bool(node)
    if isinstance(node, int):
        return int(node)
    if isinstance(node, float):
        return float(node)
    if isinstance(node, str):
        return str(node)
    return node
