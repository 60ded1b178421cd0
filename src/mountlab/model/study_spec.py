"""Frozen inputs of a study (read from study files by ``mountlab.io.study_file``, run by ``mountlab.design``).

A study varies parameters of one system (tolerances, design of experiments), evaluates every variant with
one modes method and reports outputs, statistics, probabilities of meeting requirements and sensitivities.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from mountlab.errors import SourceLocation
from mountlab.model.system import System

__all__ = [
    "DISTRIBUTIONS",
    "MAX_GRID_LEVELS",
    "MAX_VARIANTS",
    "NORMAL_TRUNCATION_SIGMA",
    "PARAMETER_KINDS",
    "SAMPLERS",
    "FrfPeakOutput",
    "Parameter",
    "Requirement",
    "Sampler",
    "StudySpec",
    "Target",
]

# Most variants one study may have (the sample count, or the grid / corners / Saltelli row count): at
# about 60 output columns of 8 bytes, 10^7 variants are 5 GB of results.
MAX_VARIANTS = 10_000_000
# Most levels of one grid parameter.
MAX_GRID_LEVELS = 1_000
# Normal distributions are truncated at mean ± this many sigma (sampling maps the unit interval through
# the normal quantile function; the truncation keeps an endpoint of a QMC sequence finite, and it makes
# "a scale that can turn a rate negative" a check on the file, before any sample is drawn).
NORMAL_TRUNCATION_SIGMA = 6.0

SAMPLERS: tuple[str, ...] = ("random", "lhs", "sobol", "halton", "grid", "corners", "saltelli")
DISTRIBUTIONS: tuple[str, ...] = ("uniform", "normal")
PARAMETER_KINDS: tuple[str, ...] = ("scale", "offset")

TargetKind = Literal["element", "element_field", "position", "orientation", "mass", "inertia"]


@dataclass(frozen=True)
class Target:
    """One quantity of the system a parameter changes.

    Attributes
    ----------
    kind : str
        ``"element"`` (the whole element of ``mount``/``axis``: K(jω) times the factor),
        ``"element_field"`` (one parameter ``name`` of that element), ``"position"`` (component ``axis``
        0-2 of the mount's position), ``"orientation"`` (angle ``axis`` 0-2 about global X, Y, Z),
        ``"mass"`` or ``"inertia"`` (component ``name``, e.g. ``"xx"``) of the body.
    mount : int
        Mount index (0-based), -1 for the body.
    axis : int
        Element axis u, v, w (0-2), or the component of a position / orientation.
    name : str
        Element field or inertia component.
    """

    kind: TargetKind
    mount: int = -1
    axis: int = -1
    name: str = ""


@dataclass(frozen=True)
class Parameter:
    """One sampled column: a distribution mapped to a scale factor or an offset of its targets.

    Attributes
    ----------
    field : str
        The column name (the field path as written, with a wildcard expanded unless ``common``).
    kind : {"scale", "offset"}
        The value multiplies (scale, dimensionless) or is added to (offset, SI) each target.
    distribution : {"uniform", "normal"}
    low, high : float
        Uniform bounds (SI for offsets); for a normal distribution mean ∓ ``NORMAL_TRUNCATION_SIGMA`` σ.
    mean, sigma : float
        Normal parameters (uniform: the midpoint and the standard deviation (high − low)/√12).
    levels : int
        Grid levels (sampler ``grid``), equally spaced from ``grid_low`` to ``grid_high`` inclusive.
    grid_low, grid_high : float
        The grid's and corners' range: [low, high] for uniform, mean ± 2σ for normal.
    targets : tuple of Target
    """

    field: str
    kind: Literal["scale", "offset"]
    distribution: Literal["uniform", "normal"]
    low: float
    high: float
    mean: float
    sigma: float
    levels: int
    grid_low: float
    grid_high: float
    targets: tuple[Target, ...]


@dataclass(frozen=True)
class Sampler:
    """How the samples are drawn.

    Attributes
    ----------
    kind : {"random", "lhs", "sobol", "halton", "grid", "corners", "saltelli"}
        ``saltelli``: Saltelli's scheme (base samples A, B from a scrambled Sobol sequence and the D
        matrices A_B^(i)), ``samples`` × (D + 2) variants, for Sobol indices.
    samples : int
        Sample count (random, lhs, sobol, halton) or base sample count (saltelli); unused by grid, corners.
    seed : int
    """

    kind: Literal["random", "lhs", "sobol", "halton", "grid", "corners", "saltelli"]
    samples: int
    seed: int


@dataclass(frozen=True)
class FrfPeakOutput:
    """Peak of |H| of one body dof over a band, for the file's excitation.

    Attributes
    ----------
    name : str
        Column stem: ``frf_peak[NAME]``.
    dof : int
        0-5 (x, y, z, rx, ry, rz).
    f_low_hz, f_high_hz : float [Hz]
    points : int
        Log-spaced frequencies in the band; the largest is refined by a golden-section search between
        its neighbours.
    """

    name: str
    dof: int
    f_low_hz: float
    f_high_hz: float
    points: int


@dataclass(frozen=True)
class Requirement:
    """A bound on one output column: ``low <= value <= high`` (either may be infinite).

    Attributes
    ----------
    output : str
        The column name, e.g. ``"mode[rx].frequency_hz"``.
    low, high : float
        SI (Hz for frequencies).
    text : str
        The requirement as written, for reports.
    location : SourceLocation or None
        Where it stands in the study file (for errors found once the columns are known).
    """

    output: str
    low: float
    high: float
    text: str
    location: SourceLocation | None = None


@dataclass(frozen=True, eq=False)
class StudySpec:
    """A study: the nominal system, the method, the sampler, the parameters, outputs and requirements.

    Attributes
    ----------
    system : System
    method : str
        A modes method (``"real"``, ``"mechanical"``, ``"tf"``, ``"tf-paper"``), resolved from ``auto``.
    reference_frequency_hz : float
        Real modes only.
    sampler : Sampler
    parameters : tuple of Parameter
    outputs : tuple of str
        Among ``"modes"``, ``"ke_fractions"``, ``"roll_purity"``.
    frf_peaks : tuple of FrfPeakOutput
    requirements : tuple of Requirement
    source : str or None
        The study file.
    identity : str
        A digest of everything that determines the results (study file, system files, mountlab version).
    case : str or None
        A load case of the system: the study runs about the nominal design's operating point there.
    """

    system: System
    method: str
    reference_frequency_hz: float
    sampler: Sampler
    parameters: tuple[Parameter, ...]
    outputs: tuple[str, ...]
    frf_peaks: tuple[FrfPeakOutput, ...]
    requirements: tuple[Requirement, ...]
    source: str | None = None
    identity: str = ""
    case: str | None = None
