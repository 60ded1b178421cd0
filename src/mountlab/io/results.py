"""Write results: all outputs of one command or none of them, with the user's umask.

:class:`OutputSet` is the transaction of one command. Each target is checked when it is added (a
regular file or a new name in an existing folder, not a symlink unless ``force``, not one of the
command's inputs, not given twice) and a temporary file is reserved beside it at once, which proves the
folder writable before anything is computed. Writers fill the temporary files; :meth:`OutputSet.commit`
gives each the mode the target has (a new file: ``0o666 & ~umask``) and renames them all; any failure
removes every temporary file and leaves every target as it was.

:func:`write_atomic` and :func:`atomic_path` write one file whole or not at all; while an
:class:`OutputSet` is active (``with outputs.active():``) and holds the path, they write into its
temporary file instead, so that every writer of the package joins the command's transaction.
"""

from __future__ import annotations

import contextlib
import contextvars
import csv
import io
import os
import stat
import tempfile
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mountlab.errors import InputError

if TYPE_CHECKING:
    from mountlab.analysis._frf import FrequencyResponse
    from mountlab.analysis._time import TimeResponse

__all__ = [
    "OutputSet",
    "atomic_path",
    "current_outputs",
    "frf_csv_text",
    "time_csv_text",
    "write_atomic",
]

DOF_UNITS = (("x", "m"), ("y", "m"), ("z", "m"), ("rx", "rad"), ("ry", "rad"), ("rz", "rad"))

_ACTIVE: contextvars.ContextVar[OutputSet | None] = contextvars.ContextVar("mountlab_outputs", default=None)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _new_file_mode() -> int:
    return 0o666 & ~_umask()


def _identity(path: str | Path) -> tuple[int, int] | None:
    try:
        info = os.stat(path)
    except OSError:
        return None
    return info.st_dev, info.st_ino


@dataclass
class _Target:
    option: str
    shown: str
    final: Path
    temp: Path
    mode: int | None  # the existing target's permission bits; None for a new file


class OutputSet:
    """The output files of one command, written all or nothing.

    Parameters
    ----------
    inputs : iterable of path
        The command's input files: no output may be one of them.
    force : bool
        Write through a symbolic link (to the file it points to) instead of refusing it.
    """

    def __init__(self, inputs: Iterable[str | Path] = (), *, force: bool = False) -> None:
        self._force = force
        self._inputs: dict[tuple[int, int], str] = {}
        self._targets: dict[Path, _Target] = {}
        self._done = False
        self._written: set[Path] = set()
        self.add_inputs(inputs)

    # -- checks -------------------------------------------------------------------------------------
    def add_inputs(self, paths: Iterable[str | Path]) -> None:
        """Record more inputs (e.g. the data files a system file read) and check the targets again."""
        for path in paths:
            ident = _identity(path)
            if ident is not None:
                self._inputs.setdefault(ident, str(path))
        for target in self._targets.values():
            self._check_not_input(target.option, target.shown, target.final)

    def _check_not_input(self, option: str, shown: str, final: Path) -> None:
        ident = _identity(final)
        if ident is not None and ident in self._inputs:
            self.discard()
            raise InputError(
                f"{option} {shown}: this is one of the command's inputs ({self._inputs[ident]}); "
                "write the results to another file"
            )

    def add(self, path: str | Path, option: str) -> None:
        """Check ``path`` as a target of ``option`` and reserve its temporary file.

        Raises
        ------
        InputError
            Empty name, a directory, device, FIFO or socket, a symlink (without ``force``), an input of
            the command, a name given twice, a missing or unwritable folder, or an unwritable file.
        """
        try:
            self._add(path, option)
        except InputError:
            self.discard()
            raise

    def _add(self, path: str | Path, option: str) -> None:
        shown = str(path)
        if not shown.strip() or shown == ".":
            raise InputError(f"{option}: the file name is empty; give a file name")
        final = Path(path)
        mode: int | None = None
        try:
            info = os.lstat(final)
        except FileNotFoundError:
            info = None
        except OSError as exc:
            raise InputError(f"{option} {shown}: cannot use this name: {exc.strerror}") from None
        if info is not None and stat.S_ISLNK(info.st_mode):
            if not self._force:
                raise InputError(
                    f"{option} {shown}: is a symbolic link; give --force to replace the file it points "
                    "to, or write to another name"
                )
            final = Path(os.path.realpath(final))
            try:
                info = os.stat(final)
            except FileNotFoundError:
                info = None  # a dangling link: its target is a new file
        if info is not None:
            if stat.S_ISDIR(info.st_mode):
                raise InputError(f"{option} {shown}: is a directory; give a file name")
            if not stat.S_ISREG(info.st_mode):
                raise InputError(
                    f"{option} {shown}: is not a regular file (a device, FIFO or socket); "
                    "give a regular file or a new name"
                )
            if not os.access(final, os.W_OK):
                raise InputError(f"{option} {shown}: the file is not writable; change its permissions")
            mode = stat.S_IMODE(info.st_mode)
        folder = final.parent
        if not folder.is_dir():
            raise InputError(
                f"{option} {shown}: the folder {str(folder)!r} does not exist; create it or write elsewhere"
            )
        key = Path(os.path.realpath(final))
        if key in self._targets:
            raise InputError(
                f"{option} {shown}: the same file is also given to {self._targets[key].option}; "
                "give each output its own file"
            )
        self._check_not_input(option, shown, final)
        try:
            fd, temp = tempfile.mkstemp(prefix=f".{final.name}.", suffix=".tmp", dir=folder)
        except OSError as exc:
            raise InputError(
                f"{option} {shown}: cannot write in the folder {str(folder)!r}: {exc.strerror}"
            ) from None
        os.close(fd)
        self._targets[key] = _Target(option, shown, final, Path(temp), mode)

    # -- writing ------------------------------------------------------------------------------------
    def temp_for(self, path: str | Path) -> Path | None:
        """The temporary file reserved for ``path``, or None if ``path`` is not a target."""
        target = self._targets.get(Path(os.path.realpath(path)))
        if target is None:
            return None
        self._written.add(target.final)  # handed to a writer: renamed at commit
        return target.temp

    def write_text(self, path: str | Path, text: str) -> None:
        """Fill the temporary file of ``path`` with ``text`` (UTF-8)."""
        temp = self.temp_for(path)
        if temp is None:
            raise KeyError(f"{path} is not an output of this command")
        temp.write_text(text, encoding="utf-8")

    def commit(self) -> None:
        """Give every temporary file its mode and rename them all onto their targets.

        If a rename fails, the targets already replaced are restored from hard-link backups.
        """
        if self._done:
            return
        self._done = True
        # A target that no writer asked for (e.g. a command that stopped with exit 1 before writing it)
        # is not created: renaming its empty temporary file would make an empty output.
        targets = [t for t in self._targets.values() if t.final in self._written]
        backups: list[tuple[Path, Path | None]] = []
        try:
            new_mode = _new_file_mode()
            for target in targets:
                os.chmod(target.temp, new_mode if target.mode is None else target.mode)
            for target in targets:
                backup: Path | None = None
                if target.mode is not None:
                    backup = target.temp.with_name(target.temp.name + ".bak")
                    with contextlib.suppress(OSError):
                        os.link(target.final, backup)
                os.replace(target.temp, target.final)
                backups.append((target.final, backup))
        except OSError as exc:
            for final, backup in reversed(backups):
                with contextlib.suppress(OSError):
                    if backup is None:
                        final.unlink()
                    else:
                        os.replace(backup, final)
            self._remove_temps()
            raise InputError(f"could not write the outputs ({exc}); no output was changed") from None
        for _, backup in backups:
            if backup is not None:
                with contextlib.suppress(OSError):
                    backup.unlink()
        self._remove_temps()  # the temporary files of targets that were never written

    def _remove_temps(self) -> None:
        for target in self._targets.values():
            target.temp.unlink(missing_ok=True)
            target.temp.with_name(target.temp.name + ".bak").unlink(missing_ok=True)

    def discard(self) -> None:
        """Remove every temporary file; no target is touched."""
        self._done = True
        self._remove_temps()

    @contextlib.contextmanager
    def active(self) -> Iterator[OutputSet]:
        """Make this the set that :func:`write_atomic` and :func:`atomic_path` write into; commit on
        normal exit, discard on an exception."""
        token = _ACTIVE.set(self)
        try:
            yield self
        except BaseException:
            self.discard()
            raise
        else:
            self.commit()
        finally:
            _ACTIVE.reset(token)


def current_outputs() -> OutputSet | None:
    """The active :class:`OutputSet`, if any."""
    return _ACTIVE.get()


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path to write ``path`` into.

    Inside an active :class:`OutputSet` that holds ``path``, this is its reserved temporary file (renamed
    when the set commits). Otherwise a temporary file beside ``path`` that replaces it on success (with
    the target's mode, or ``0o666 & ~umask`` for a new file) and is removed on error.
    """
    outputs = _ACTIVE.get()
    staged = None if outputs is None else outputs.temp_for(path)
    if staged is not None:
        yield staged
        return
    single = OutputSet()
    single.add(path, "output")
    temp = single.temp_for(path)
    assert temp is not None
    try:
        yield temp
    except BaseException:
        single.discard()
        raise
    single.commit()


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (see :func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def _series(
    result: FrequencyResponse | TimeResponse, forces: bool, points: bool
) -> list[tuple[str, str, np.ndarray]]:
    """(name, unit, values) of the CG dofs (``DOF`` for one body; ``BODY.DOF`` of every body for several),
    then the body points' x, y, z, then the mount forces'."""
    if len(result.body_names) == 1:
        series = [(name, unit, result.response[:, i]) for i, (name, unit) in enumerate(DOF_UNITS)]
    else:
        values = result.body_responses
        series = [
            (f"{body}.{name}", unit, values[:, b, i])
            for b, body in enumerate(result.body_names)
            for i, (name, unit) in enumerate(DOF_UNITS)
        ]
    groups = []
    if points:
        groups.append((result.point_names, "m", result.point_displacement))
    if forces:
        groups.append((result.mount_names, "N", result.mount_force))
    for names, unit, values in groups:
        for k, owner in enumerate(names):
            series.extend((f"{owner}.{axis}", unit, values[:, k, a]) for a, axis in enumerate("xyz"))
    return series


def _table_text(header: list[str], columns: list[np.ndarray]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    table = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    for row in table:
        writer.writerow([repr(float(v)) for v in row])
    return buffer.getvalue()


def frf_csv_text(result: FrequencyResponse, *, forces: bool = False, points: bool = False) -> str:
    """CSV of a frequency response; every header names its unit.

    Columns: ``f [Hz]``; ``x.re [m]``, ``x.im [m]``, ``x.abs [m]`` ... ``rz.abs [rad]`` (the CG response
    to the file's excitation; for several bodies ``BODY.x.re [m]`` ... of every body in turn); with ``points`` ``NAME.x.re [m]`` ... for every body point; with ``forces``
    ``MOUNT.x.re [N]`` ... (force each mount transmits to the base, global x, y, z).
    """
    header = ["f [Hz]"]
    columns: list[np.ndarray] = [np.asarray(result.f_hz, dtype=float)]
    for name, unit, values in _series(result, forces, points):
        z = np.asarray(values, dtype=complex)
        header += [f"{name}.re [{unit}]", f"{name}.im [{unit}]", f"{name}.abs [{unit}]"]
        columns += [z.real, z.imag, np.abs(z)]
    return _table_text(header, columns)


def time_csv_text(result: TimeResponse, *, forces: bool = False, points: bool = False) -> str:
    """CSV of a time response: ``t [s]``, ``x [m]`` ... ``rz [rad]`` (several bodies: ``BODY.x [m]`` ...
    of every body); with ``points`` ``NAME.x [m]`` ...;
    with ``forces`` ``MOUNT.x [N]`` ... (force each mount transmits to the base, global x, y, z)."""
    series = _series(result, forces, points)
    header = ["t [s]", *(f"{name} [{unit}]" for name, unit, _ in series)]
    return _table_text(header, [result.time_s, *(values for _, _, values in series)])
