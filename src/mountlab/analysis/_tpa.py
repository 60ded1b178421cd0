"""Transfer path analysis: every mount path's contribution to the receiver targets, and what-ifs.

:func:`paths` solves the coupled problem (the mounting system on its receivers), takes the force each
element attached to a receiver node applies to it (±K_j(jω) δ_j along the element's axis) and the
receiver's receptance from that node to each target, and returns their products,
c_t,j = H_t,n(j) d_j F_j (:mod:`mountlab.analysis._paths`), with the coupled target response. The sum
over the paths is the target response (nothing else loads a receiver).

Two ways to the coupled solution, which agree (tests/test_paths_modal.py):

- ``"fbs"``: LM-FBS of the source with each receiver's receptance (measured FRFs, or the modal
  synthesis of a modal receiver); the only way for a measured receiver;
- ``"modal"``: the assembled coupled system of Method I with the modal receiver's coordinates
  (:func:`mountlab.frf`), the receptance H_t,n from the receiver's modal synthesis.

A what-if (``scale={"front_left.w": 2.0}``) scales that element (:meth:`Element.scaled`) and solves the
coupled problem again: exact, not a sensitivity extrapolation.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._frf import check_frequency_grid
from mountlab.analysis._paths import BandRanking, path_contributions, rank_bands
from mountlab.errors import InputError, MethodError
from mountlab.model.system import AXES, System

__all__ = ["MAX_SCALE", "PathContributions", "paths", "scaled_system"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Largest what-if factor of one element (and smallest, 1/MAX_SCALE): a change of three decades is a
# different part, not a what-if.
MAX_SCALE = 1.0e3
PathsVia = Literal["auto", "fbs", "modal"]


@dataclass(frozen=True, eq=False)
class PathContributions:
    """Each mount path's contribution to each target, with the coupled target response.

    Attributes
    ----------
    f_hz : ndarray, shape (n_f,) [Hz]
    target_names : tuple of str
    paths : tuple of str
        ``"MOUNT.AXIS"`` (AXIS u, v, w) of every element attached to a receiver node.
    total : ndarray, shape (n_f, n_targets) complex [m per unit excitation]
        The coupled target responses.
    contributions : ndarray, shape (n_f, n_targets, n_paths) complex [m per unit excitation]
        c_t,j = H_t,n(j) d_j F_j; Σ_j c_t,j = total.
    element_force : ndarray, shape (n_f, n_paths) complex [N]
        Force each path's element applies to the receiver along its axis.
    scale : tuple of (str, float)
        The what-if factors applied (element, factor).
    via : {"fbs", "modal"}
        How the coupled problem was solved.
    """

    f_hz: FloatArray
    target_names: tuple[str, ...]
    paths: tuple[str, ...]
    total: ComplexArray
    contributions: ComplexArray
    element_force: ComplexArray
    scale: tuple[tuple[str, float], ...]
    via: str

    def target_index(self, name: str) -> int:
        if name not in self.target_names:
            raise InputError(f"no target {name!r}; the targets are: {', '.join(self.target_names)}")
        return self.target_names.index(name)

    def path_sum(self) -> ComplexArray:
        """Σ over the paths, shape (n_f, n_targets): equal to :attr:`total` to rounding."""
        return np.asarray(self.contributions.sum(axis=2), dtype=complex)

    def ranking(self, target: str, bands_hz: ArrayLike | None = None) -> BandRanking:
        """The paths of ``target`` ranked in bands (default octave bands; see :func:`rank_bands`)."""
        t = self.target_index(target)
        return rank_bands(self.f_hz, self.contributions[:, t], self.total[:, t], self.paths, bands_hz)

    def to_dict(self) -> dict[str, Any]:
        """``{"frequency_hz", "targets": {T: {"total": {re, im}, "paths": {MOUNT.AXIS: {re, im}}}}}``."""

        def cplx(values: ComplexArray) -> dict[str, list[float]]:
            return {"re": values.real.tolist(), "im": values.imag.tolist()}

        return {
            "frequency_hz": self.f_hz.tolist(),
            "targets": {
                name: {
                    "total": cplx(self.total[:, t]),
                    "paths": {p: cplx(self.contributions[:, t, j]) for j, p in enumerate(self.paths)},
                }
                for t, name in enumerate(self.target_names)
            },
        }


def scaled_system(system: System, scale: Mapping[str, float]) -> System:
    """The system with each named element (``"MOUNT.AXIS"``) scaled by its factor (a new object).

    Raises
    ------
    InputError
        An unknown element, or a factor that is not a finite number in [1/MAX_SCALE, MAX_SCALE].
    """
    labels = {f"{m.name}.{a}": (i, k) for i, m in enumerate(system.mounts) for k, a in enumerate(AXES)}
    changes: dict[int, dict[int, float]] = {}
    for label, factor in scale.items():
        if label not in labels:
            raise InputError(
                f"--scale {label}: no element {label!r}; name one as MOUNT.AXIS with AXIS u, v or w, e.g. "
                f"{next(iter(labels), 'front_left.w')}"
            )
        try:
            value = float(factor)
        except (TypeError, ValueError):
            value = math.nan  # refused below, naming the factor
        if not (math.isfinite(value) and 1.0 / MAX_SCALE <= value <= MAX_SCALE):
            raise InputError(
                f"--scale {label}={factor!r}: the factor must be a finite number from {1 / MAX_SCALE:g} to "
                f"{MAX_SCALE:g}"
            )
        i, k = labels[label]
        changes.setdefault(i, {})[k] = value
    mounts = list(system.mounts)
    for i, axes in changes.items():
        elements = list(mounts[i].elements)
        for k, value in axes.items():
            elements[k] = elements[k].scaled(value)
        mounts[i] = dataclasses.replace(mounts[i], elements=(elements[0], elements[1], elements[2]))
    return dataclasses.replace(system, mounts=tuple(mounts))


def _selected(system: System, targets: Sequence[str] | None) -> tuple[int, ...]:
    names = [t.name for t in system.targets]
    if not names:
        raise InputError(
            "the system has no targets; add e.g. 'targets: {seat_z: vehicle.seat.z}' (RECEIVER.NODE.AXIS)",
        )
    if isinstance(targets, str):  # one name, not its letters
        targets = [targets]
    if targets is None:
        return tuple(range(len(names)))
    unknown = [t for t in targets if t not in names]
    if unknown or not targets:
        raise InputError(
            f"no target {', '.join(map(repr, unknown)) or '(none given)'}; the targets are: {', '.join(names)}"
        )
    return tuple(names.index(t) for t in dict.fromkeys(targets))


def _has_measured(system: System) -> bool:
    return bool(getattr(system, "measured_receivers", ()))


def paths(
    system: System,
    frequency_hz: ArrayLike,
    targets: Sequence[str] | None = None,
    scale: Mapping[str, float] | None = None,
    *,
    via: PathsVia = "auto",
) -> PathContributions:
    """Transfer path contributions of every mount path to the receiver targets.

    Parameters
    ----------
    system : System
        With receivers (modal or measured), mounts at their nodes and ``targets``.
    frequency_hz : array_like, shape (n_f,) [Hz]
        Strictly increasing, non-negative; inside a measured receiver's grid; above 0 Hz for FBS of a
        mounting system that floats without its receivers.
    targets : sequence of str, optional
        Target names (default all).
    scale : mapping of str to float, optional
        What-if factors by element ``"MOUNT.AXIS"``: the coupled problem is solved again with them.
    via : {"auto", "fbs", "modal"}
        ``"auto"``: ``"modal"`` when every receiver is modal, else ``"fbs"`` (see the module notes).

    Returns
    -------
    PathContributions
    """
    f = np.array(check_frequency_grid(frequency_hz), dtype=float)
    chosen = _selected(system, targets)
    factors = dict(scale or {})
    solved = scaled_system(system, factors) if factors else system
    if solved.excitation.base is not None:
        raise InputError(
            "path analysis takes a load excitation (torque/force); base excitation is not supported"
        )
    if not np.any(solved.excitation.generalized):
        raise InputError("the system has no excitation; add 'excitation: {torque: [1 N*m, 0 N*m, 0 N*m]}'")
    if via not in ("auto", "fbs", "modal"):
        raise MethodError(f"unknown path method {via!r}; use auto, fbs or modal")
    if via == "modal" and _has_measured(solved):
        raise MethodError("a measured receiver couples by FBS only; use via='fbs' (or 'auto')")
    how = ("fbs" if _has_measured(solved) else "modal") if via == "auto" else via
    if how == "fbs":
        from mountlab.analysis._receiver_fbs import couple_by_fbs

        coupled = couple_by_fbs(solved, f)
        src = coupled.source
        attached = np.flatnonzero(src.receiver_element >= 0)
        h_tn, forces, total = coupled.h_target_nodes, coupled.element_force, coupled.targets
    else:
        from mountlab.analysis._receiver_modal import couple_modal

        src, h_tn, forces, total = couple_modal(solved, f)
        attached = np.flatnonzero(src.receiver_element >= 0)
    labels = tuple(f"{m.name}.{a}" for m in solved.mounts for a in AXES)
    sel = np.array(chosen, dtype=int)
    c = path_contributions(
        h_tn[:, sel], forces[:, attached], src.directions[attached], src.receiver_element[attached]
    )
    return PathContributions(
        f_hz=f,
        target_names=tuple(solved.targets[k].name for k in chosen),
        paths=tuple(labels[j] for j in attached),
        total=np.asarray(total[:, sel], dtype=complex),
        contributions=c,
        element_force=np.asarray(forces[:, attached], dtype=complex),
        scale=tuple(factors.items()),
        via=how,
    )
