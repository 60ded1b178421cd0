"""The package's layers (STYLE.md): data flows model -> assembly -> analysis -> design -> report/plotting,
with io and cli at the edges, and nothing downstream is imported upstream.

Every ``import mountlab.X`` / ``from mountlab.X import`` in the source tree is read from the syntax tree
(function-local imports included, so a cycle cannot hide in a local import); imports under
``if TYPE_CHECKING:`` are type annotations only and are allowed where noted.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "mountlab"

# Top-level modules and packages that count as the base of every layer.
BASE = {"errors", "_units", "signals"}
# What each layer may import (besides itself and BASE).
ALLOWED: dict[str, set[str]] = {
    "model": set(),
    "assembly": {"model"},
    "analysis": {"model", "assembly"},
    "design": {"model", "assembly", "analysis"},
    "fitting": {"model"},
    # io reads files into model objects (fitting a `fit:` element and checking free motions at load) and
    # writes result objects, whose types it names only for annotations.
    "io": {"model", "assembly", "fitting"},
    "plotting": {"model", "assembly", "analysis", "design", "fitting", "io"},
    "report": {"model", "assembly", "analysis", "design", "fitting", "io", "plotting"},
    "cli": {"model", "assembly", "analysis", "design", "fitting", "io", "plotting", "report"},
}
TYPE_ONLY: dict[str, set[str]] = {"io": {"analysis", "design"}, "fitting": set()}


def _layer(path: Path) -> str:
    rel = path.relative_to(SRC)
    return rel.parts[0].removesuffix(".py")


def _imports(tree: ast.Module) -> list[tuple[str, int, bool]]:
    """(imported top-level mountlab part, line, under TYPE_CHECKING) for every import in the module."""
    found: list[tuple[str, int, bool]] = []

    def visit(node: ast.AST, typing_only: bool) -> None:
        for child in ast.iter_child_nodes(node):
            guarded = typing_only
            if isinstance(child, ast.If):
                test = child.test
                name = test.id if isinstance(test, ast.Name) else getattr(test, "attr", None)
                if name == "TYPE_CHECKING":
                    for inner in child.body:
                        visit_one(inner, True)
                    for inner in child.orelse:
                        visit_one(inner, typing_only)
                    continue
            visit_one(child, guarded)

    def visit_one(node: ast.AST, typing_only: bool) -> None:
        modules: list[str] = []
        if isinstance(node, ast.Import):
            modules = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            modules = [node.module]
            if node.module == "mountlab":  # dunders (__version__) are the package's own, not a layer
                modules = [
                    f"mountlab.{alias.name}" for alias in node.names if not alias.name.startswith("__")
                ]
        for module in modules:
            parts = module.split(".")
            if parts[0] == "mountlab" and len(parts) > 1:
                found.append((parts[1], node.lineno, typing_only))
        visit(node, typing_only)

    visit(tree, False)
    return found


def _modules() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if _layer(p) in ALLOWED)


def test_every_package_has_a_layer() -> None:
    packages = {p.name for p in SRC.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert packages <= set(ALLOWED), f"give {sorted(packages - set(ALLOWED))} a place in ALLOWED"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_no_upstream_imports(path: Path) -> None:
    layer = _layer(path)
    allowed = ALLOWED[layer] | BASE | {layer}
    typing_ok = allowed | TYPE_ONLY.get(layer, set())
    tree = ast.parse(path.read_text(encoding="utf-8"))
    bad = [
        f"line {line}: mountlab.{target}"
        for target, line, typing_only in _imports(tree)
        if target not in (typing_ok if typing_only else allowed)
    ]
    assert not bad, f"{path.relative_to(SRC)} ({layer}) reaches downstream: {bad}"


def test_the_check_can_fail() -> None:
    """A module of the model layer that imports the analysis layer is caught."""
    tree = ast.parse("def f():\n    from mountlab.analysis._frf import frf\n")
    assert _imports(tree) == [("analysis", 2, False)]
    guarded = ast.parse("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import mountlab.design\n")
    assert _imports(guarded) == [("design", 3, True)]
