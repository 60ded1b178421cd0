"""The collect step: run the analyses a report shows, once, into one frozen object.

Section renderers take result objects and compute nothing; this is the only place that calls the
analyses, through the public :mod:`mountlab` namespace.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import mountlab

__all__ = ["FRF_METHOD_ORDER", "MODES_METHOD_ORDER", "ReportInputs", "ReportOptions", "collect"]

# Modes methods shown side by side (real, Method II, Method III) and FRF methods (I, II, III), in order;
# those an element does not support are left out. The last one supported is the richest.
MODES_METHOD_ORDER: tuple[str, ...] = ("real", "tf", "mechanical")
FRF_METHOD_ORDER: tuple[str, ...] = ("direct", "tf", "mechanical")


@dataclass(frozen=True)
class ReportOptions:
    """What the collect step computes (CLI options of ``mountlab report``).

    Attributes
    ----------
    fmin_hz, fmax_hz : float [Hz]
    points : int
        Log-spaced frequencies of the frequency responses.
    duration_s, dt_s : float [s]
        Impulse (and transient) response length and step.
    points_on_body : mapping of str to ndarray, shape (3,) [m], optional
        Body points whose response is shown (relative to the CG).
    """

    fmin_hz: float = 0.5
    fmax_hz: float = 100.0
    points: int = 400
    duration_s: float = 1.0
    dt_s: float = 1e-3
    points_on_body: Mapping[str, Any] | None = None


@dataclass(frozen=True, eq=False)
class ReportInputs:
    """Everything a report shows, computed once.

    Attributes
    ----------
    system : System
    file : str
        The system file as the user named it ("" for a system built in Python).
    sha256 : str
        SHA-256 of the file's bytes ("" without a file).
    options : ReportOptions
    modes : mapping of str to RealModes or ComplexModes
        By method, in :data:`MODES_METHOD_ORDER` (only the supported ones).
    static : StaticResponse or None
        None when the system has no excitation.
    frf : mapping of str to FrequencyResponse
        By method, in :data:`FRF_METHOD_ORDER`.
    impulse : TimeResponse or None
        None when no element has a time-domain model.
    transient : TimeResponse or None
        The response to a load history, when one was given.
    coupling : CouplingReport, BodiesCoupling or None
        None when the excitation has no torque; a BodiesCoupling for several bodies.
    fits : tuple of (str, FitResult)
        Fitted elements, labelled ``"MOUNT.AXIS"``.
    operating_points : tuple of OperatingPoint
        One per load case of the system that reached an equilibrium, in the file's order.
    study : StudyFolder or None
        A finished study's results folder (``--study DIR``).
    notes : tuple of str
        Why a section is missing or shortened.
    """

    system: Any
    file: str
    sha256: str
    options: ReportOptions
    modes: Mapping[str, Any]
    static: Any
    frf: Mapping[str, Any]
    impulse: Any
    transient: Any
    coupling: Any
    fits: tuple[tuple[str, Any], ...] = ()
    operating_points: tuple[Any, ...] = ()
    study: Any = None
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def richest_modes(self) -> str:
        return list(self.modes)[-1]


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def collect(
    system: Any,
    *,
    file: str | Path | None = None,
    options: ReportOptions | None = None,
    history: Any = None,
    fits: tuple[tuple[str, Any], ...] = (),
    study: Any = None,
) -> ReportInputs:
    """Run the analyses of a report.

    Parameters
    ----------
    system : System
    file : path, optional
        The system file (shown in the header with its SHA-256).
    options : ReportOptions, optional
    history : LoadHistory, optional
        A load history for the transient section.
    fits : tuple of (label, FitResult)
        Fitted elements to show.
    study : path or StudyFolder, optional
        The ``--out`` folder of a finished ``mountlab study`` (read with
        :func:`mountlab.io.study_folder.read_study_folder`), or its results already read.
    """
    from mountlab.analysis._common import refuse_receivers
    from mountlab.errors import InputError, MethodError, NumericalError
    from mountlab.io.study_folder import StudyFolder, read_study_folder

    # Its system, mode and coupling sections describe rigid bodies; a receiver would go unshown.
    refuse_receivers(system, "the report")
    opts = options or ReportOptions()
    notes: list[str] = []
    modes: dict[str, Any] = {}
    for method in MODES_METHOD_ORDER:
        try:
            modes[method] = mountlab.modes(system, method)
        except MethodError as exc:
            notes.append(f"modes by method {method} not shown: {exc}")
    f_hz: NDArray[np.float64] = np.geomspace(opts.fmin_hz, opts.fmax_hz, opts.points)
    frfs: dict[str, Any] = {}
    for method in FRF_METHOD_ORDER:
        try:
            frfs[method] = mountlab.frf(system, f_hz, method, points=opts.points_on_body)  # type: ignore[arg-type]
        except MethodError as exc:
            notes.append(f"frequency response by method {method} not shown: {exc}")
    try:
        static = mountlab.static(system)
    except (InputError, MethodError) as exc:  # MethodError: a base excitation, which is no load
        static = None
        notes.append(f"static response not shown: {exc}")
    try:
        impulse = mountlab.impulse(system, opts.duration_s, opts.dt_s, points=opts.points_on_body)
    except MethodError as exc:
        impulse = None
        notes.append(f"impulse response not shown: {exc}")
    transient = None
    if history is not None:
        transient = mountlab.transient(system, history, points=opts.points_on_body)
    try:
        # Several bodies: each body on its own mounts and the system's modes seen from it.
        coupling = mountlab.body_coupling(system) if system.n_bodies > 1 else mountlab.coupling(system)
    except (InputError, MethodError) as exc:
        coupling = None
        notes.append(f"coupling not shown: {exc}")
    points = []
    for case in system.load_cases:
        try:
            points.append(mountlab.operating_point(system, case.name))
        except (InputError, NumericalError) as exc:  # no equilibrium: the others are still shown
            notes.append(f"load case {case.name} not shown: {exc}")
    if study is not None and not isinstance(study, StudyFolder):
        study = read_study_folder(study)
    path = None if file is None else Path(file)
    return ReportInputs(
        system=system,
        file="" if path is None else str(file),
        sha256="" if path is None else _sha256(path),
        options=opts,
        modes=modes,
        static=static,
        frf=frfs,
        impulse=impulse,
        transient=transient,
        coupling=coupling,
        fits=tuple(fits),
        operating_points=tuple(points),
        study=study,
        notes=tuple(notes),
    )
