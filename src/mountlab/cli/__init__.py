"""Command-line interface: a thin layer over the Python API.

Heavy imports (numpy, scipy, pint, matplotlib) happen inside the commands, so ``mountlab --help`` is
fast. Every :class:`~mountlab.errors.MountlabError` becomes one ``error: ...`` line and exit code 2.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from mountlab.cli._app import app
from mountlab.cli._util import EXIT_INPUT

# The command modules register their commands on ``app`` when imported, in this order (the order of
# ``mountlab --help``). Each imports only typer at the top; heavy imports happen inside the commands.
for _module in ("system", "responses", "paths", "design", "fit", "study", "nastran", "report"):
    import_module(f"mountlab.cli.{_module}")

__all__ = ["EXIT_INPUT", "app", "main"]


def _terminate(signum: int, frame: Any) -> None:
    """SIGTERM: unwind like Ctrl-C, so that the output transaction removes its temporary files."""
    raise SystemExit(128 + signum)


def main() -> None:
    """Console-script entry point (installs the SIGTERM handler; importing the package does not)."""
    import signal

    signal.signal(signal.SIGTERM, _terminate)
    app()
