"""mountlab: rigid-body mounting systems with frequency-dependent mounts.

Public API (imported lazily, so that ``mountlab --help`` stays fast and importing mountlab changes
nothing global)::

    system = mountlab.load("powertrain.yaml")
    result = mountlab.modes(system)            # frozen result objects with .to_dict()
    response = mountlab.frf(system, f_hz)
    deflection = mountlab.static(system)
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_EXPORTS: dict[str, str] = {
    "load": "mountlab.io.system_file",
    "loads": "mountlab.io.system_file",
    "schema": "mountlab.io.system_file",
    "modes": "mountlab.analysis._modes",
    "frf": "mountlab.analysis._frf",
    "paths": "mountlab.analysis._tpa",
    "PathContributions": "mountlab.analysis._tpa",
    "MeasuredReceiver": "mountlab.model.measured_receiver",
    "static": "mountlab.analysis._static",
    "real_modes": "mountlab.analysis._real",
    "complex_modes": "mountlab.analysis._complex",
    "ComplexModes": "mountlab.analysis._complex",
    "extended_system": "mountlab.assembly",
    "ExtendedSystem": "mountlab.assembly",
    "FrequencyResponse": "mountlab.analysis._frf",
    "impulse": "mountlab.analysis._time",
    "coupling": "mountlab.design._coupling",
    "torque_roll_axis": "mountlab.analysis._axes",
    "elastic_centre": "mountlab.analysis._axes",
    "modal_coupling": "mountlab.design._coupling",
    "decoupling_check": "mountlab.design._coupling",
    "response_coupling": "mountlab.design._coupling",
    "roll_purity": "mountlab.design._coupling",
    "CouplingReport": "mountlab.design._coupling",
    "TorqueRollAxis": "mountlab.analysis._axes",
    "ElasticCentre": "mountlab.analysis._axes",
    "ModalCoupling": "mountlab.design._coupling",
    "DecouplingCheck": "mountlab.design._coupling",
    "ResponseCoupling": "mountlab.design._coupling",
    "body_coupling": "mountlab.design._body_coupling",
    "BodiesCoupling": "mountlab.design._body_coupling",
    "BodyCoupling": "mountlab.design._body_coupling",
    "ModesInBody": "mountlab.design._body_coupling",
    "blocked_system": "mountlab.analysis._blocked",
    "focalize": "mountlab.design._focalize",
    "fit": "mountlab.fitting",
    "FitResult": "mountlab.fitting",
    "check_data": "mountlab.fitting",
    "read_measured": "mountlab.io.measured",
    "MeasuredData": "mountlab.io.measured",
    "decouple": "mountlab.design._decouple",
    "apply_design": "mountlab.design._decouple",
    "DesignVariable": "mountlab.design._decouple",
    "DecouplingResult": "mountlab.design._decouple",
    "optimize": "mountlab.design._optimize",
    "DesignSpec": "mountlab.design._optimize",
    "OptimizationResult": "mountlab.design._optimize",
    "load_spec": "mountlab.io.spec_file",
    "load_study": "mountlab.io.study_file",
    "read_study_folder": "mountlab.io.study_folder",
    "StudyFolder": "mountlab.io.study_folder",
    "study": "mountlab.design._study",
    "StudyResult": "mountlab.design._study",
    "StudySpec": "mountlab.model.study_spec",
    "StudySummary": "mountlab.design._statistics",
    "dump_system": "mountlab.io.write_system",
    "write_system": "mountlab.io.write_system",
    "read_bdf": "mountlab.io.nastran",
    "dump_bdf": "mountlab.io.nastran",
    "write_bdf": "mountlab.io.nastran",
    "write_uff": "mountlab.io._uff_write",
    "elastic_centre_height": "mountlab.design._focalize",
    "Focalization": "mountlab.design._focalize",
    "FocalSolution": "mountlab.design._focalize",
    "transient": "mountlab.analysis._time",
    "TimeResponse": "mountlab.analysis._time",
    "LoadHistory": "mountlab.signals",
    "RealModes": "mountlab.analysis._real",
    "StaticResponse": "mountlab.analysis._static",
    "operating_point": "mountlab.analysis._operating",
    "OperatingPoint": "mountlab.analysis._operating",
    "frf_level": "mountlab.analysis._linearise",
    "nonlinear_transient": "mountlab.analysis._nonlinear_time",
    "NonlinearTransient": "mountlab.analysis._nonlinear_time",
    "EquivalentLinearisation": "mountlab.analysis._linearise",
    "LevelResponse": "mountlab.analysis._linearise",
    "AmplitudeTable": "mountlab.model.amplitude",
    "PayneScaled": "mountlab.model.amplitude",
    "at_amplitude": "mountlab.model.amplitude",
    "LoadCase": "mountlab.model.load_cases",
    "StopCurve": "mountlab.model.curves",
    "Stop": "mountlab.model.curves",
    "TableCurve": "mountlab.model.curves",
    "Body": "mountlab.model.body",
    "Mount": "mountlab.model.system",
    "Excitation": "mountlab.model.system",
    "System": "mountlab.model.system",
    "TorqueRod": "mountlab.model.torque_rod",
    "ModalReceiver": "mountlab.model.receiver",
    "Target": "mountlab.model.receiver",
    "BaseMotion": "mountlab.model.base_motion",
    "BaseHistory": "mountlab.model.base_motion",
    "DOF_NAMES": "mountlab.model.system",
    "KelvinVoigt": "mountlab.model.elements",
    "Hysteretic": "mountlab.model.elements",
    "Table": "mountlab.model.elements",
    "TransferFunction": "mountlab.model.elements",
    "Hydraulic": "mountlab.model.elements",
    "Maxwell": "mountlab.model.elements",
    "RationalStiffness": "mountlab.model._rational",
    "MountlabError": "mountlab.errors",
    "InputError": "mountlab.errors",
    "UnrestrainedError": "mountlab.errors",
    "MethodError": "mountlab.errors",
    "NumericalError": "mountlab.errors",
    "NonCausalWarning": "mountlab.errors",
    "ExtrapolationWarning": "mountlab.errors",
    "ActiveElementWarning": "mountlab.errors",
}

__all__ = sorted([*_EXPORTS, "__version__"])


# Public names that differ from the name in their module.
_RENAMED: dict[str, str] = {"apply_design": "apply"}


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'mountlab' has no attribute {name!r}")
    value = getattr(import_module(module), _RENAMED.get(name, name))
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__


if TYPE_CHECKING:
    from mountlab.analysis._axes import ElasticCentre, TorqueRollAxis, elastic_centre, torque_roll_axis
    from mountlab.analysis._blocked import blocked_system
    from mountlab.analysis._complex import ComplexModes, complex_modes
    from mountlab.analysis._frf import FrequencyResponse, frf
    from mountlab.analysis._linearise import EquivalentLinearisation, LevelResponse, frf_level
    from mountlab.analysis._modes import modes
    from mountlab.analysis._nonlinear_time import NonlinearTransient, nonlinear_transient
    from mountlab.analysis._operating import OperatingPoint, operating_point
    from mountlab.analysis._real import RealModes, real_modes
    from mountlab.analysis._static import StaticResponse, static
    from mountlab.analysis._time import TimeResponse, impulse, transient
    from mountlab.analysis._tpa import PathContributions, paths
    from mountlab.assembly import ExtendedSystem, extended_system
    from mountlab.design._body_coupling import BodiesCoupling, BodyCoupling, ModesInBody, body_coupling
    from mountlab.design._coupling import (
        CouplingReport,
        DecouplingCheck,
        ModalCoupling,
        ResponseCoupling,
        coupling,
        decoupling_check,
        modal_coupling,
        response_coupling,
        roll_purity,
    )
    from mountlab.design._decouple import DecouplingResult, DesignVariable, decouple
    from mountlab.design._decouple import apply as apply_design
    from mountlab.design._focalize import Focalization, FocalSolution, elastic_centre_height, focalize
    from mountlab.design._optimize import DesignSpec, OptimizationResult, optimize
    from mountlab.design._statistics import StudySummary
    from mountlab.design._study import StudyResult, study
    from mountlab.errors import (
        ActiveElementWarning,
        ExtrapolationWarning,
        InputError,
        MethodError,
        MountlabError,
        NonCausalWarning,
        NumericalError,
        UnrestrainedError,
    )
    from mountlab.fitting import FitResult, check_data, fit
    from mountlab.io._uff_write import write_uff
    from mountlab.io.measured import MeasuredData, read_measured
    from mountlab.io.nastran import dump_bdf, read_bdf, write_bdf
    from mountlab.io.spec_file import load_spec
    from mountlab.io.study_file import load_study
    from mountlab.io.study_folder import StudyFolder, read_study_folder
    from mountlab.io.system_file import load, loads, schema
    from mountlab.io.write_system import dump_system, write_system
    from mountlab.model._rational import RationalStiffness
    from mountlab.model.amplitude import AmplitudeTable, PayneScaled, at_amplitude
    from mountlab.model.base_motion import BaseHistory, BaseMotion
    from mountlab.model.body import Body
    from mountlab.model.curves import Stop, StopCurve, TableCurve
    from mountlab.model.elements import Hydraulic, Hysteretic, KelvinVoigt, Maxwell, Table, TransferFunction
    from mountlab.model.load_cases import LoadCase
    from mountlab.model.measured_receiver import MeasuredReceiver
    from mountlab.model.receiver import ModalReceiver, Target
    from mountlab.model.study_spec import StudySpec
    from mountlab.model.system import DOF_NAMES, Excitation, Mount, System
    from mountlab.model.torque_rod import TorqueRod
    from mountlab.signals import LoadHistory
