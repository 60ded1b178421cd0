"""Read a study file (YAML) into a :class:`~mountlab.model.study_spec.StudySpec`.

::

    system: park_singh_sec52_hydraulic.yaml     # relative to the study file
    method: mechanical                          # a modes method, as for `modes` (default auto)
    sampler: {kind: sobol, samples: 65536, seed: 7}   # random | lhs | sobol | halton | grid | corners | saltelli
    parameters:
      - {field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}
      - {field: "mounts[*].u", kind: scale, distribution: uniform, low: 0.85, high: 1.15, common: true}
      - {field: "mounts[2].position.z", kind: offset, distribution: uniform, low: -3 mm, high: 3 mm}
      - {field: "body.mass", kind: scale, distribution: uniform, low: 0.97, high: 1.03}
    outputs: [modes, roll_purity, {frf_peak: {dof: rx, band: [5 Hz, 60 Hz]}}]
    requirements:
      - {output: "mode[rx].frequency", within: [18 Hz, 26 Hz]}
      - {output: "roll_purity", above: 0.9}

Fields: ``mounts[SEL].AXIS`` (the whole element, scale only), ``mounts[SEL].AXIS.PARAM`` (one element
parameter such as ``k``, ``c``, ``k_r``, ``m_M``), ``mounts[SEL].position.X``,
``mounts[SEL].orientation.X`` (offset only), ``body.mass``, ``body.inertia.XX``; SEL is a 0-based index,
a quoted mount name (``mounts['front']``) or ``*``; AXIS is u, v, w or ``*``; X is x, y, z (or ``*``
for positions). Scales are bare factors; offsets, uniform bounds and normal means of an offset carry
units like the system file (a bare number is an error unless ``units: SI``).
Every problem is an :class:`~mountlab.errors.InputError` naming the file, line and field.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import math
import re
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel

from mountlab._units import short_repr
from mountlab.errors import InputError, SourceLocation
from mountlab.io._files import SYSTEM_FILE_LIMIT, read_input_text
from mountlab.io._locate import LocatedReader, Locator
from mountlab.io._study_ranges import ELEMENT_FIELDS, check_inertia_box, check_reach, check_targets
from mountlab.io._study_sampler import study_sampler
from mountlab.io._study_schema import MODELS, ParameterSpec, PeakSpec, RequirementSpec, StudyFile
from mountlab.io._validation import first_error, validation_message
from mountlab.io._yaml import parse_document, plain
from mountlab.model.study_spec import (
    MAX_GRID_LEVELS,
    NORMAL_TRUNCATION_SIGMA,
    FrfPeakOutput,
    Parameter,
    Requirement,
    StudySpec,
    Target,
)
from mountlab.model.system import AXES, DOF_NAMES, System

__all__ = ["load_study", "loads_study", "study_schema"]

# Most parameters of one study, and most frequencies of one FRF peak output.
MAX_PARAMETERS = 100
MAX_PEAK_POINTS = 20_000
# Highest frequency of a study (the reference frequency of real modes, an FRF peak's band) [Hz].
MAX_FREQUENCY_HZ = 1.0e6
INERTIA_COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")
SIMPLE_OUTPUTS = ("modes", "ke_fractions", "roll_purity", "static")


def study_schema() -> dict[str, Any]:
    """JSON Schema of the study file."""
    return StudyFile.model_json_schema()


def load_study(path: str | Path, *, samples: int | None = None, allow_outside: bool = False) -> StudySpec:
    """Read and check a study file and the system file it names.

    Parameters
    ----------
    path : path
    samples : int, optional
        Replaces the sampler's ``samples`` (e.g. a smaller run of the same study).
    allow_outside : bool
        Let the system file (and its data files) lie outside the study file's folder tree.

    Raises
    ------
    InputError
        With file, line and field of the first problem found.
    """
    shown = str(path)
    text = read_input_text(path, SYSTEM_FILE_LIMIT, shown, what="study file")
    return loads_study(
        text, file=shown, folder=Path(path).parent, samples=samples, allow_outside=allow_outside
    )


def loads_study(
    text: str,
    *,
    file: str | None = None,
    folder: str | Path = ".",
    samples: int | None = None,
    allow_outside: bool = False,
) -> StudySpec:
    """Build a :class:`StudySpec` from the text of a study file; ``system`` is relative to ``folder``."""
    document = parse_document(text, "yaml", file)
    locator = Locator(document, file)
    if not isinstance(document, dict):
        raise InputError(
            "the study file must hold a mapping with 'system', 'sampler' and 'parameters' at the top level",
            SourceLocation(file=file, line=1),
        )
    spec = _validate(document, locator)
    return _Builder(locator, file, Path(folder), allow_outside).build(spec, text, samples)


def _validate(document: Any, locator: Locator) -> StudyFile:
    from pydantic import ValidationError

    try:
        return StudyFile.model_validate(plain(document))
    except ValidationError as exc:
        error, loc = first_error(exc)
        if loc and loc[0] == "outputs" and len(loc) > 2:
            loc = loc[:2]  # a union member's tag: point at the output
            return_msg = (
                f"an output is one of {', '.join(SIMPLE_OUTPUTS)} or "
                "{frf_peak: {dof: DOF, band: [LOW, HIGH], points: N}}"
            )
            raise InputError(return_msg, locator.locate(loc)) from None
        raise InputError(_message(error, loc), locator.locate(loc)) from None


def _message(error: Any, loc: tuple[Any, ...]) -> str:
    model: type[BaseModel] = StudyFile
    if len(loc) > 1 and str(loc[0]) in MODELS:
        model = MODELS[str(loc[0])]
    return validation_message(error, loc, model.model_fields)


_MOUNT_FIELD = re.compile(
    r"^mounts\[\s*(\*|\d+|'[^']*'|\"[^\"]*\")\s*\]\.(u|v|w|\*|position|orientation)(?:\.([A-Za-z_][A-Za-z_0-9]*|\*))?$"
)
_BODY_FIELD = re.compile(r"^body\.(mass|inertia\.(xx|yy|zz|xy|xz|yz))$")
_FORMS = (
    "mounts[I].u|v|w|*, mounts[I].AXIS.PARAM (k, c, k_r, c_r, m_M, c_M, k_M, k0, loss_factor), "
    "mounts[I].position.x|y|z|*, mounts[I].orientation.x|y|z, body.mass or body.inertia.xx..yz "
    "(I: a 0-based index, a quoted name or *)"
)
_OUTPUT_NAME = re.compile(
    r"^(mode\[[^\]]+\]|frf_peak\[[^\]]+\])\.([a-z_]+)$|^(roll_purity)$|^(static\[[^\]]+\]\.[^.]+\.[uvw])$"
)


class _Builder(LocatedReader):
    def __init__(self, locator: Locator, file: str | None, folder: Path, allow_outside: bool) -> None:
        self.si = False
        self.locator = locator
        self.file = file
        self.folder = folder
        self.allow_outside = allow_outside

    # -- system -------------------------------------------------------------------------------------
    def system(self, name: str) -> tuple[System, list[str]]:
        from mountlab.io.system_file import load

        if not name.strip():
            raise self.error("the system file name is empty; give the path of a system file", "system")
        path = (self.folder / name).resolve()
        if not self.allow_outside:
            root = self.folder.resolve()
            if root not in path.parents and path != root:
                raise self.error(
                    f"the system file {name!r} lies outside the study file's folder; move it there or "
                    "pass --allow-outside",
                    "system",
                )
        if not path.is_file():
            raise self.error(f"no system file {name!r} beside the study file (looked for {path})", "system")
        from mountlab.io.nastran import NASTRAN_SUFFIXES

        if path.suffix.lower() in NASTRAN_SUFFIXES:  # a deck names no units
            raise self.error(
                f"{name!r} is a Nastran deck, which carries no units (and study has no --units): convert the "
                f"deck to a system file first with `mountlab convert {name} --units U -o system.yaml` and "
                "name that file here",
                "system",
            )
        system = load(path, allow_outside=self.allow_outside)
        return system, list(system.input_files) or [str(path)]

    # -- parameters ---------------------------------------------------------------------------------
    def mounts(self, selector: str, system: System, at: tuple[str | int, ...]) -> list[int]:
        n = len(system.mounts)
        if selector == "*":
            return list(range(n))
        if selector[0] in "'\"":
            name = selector[1:-1]
            names = [m.name for m in system.mounts]
            if name not in names:
                close = difflib.get_close_matches(name, names, n=1)
                hint = f"did you mean {close[0]!r}? " if close else ""
                raise self.error(
                    f"no mount named {name!r}; {hint}the mounts are {', '.join(repr(x) for x in names)}",
                    *at,
                )
            return [names.index(name)]
        index = int(selector)
        if not 0 <= index < n:
            raise self.error(
                f"mount index {index} matches nothing: the system has {n} mounts, mounts[0] to mounts[{n - 1}]",
                *at,
            )
        return [index]

    def targets(self, spec: ParameterSpec, system: System, i: int) -> tuple[list[tuple[str, Target]], str]:
        """The (column name, target) pairs a field matches, and the dimension of an offset."""
        at = ("parameters", i, "field")
        text = spec.field.strip()
        body = _BODY_FIELD.match(text)
        if body:
            if body.group(1) == "mass":
                return [(text, Target("mass"))], "mass"
            return [(text, Target("inertia", name=str(body.group(2))))], "inertia"
        match = _MOUNT_FIELD.match(text)
        if not match:
            raise self.error(f"cannot read the field {short_repr(text)}; write one of {_FORMS}", *at)
        selector, part, sub = match.group(1), match.group(2), match.group(3)
        indices = self.mounts(selector, system, at)

        def column(m: int, rest: str) -> str:
            return f"mounts[{m}].{rest}"

        if part in ("position", "orientation"):
            if sub is None or sub not in ("x", "y", "z", "*") or (part == "orientation" and sub == "*"):
                allowed = "x, y or z" + (" (or *)" if part == "position" else "")
                article = "an" if part == "orientation" else "a"
                raise self.error(f"{article} {part} field ends in .{allowed}, e.g. mounts[0].{part}.z", *at)
            comps = [0, 1, 2] if sub == "*" else ["xyz".index(sub)]
            kind: Literal["position", "orientation"] = "position" if part == "position" else "orientation"
            pairs = [(column(m, f"{part}.{'xyz'[c]}"), Target(kind, m, c)) for m in indices for c in comps]
            return pairs, "length" if part == "position" else "angle"
        axes = [0, 1, 2] if part == "*" else [AXES.index(part)]
        if sub is None:
            pairs = [(column(m, AXES[a]), Target("element", m, a)) for m in indices for a in axes]
            return pairs, ""
        if sub not in ELEMENT_FIELDS:
            close = difflib.get_close_matches(sub, list(ELEMENT_FIELDS), n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise self.error(
                f"unknown element parameter {sub!r}; {hint}use one of {', '.join(ELEMENT_FIELDS)}", *at
            )
        pairs = []
        for m in indices:
            for a in axes:
                element = system.mounts[m].elements[a]
                names: set[str] = (
                    {f.name for f in dataclasses.fields(element)}
                    if dataclasses.is_dataclass(element)
                    else set()
                )
                if sub in names:
                    pairs.append((column(m, f"{AXES[a]}.{sub}"), Target("element_field", m, a, sub)))
        if not pairs:
            kinds = sorted({system.mounts[m].elements[a].kind for m in indices for a in axes})
            raise self.error(
                f"the field matches nothing: no {', '.join(kinds)} element it names has a parameter {sub!r}",
                *at,
            )
        return pairs, ELEMENT_FIELDS[sub]

    def parameter(self, spec: ParameterSpec, system: System, i: int, default_levels: int) -> list[Parameter]:
        at: tuple[str | int, ...] = ("parameters", i)
        pairs, dimension = self.targets(spec, system, i)
        kinds = {t.kind for _, t in pairs}
        if spec.kind == "offset" and kinds & {"element"}:
            raise self.error(
                "a whole element can only be scaled (kind: scale); to offset one of its parameters name "
                "it, e.g. mounts[0].w.k",
                *at,
                "kind",
            )
        if spec.kind == "scale" and kinds & {"orientation"}:
            raise self.error("an orientation angle can only be offset (kind: offset)", *at, "kind")
        unit_kind = "dimensionless" if spec.kind == "scale" else dimension
        given = {k for k in ("low", "high", "mean", "sigma") if getattr(spec, k) is not None}
        if spec.distribution == "uniform":
            for key in ("low", "high"):
                if key not in given:
                    raise self.error(
                        f"a uniform distribution needs 'low' and 'high'; '{key}' is missing", *at
                    )
            extra = given - {"low", "high"}
            if extra:
                raise self.error(
                    f"'{sorted(extra)[0]}' belongs to a normal distribution; a uniform one takes low and high",
                    *at,
                    sorted(extra)[0],
                )
            low = self.quantity(spec.low, unit_kind, *at, "low")
            high = self.quantity(spec.high, unit_kind, *at, "high")
            if not low < high:
                raise self.error(f"'low' must be below 'high', got {low:g} and {high:g} (SI)", *at, "high")
            mean, sigma = 0.5 * (low + high), (high - low) / math.sqrt(12.0)
            grid_low, grid_high = low, high
        else:
            if "sigma" not in given:
                raise self.error("a normal distribution needs 'sigma' (and optionally 'mean')", *at)
            extra = given & {"low", "high"}
            if extra:
                raise self.error(
                    f"'{sorted(extra)[0]}' belongs to a uniform distribution; a normal one takes mean and sigma",
                    *at,
                    sorted(extra)[0],
                )
            default_mean = 1.0 if spec.kind == "scale" else 0.0
            mean = default_mean if spec.mean is None else self.quantity(spec.mean, unit_kind, *at, "mean")
            sigma = self.quantity(spec.sigma, unit_kind, *at, "sigma")
            if not sigma > 0:
                raise self.error(f"sigma must be positive, got {sigma:g}", *at, "sigma")
            low = mean - NORMAL_TRUNCATION_SIGMA * sigma
            high = mean + NORMAL_TRUNCATION_SIGMA * sigma
            grid_low, grid_high = mean - 2.0 * sigma, mean + 2.0 * sigma
        check_reach(spec, unit_kind, low, high, at, self.error)
        check_targets(spec, pairs, system, low, high, at, self.error)
        levels = default_levels if spec.levels is None else spec.levels
        if not 2 <= levels <= MAX_GRID_LEVELS:
            raise self.error(f"levels must be 2 to {MAX_GRID_LEVELS}, got {levels}", *at, "levels")
        groups = [pairs] if spec.common or len(pairs) == 1 else [[p] for p in pairs]
        return [
            Parameter(
                field=spec.field.strip() if len(groups) == 1 else group[0][0],
                kind=spec.kind,
                distribution=spec.distribution,
                low=low,
                high=high,
                mean=mean,
                sigma=sigma,
                levels=levels,
                grid_low=grid_low,
                grid_high=grid_high,
                targets=tuple(t for _, t in group),
            )
            for group in groups
        ]

    # -- outputs and requirements -------------------------------------------------------------------
    def peak(self, spec: PeakSpec, i: int) -> FrfPeakOutput:
        at = ("outputs", i, "frf_peak")
        if spec.dof not in DOF_NAMES:
            raise self.error(f"unknown dof {spec.dof!r}; use one of {', '.join(DOF_NAMES)}", *at, "dof")
        lo, hi = (self.quantity(v, "frequency", *at, "band", j) for j, v in enumerate(spec.band))
        if not 0 < lo < hi:
            raise self.error(f"a band needs 0 < low < high, got [{lo:g} Hz, {hi:g} Hz]", *at, "band")
        if not hi <= MAX_FREQUENCY_HZ:
            raise self.error(
                f"the band reaches {hi:g} Hz; keep it at or below {MAX_FREQUENCY_HZ:g} Hz (check the unit)",
                *at,
                "band",
                1,
            )
        if not 3 <= spec.points <= MAX_PEAK_POINTS:
            raise self.error(f"points must be 3 to {MAX_PEAK_POINTS}, got {spec.points}", *at, "points")
        name = spec.dof if spec.name is None else spec.name
        if not re.fullmatch(r"[A-Za-z0-9_\-]+", name):
            raise self.error(f"a peak name is letters, digits, _ and -, got {short_repr(name)}", *at, "name")
        return FrfPeakOutput(
            name=name, dof=DOF_NAMES.index(spec.dof), f_low_hz=lo, f_high_hz=hi, points=spec.points
        )

    def requirement(self, spec: RequirementSpec, i: int, peaks: list[FrfPeakOutput]) -> Requirement:
        at = ("requirements", i)
        text = spec.output.strip()
        match = _OUTPUT_NAME.match(text)
        if not match:
            raise self.error(
                f"cannot read the output {short_repr(text)}; name a column such as 'mode[rx].frequency_hz', "
                "'roll_purity' or 'frf_peak[rx].magnitude'",
                *at,
                "output",
            )
        if match.group(4):
            stem, quantity = match.group(4), ""
        else:
            stem, quantity = (match.group(1), match.group(2)) if match.group(1) else ("roll_purity", "")
        aliases = {"frequency": "frequency_hz", "damping": "damping_ratio"}
        quantity = aliases.get(quantity, quantity)
        output = stem if not quantity else f"{stem}.{quantity}"
        if quantity == "frequency_hz":
            kind = "frequency"
        elif stem.startswith("static["):
            kind = "length"  # a mount deflection
        elif quantity == "magnitude":
            # The unit follows the peak's dof (a rotation in rad), not its name (a peak may be named).
            name = stem[len("frf_peak[") : -1]
            named = {p.name: p.dof for p in peaks}
            if name not in named:
                listed = (
                    ", ".join(f"frf_peak[{n}]" for n in named) or "none: the study lists no frf_peak output"
                )
                raise self.error(
                    f"no FRF peak named {short_repr(name)}; the study's peaks are {listed}", *at, "output"
                )
            kind = "angle" if named[name] >= 3 else "length"
        else:
            kind = "dimensionless"
        modes = sum(x is not None for x in (spec.within, spec.above, spec.below))
        if modes != 1:
            raise self.error("give exactly one of within: [LOW, HIGH], above: LOW or below: HIGH", *at)
        low, high = -math.inf, math.inf
        if spec.within is not None:
            low, high = (self.quantity(v, kind, *at, "within", j) for j, v in enumerate(spec.within))
            if not low < high:
                raise self.error(f"within needs low < high, got [{low:g}, {high:g}] (SI)", *at, "within")
        elif spec.above is not None:
            low = self.quantity(spec.above, kind, *at, "above")
        else:
            high = self.quantity(spec.below, kind, *at, "below")
        unit = {"frequency": " Hz", "length": " m", "angle": " rad"}.get(kind, "")
        if spec.within is not None:
            described = f"{output} in [{low:g}, {high:g}]{unit}"
        elif spec.above is not None:
            described = f"{output} >= {low:g}{unit}"
        else:
            described = f"{output} <= {high:g}{unit}"
        return Requirement(
            output=output, low=low, high=high, text=described, location=self.locator.locate(at)
        )

    # -- the whole file -----------------------------------------------------------------------------
    def build(self, spec: StudyFile, text: str, samples: int | None) -> StudySpec:
        self.si = spec.units == "SI"
        system, inputs = self.system(spec.system)
        if spec.case is not None:
            names = [c.name for c in system.load_cases]
            if spec.case not in names:
                listed = (
                    f"the load cases of the system are {', '.join(names)}"
                    if names
                    else "the system file defines no load_cases: remove 'case' or add the case there"
                )
                raise self.error(f"no load case {short_repr(spec.case)}; {listed}", "case")
        method = self.method(spec.method, system)
        if method != "real" and "reference_frequency" in spec.model_fields_set:
            raise self.error(
                f"reference_frequency applies to method real only (the frequency its rates are taken at); "
                f"method {method} uses K(jω) at every frequency: remove it",
                "reference_frequency",
            )
        reference = self.quantity(spec.reference_frequency, "frequency", "reference_frequency")
        if not 0 <= reference <= MAX_FREQUENCY_HZ:
            raise self.error(
                f"the reference frequency must be 0 to {MAX_FREQUENCY_HZ:g} Hz, got {reference:g} Hz",
                "reference_frequency",
            )
        if len(spec.parameters) > MAX_PARAMETERS:
            raise self.error(f"at most {MAX_PARAMETERS} parameters, got {len(spec.parameters)}", "parameters")
        if not 2 <= spec.sampler.levels <= MAX_GRID_LEVELS:
            raise self.error(f"levels must be 2 to {MAX_GRID_LEVELS}", "sampler", "levels")
        self.grid_only(spec)
        parameters: list[Parameter] = []
        where: list[tuple[str | int, ...]] = []
        for i, p in enumerate(spec.parameters):
            made = self.parameter(p, system, i, spec.sampler.levels)
            parameters += made
            where += [("parameters", i)] * len(made)
            if len(parameters) > MAX_PARAMETERS:  # wildcards expand: the bound is on the columns
                raise self.error(
                    f"the study has {len(parameters)} parameters with this one ({p.field.strip()} makes "
                    f"{len(made)}), more than {MAX_PARAMETERS}; share one value across a wildcard with "
                    "common: true, or vary fewer quantities",
                    "parameters",
                    i,
                    "field",
                )
        self.distinct(parameters)
        check_inertia_box(system, parameters, where, self.error)
        sampler = study_sampler(spec.sampler, parameters, samples, self.error)
        outputs: list[str] = []
        peaks: list[FrfPeakOutput] = []
        for i, out in enumerate(spec.outputs):
            if isinstance(out, str):
                if out in outputs:
                    raise self.error(f"output {out!r} is listed twice", "outputs", i)
                if out == "static" and not system.load_cases:
                    raise self.error(
                        "the output static gives each load case's mount deflections, and the system file "
                        "has no load_cases; add them there or drop the output",
                        "outputs",
                        i,
                    )
                outputs.append(out)
            else:
                if method == "real":
                    raise self.error(
                        "an FRF peak needs damping, which real modes have not; use method mechanical, tf or "
                        "tf-paper",
                        "outputs",
                        i,
                    )
                peak = self.peak(out.frf_peak, i)
                if peak.name in [p.name for p in peaks]:
                    raise self.error(
                        f"two FRF peaks named {peak.name!r}; give each a 'name'", "outputs", i, "frf_peak"
                    )
                peaks.append(peak)
        if not outputs and not peaks:
            raise self.error(
                f"outputs is empty; list at least one of {', '.join(SIMPLE_OUTPUTS)} or a frf_peak (or leave "
                "'outputs' out for [modes])",
                "outputs",
            )
        requirements = tuple(self.requirement(r, i, peaks) for i, r in enumerate(spec.requirements))
        digest = hashlib.sha256(text.encode())
        for name in inputs:
            digest.update(Path(name).read_bytes())
        if samples is not None:
            digest.update(f"samples={samples}".encode())
        from mountlab import __version__

        digest.update(__version__.encode())
        return StudySpec(
            system=system,
            method=method,
            reference_frequency_hz=reference,
            sampler=sampler,
            parameters=tuple(parameters),
            outputs=tuple(outputs),
            frf_peaks=tuple(peaks),
            requirements=requirements,
            case=spec.case,
            source=self.file,
            identity=digest.hexdigest(),
        )

    def method(self, method: str, system: System) -> str:
        from mountlab.assembly import METHOD_ALIASES, methods_supported

        name = METHOD_ALIASES.get(method, method)
        supported = methods_supported(system)
        if name == "auto":
            return next((m for m in ("mechanical", "tf") if m in supported), "real")
        if name != "real" and name not in supported:
            ok = ", ".join(["real", *[m for m in supported if m != "direct"]])
            raise self.error(
                f"method {name!r} does not suit every element of the system; use one of {ok}", "method"
            )
        return name

    def grid_only(self, spec: StudyFile) -> None:
        """``levels`` belongs to the grid sampler: elsewhere it would be ignored without a word."""
        kind = spec.sampler.kind
        if kind == "grid":
            return
        drawn = "takes the 2 ends of each range" if kind == "corners" else "draws 'samples' points"
        if "levels" in spec.sampler.model_fields_set:
            raise self.error(
                f"levels applies to the grid sampler only; the {kind} sampler {drawn}: remove 'levels' "
                "or use kind: grid",
                "sampler",
                "levels",
            )
        for i, p in enumerate(spec.parameters):
            if p.levels is not None:
                raise self.error(
                    f"levels applies to the grid sampler only; the {kind} sampler {drawn}: remove 'levels' "
                    "or use kind: grid",
                    "parameters",
                    i,
                    "levels",
                )

    def distinct(self, parameters: list[Parameter]) -> None:
        seen: dict[Target, str] = {}
        for p in parameters:
            for t in p.targets:
                if t in seen:
                    raise self.error(
                        f"{p.field} and {seen[t]} change the same quantity; vary each quantity once",
                        "parameters",
                    )
                seen[t] = p.field
