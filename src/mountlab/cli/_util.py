"""Machinery shared by the CLI commands: errors, option checks, outputs, limits, help rendering.

Kept apart from the command modules of :mod:`mountlab.cli` and free of heavy imports, so that
``mountlab --help`` imports neither numpy nor scipy nor pint.

Every command is wrapped by :func:`guard`, which

1. rejects every non-finite float option (``nan``, ``inf``) with one ``error:`` line naming the option;
2. checks every output target (``--csv``, ``--plot``, ``--out``, ``--output``, ``--uff``) before any work: a regular
   file or a new name in an existing, writable folder, not a symlink (unless ``--force``), not one of the
   command's inputs (the positional file, ``--input``, ``--spec``, the data file); and
3. runs the command inside an :class:`~mountlab.io.results.OutputSet`, so that all of its outputs are
   renamed into place together at the end, or none is (and none is changed) if anything fails;
4. turns every :class:`~mountlab.errors.MountlabError` into one ``error:`` line and exit code 2;
5. records the warnings the command raises (every ``UserWarning``, such as ``ActiveElementWarning``; other
   categories as the warning filters say) and prints each once as one ``warning: MESSAGE`` line on
   stderr; ``--json`` output lists them under ``"warnings"`` (see :func:`recorded_warnings`).
"""

from __future__ import annotations

import functools
import inspect
import math
import re
import typing
import warnings
from collections.abc import Callable
from contextvars import ContextVar
from pathlib import Path
from typing import Any, TypeVar

import typer
from typer.core import TyperCommand

__all__ = [
    "BYTES_PER_FREQUENCY",
    "BYTES_PER_SAMPLE",
    "EXIT_INPUT",
    "MAX_FREQUENCIES",
    "MAX_OPTION_MAGNITUDE",
    "MAX_TIME_SAMPLES",
    "MountlabTyper",
    "check_frequency_count",
    "check_sample_count",
    "check_sample_total",
    "commit_outputs",
    "console",
    "guard",
    "note_inputs",
    "parse_points",
    "recorded_warnings",
]

EXIT_INPUT = 2
F = TypeVar("F", bound=Callable[..., Any])

# Largest frequency grid of one command (frf, coupling). At about BYTES_PER_FREQUENCY per frequency
# (measured with tracemalloc on the bundled examples: ~1.7 kB for Method I with mount forces), the limit
# needs about 0.4 GB.
MAX_FREQUENCIES = 200_000
BYTES_PER_FREQUENCY = 2_000
# Largest number of time samples of one command (impulse, transient): ~2.5 kB per sample for a
# Method II transient, so about 2.5 GB at the limit (10 s at dt = 10 µs).
MAX_TIME_SAMPLES = 1_000_000
BYTES_PER_SAMPLE = 2_500

# Largest magnitude of any float option (SI or the unit its help names): far beyond any physical
# frequency, time, speed or load of a powertrain, and far below where products overflow to inf.
MAX_OPTION_MAGNITUDE = 1e12

# Parameters of a command that name its input files, and those that name its outputs.
INPUT_PARAMS = ("file", "data", "input_csv", "spec")
OUTPUT_PARAMS = ("csv", "plot", "out", "output", "uff")


def console(stderr: bool = False) -> Any:
    from rich.console import Console

    out = Console(stderr=stderr, soft_wrap=True, highlight=False)
    if not out.is_terminal:
        out.width = 160  # files and pipes: do not squeeze tables into 80 columns
    return out


def fail(message: str) -> typer.Exit:
    console(stderr=True).print(f"error: {message}", markup=False)
    return typer.Exit(EXIT_INPUT)


def _input_error(message: str) -> Exception:
    from mountlab.errors import InputError

    return InputError(message)


def _gigabytes(n_bytes: float) -> str:
    return f"{n_bytes / 1e9:.3g} GB" if n_bytes >= 1e8 else f"{n_bytes / 1e6:.3g} MB"


def check_frequency_count(points: int, option: str = "--points") -> None:
    """Refuse a frequency grid above :data:`MAX_FREQUENCIES`, before anything is allocated."""
    if points > MAX_FREQUENCIES:
        raise _input_error(
            f"{option} is {points}, more than the limit of {MAX_FREQUENCIES} frequencies; it would need "
            f"about {_gigabytes(points * BYTES_PER_FREQUENCY)} of memory "
            f"(~{BYTES_PER_FREQUENCY} bytes per frequency); give at most {MAX_FREQUENCIES}"
        )


def check_sample_count(duration_s: float, dt_s: float) -> None:
    """Refuse a time grid of more than :data:`MAX_TIME_SAMPLES` samples, before it is allocated."""
    if not (duration_s > 0 and dt_s > 0):
        return  # signals.time_grid explains these
    samples = duration_s / dt_s + 1
    if not math.isfinite(samples) or samples > MAX_TIME_SAMPLES:
        count = "too many" if not math.isfinite(samples) else f"{samples:.4g}"
        need = (
            ""
            if not math.isfinite(samples)
            else f"; it would need about {_gigabytes(samples * BYTES_PER_SAMPLE)}"
        )
        raise _input_error(
            f"--duration {duration_s:g} s with --dt {dt_s:g} s gives {count} samples, more than the limit "
            f"of {MAX_TIME_SAMPLES}{need} of memory (~{BYTES_PER_SAMPLE} bytes per sample); "
            "shorten --duration or raise --dt"
        )


def check_sample_total(samples: int, what: str) -> None:
    if samples > MAX_TIME_SAMPLES:
        raise _input_error(
            f"{what} has {samples} samples, more than the limit of {MAX_TIME_SAMPLES} (about "
            f"{_gigabytes(samples * BYTES_PER_SAMPLE)} of memory); resample it or shorten it"
        )


def parse_points(texts: list[str] | None) -> dict[str, list[float]] | None:
    """``--point NAME=X,Y,Z`` (lengths with units, e.g. ``front=400 mm,0,300 mm``) relative to the CG."""
    if not texts:
        return None
    from mountlab._units import QuantityError, parse_quantity, plain_float

    points: dict[str, list[float]] = {}
    for text in texts:
        name, sep, rest = text.partition("=")
        name = name.strip()
        parts = [p.strip() for p in rest.split(",")]
        if not sep or not name or len(parts) != 3:
            raise _input_error(
                f"--point {text!r}: write NAME=X,Y,Z with lengths relative to the CG, "
                "e.g. 'front=400 mm,0 mm,300 mm'"
            )
        if name in points:
            raise _input_error(f"--point {name!r} is given twice; give each point its own name")
        values = []
        for axis, part in zip("xyz", parts, strict=True):
            bare = plain_float(part)
            if bare is not None and bare != 0:
                raise _input_error(
                    f"--point {name}: {axis} = {part!r} has no unit; write e.g. '{part} mm' or '{part} m'"
                )
            try:
                value = parse_quantity(part, "length")
            except QuantityError as exc:
                raise _input_error(f"--point {name}: {axis} = {part!r}: {exc}") from None
            from mountlab.model.limits import MAX_POSITION

            if not abs(value) <= MAX_POSITION:
                raise _input_error(
                    f"--point {name}: {axis} = {part!r} is beyond the bound of {MAX_POSITION:g} m (1 km) "
                    "from the CG; check the unit"
                )
            values.append(value)
        points[name] = values
    return points


def parse_numbers(text: str, option: str, example: str) -> list[float]:
    """Comma-separated finite numbers, e.g. ``--harmonics 150,40,10``."""
    from mountlab._units import plain_float

    parsed = [plain_float(a) for a in text.split(",")]
    values = [v for v in parsed if v is not None]
    if len(values) != len(parsed):
        raise _input_error(
            f"{option} {text!r}: give numbers separated by commas (digits only, no '_', no empty entries), "
            f"e.g. {example}"
        )
    if not all(math.isfinite(v) for v in values):
        raise _input_error(f"{option} {text!r}: every value must be a finite number, e.g. {example}")
    return values


def _option_names(func: Callable[..., Any]) -> dict[str, str]:
    """Parameter name -> the option as the user writes it (``reference_frequency`` -> ``--reference-frequency``)."""
    try:
        hints = typing.get_type_hints(func, include_extras=True)
    except (NameError, TypeError):  # an annotation that cannot be evaluated: fall back to the names
        hints = {}
    names: dict[str, str] = {}
    for param in inspect.signature(func).parameters:
        decl = None
        for meta in getattr(hints.get(param), "__metadata__", ()):
            decls = getattr(meta, "param_decls", None) or ()
            decl = next((d for d in decls if d.startswith("--")), decl)
        names[param] = decl or "--" + param.replace("_", "-")
    return names


def _check_numbers(names: dict[str, str], kwargs: dict[str, Any]) -> None:
    for param, value in kwargs.items():
        if not isinstance(value, float):
            continue
        if not math.isfinite(value):
            raise _input_error(f"{names.get(param, param)} is {value}; give a finite number")
        if abs(value) > MAX_OPTION_MAGNITUDE:
            raise _input_error(
                f"{names.get(param, param)} is {value:g}, beyond the bound of {MAX_OPTION_MAGNITUDE:g} "
                f"for any number option (results would overflow); give a value within ±{MAX_OPTION_MAGNITUDE:g}"
            )


def _check_plot_target(path: Path) -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise _input_error(
            "--plot needs matplotlib; install mountlab with the plot extra: pip install 'mountlab[plot]'"
        ) from None
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise _input_error(f"--plot {path}: give a .png, .pdf or .svg file name")


def note_inputs(system: Any) -> None:
    """Add the files a system read (``System.input_files``) to the inputs no output may overwrite."""
    from mountlab.io.results import current_outputs

    outputs = current_outputs()
    if outputs is not None:
        outputs.add_inputs(getattr(system, "input_files", ()) or ())


def commit_outputs() -> None:
    """Rename the command's outputs into place now (before saying ``wrote ...``)."""
    from mountlab.io.results import current_outputs

    outputs = current_outputs()
    if outputs is not None:
        outputs.commit()


_WARNINGS: ContextVar[list[warnings.WarningMessage] | None] = ContextVar("mountlab_warnings", default=None)


def recorded_warnings() -> list[str]:
    """The distinct messages of the warnings the running command has raised so far, in order."""
    caught = _WARNINGS.get()
    return list(dict.fromkeys(str(w.message) for w in caught or ()))


def _print_warnings() -> None:
    out = console(stderr=True)
    for message in recorded_warnings():
        out.print(f"warning: {' '.join(message.split())}", markup=False)


def guard(func: F) -> F:
    """Checks, an all-or-nothing output transaction and one-line errors around a command (see above)."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from mountlab.errors import MountlabError

        try:
            names = _option_names(func)
            _check_numbers(names, kwargs)
            if kwargs.get("plot") is not None:
                _check_plot_target(Path(kwargs["plot"]))
            from mountlab.io.results import OutputSet

            inputs = [kwargs[p] for p in INPUT_PARAMS if kwargs.get(p) is not None]
            for param in INPUT_PARAMS:
                if isinstance(kwargs.get(param), Path) and str(kwargs[param]) == ".":  # '' arrives as '.'
                    shown = "the file" if param == "file" else names[param]
                    raise _input_error(
                        f"{shown}: the file name is empty (or '.', the current folder); give the path of a file"
                    )
            outputs = OutputSet(inputs, force=bool(kwargs.get("force", False)))
            for param in OUTPUT_PARAMS:
                if kwargs.get(param) is not None:
                    outputs.add(kwargs[param], names[param])
            pending: typer.Exit | None = None
            with outputs.active(), warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", UserWarning)  # recorded, printed once each below
                token = _WARNINGS.set(caught)
                try:
                    value = func(*args, **kwargs)
                except typer.Exit as exc:
                    if exc.exit_code == EXIT_INPUT:
                        raise
                    pending = exc  # e.g. exit 1 "goal not met": the results are still written
                finally:
                    _print_warnings()
                    _WARNINGS.reset(token)
        except MountlabError as exc:
            raise fail(str(exc)) from None
        if pending is not None:
            raise pending
        return value

    return wrapper  # type: ignore[return-value]


_MARKUP = re.compile(r"(\\*)(\[[a-z#/@][^[]*?])")


def escape_markup(text: str) -> str:
    """Escape rich markup (``[s]`` and ``[rpm]`` would be read as style tags and vanish from --help)."""

    def repl(match: re.Match[str]) -> str:
        backslashes, tag = match.groups()
        return f"{backslashes}{backslashes}\\{tag}"

    return _MARKUP.sub(repl, text)


def _number_options(params: list[Any]) -> dict[str, Any]:
    """Option name -> parameter, for the options whose values are numbers (int, float or lists of them)."""
    out: dict[str, Any] = {}
    for param in params:
        annotation = getattr(getattr(param, "type_descriptor", None), "annotation", None)
        if typing.get_origin(annotation) is list:
            annotation = typing.get_args(annotation)[0]
        if annotation in (int, float):
            out |= {opt: param for opt in (*param.opts, *param.secondary_opts) if opt.startswith("-")}
    return out


def refuse_underscore_numbers(params: list[Any], args: list[str]) -> None:
    """A usage error for a number option written with a '_' (``--fmin 1_0``): typer, like Python's
    ``float()``, would read it as 10."""
    numbers = _number_options(params)
    for i, token in enumerate(args):
        if token == "--":
            return
        name, eq, value = token.partition("=")
        if name in numbers and (eq or i + 1 < len(args)):
            text = value if eq else args[i + 1]
            if "_" in text:
                raise typer.BadParameter(
                    f"{text!r} has a '_' inside the number; write the number with digits only, e.g. "
                    f"{text.replace('_', '')}",
                    param=numbers[name],
                )


class EscapedCommand(TyperCommand):
    """A command whose help texts are shown literally: units in brackets survive rich rendering, and whose
    number options refuse a '_' inside a number (:func:`refuse_underscore_numbers`)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if self.help:
            self.help = escape_markup(self.help)
        for param in self.params:
            text = getattr(param, "help", None)
            if text:
                param.help = escape_markup(text)  # type: ignore[attr-defined]

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        refuse_underscore_numbers(self.params, args)
        return super().parse_args(ctx, args)


class MountlabTyper(typer.Typer):
    """typer.Typer whose commands escape rich markup in their help (see :class:`EscapedCommand`)."""

    def command(self, *args: Any, **kwargs: Any) -> Any:
        kwargs.setdefault("cls", EscapedCommand)
        return super().command(*args, **kwargs)
