"""Freeze the public surface (after scipy's test_public_api.py) and keep imports light.

A change to the list below is a change to the public API: make it on purpose, with a CHANGELOG entry.
"""

from __future__ import annotations

import importlib.metadata
import json
import subprocess
import sys
from pathlib import Path

import pytest

import mountlab

PUBLIC = [
    "Body",
    "ActiveElementWarning",
    "BaseHistory",
    "BodiesCoupling",
    "BodyCoupling",
    "ModesInBody",
    "blocked_system",
    "body_coupling",
    "BaseMotion",
    "ComplexModes",
    "CouplingReport",
    "DOF_NAMES",
    "DecouplingCheck",
    "DecouplingResult",
    "DesignSpec",
    "DesignVariable",
    "ElasticCentre",
    "Excitation",
    "ExtendedSystem",
    "ExtrapolationWarning",
    "FitResult",
    "FocalSolution",
    "Focalization",
    "FrequencyResponse",
    "Hydraulic",
    "Hysteretic",
    "InputError",
    "KelvinVoigt",
    "AmplitudeTable",
    "EquivalentLinearisation",
    "LevelResponse",
    "LoadCase",
    "PayneScaled",
    "LoadHistory",
    "Maxwell",
    "MeasuredData",
    "MeasuredReceiver",
    "MethodError",
    "ModalReceiver",
    "ModalCoupling",
    "Mount",
    "MountlabError",
    "NonCausalWarning",
    "NonlinearTransient",
    "NumericalError",
    "OperatingPoint",
    "OptimizationResult",
    "PathContributions",
    "RationalStiffness",
    "RealModes",
    "ResponseCoupling",
    "StaticResponse",
    "Stop",
    "StopCurve",
    "StudyFolder",
    "StudyResult",
    "StudySpec",
    "StudySummary",
    "System",
    "Table",
    "TableCurve",
    "Target",
    "TimeResponse",
    "TorqueRod",
    "TorqueRollAxis",
    "TransferFunction",
    "UnrestrainedError",
    "__version__",
    "apply_design",
    "at_amplitude",
    "check_data",
    "complex_modes",
    "coupling",
    "decouple",
    "decoupling_check",
    "dump_bdf",
    "dump_system",
    "elastic_centre",
    "elastic_centre_height",
    "extended_system",
    "fit",
    "focalize",
    "frf",
    "frf_level",
    "impulse",
    "load",
    "load_spec",
    "load_study",
    "loads",
    "modal_coupling",
    "paths",
    "modes",
    "nonlinear_transient",
    "operating_point",
    "optimize",
    "read_bdf",
    "read_measured",
    "read_study_folder",
    "real_modes",
    "response_coupling",
    "roll_purity",
    "schema",
    "static",
    "study",
    "torque_roll_axis",
    "transient",
    "write_bdf",
    "write_system",
    "write_uff",
]

HEAVY = ("numpy", "scipy", "pint", "matplotlib")
ROOT = Path(__file__).resolve().parents[1]


def test_public_names_are_frozen() -> None:
    assert sorted(mountlab.__all__) == sorted(PUBLIC)
    assert mountlab.__all__ == sorted(mountlab.__all__)


def test_dir_lists_the_public_names() -> None:
    assert dir(mountlab) == mountlab.__all__


@pytest.mark.parametrize("name", PUBLIC)
def test_every_public_name_resolves(name: str) -> None:
    assert getattr(mountlab, name) is not None


def test_unknown_attribute_raises_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'frobnicate'"):
        mountlab.frobnicate  # noqa: B018


def test_version_matches_the_installed_distribution() -> None:
    assert mountlab.__version__ == importlib.metadata.version("mountlab")


def loaded_after(statement: str) -> dict[str, bool]:
    """Which heavy packages are in sys.modules after running ``statement`` in a fresh interpreter."""
    code = (
        f"{statement}; import json, sys; print(json.dumps({{m: m in sys.modules for m in {list(HEAVY)!r}}}))"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def test_import_mountlab_is_light() -> None:
    loaded = loaded_after("import mountlab")
    assert not any(loaded.values()), loaded


def test_import_cli_does_not_import_the_numerics() -> None:
    loaded = loaded_after("import mountlab.cli")
    assert not (loaded["scipy"] or loaded["pint"] or loaded["matplotlib"]), loaded


def test_cli_help_does_not_import_the_numerics() -> None:
    loaded = loaded_after(
        "from typer.testing import CliRunner; from mountlab.cli import app; "
        "assert CliRunner().invoke(app, ['--help']).exit_code == 0"
    )
    assert not (loaded["scipy"] or loaded["pint"] or loaded["matplotlib"]), loaded


def test_import_analysis_does_not_import_matplotlib() -> None:
    assert not loaded_after("import mountlab.analysis")["matplotlib"]


def test_using_the_api_does_not_import_matplotlib() -> None:
    """Loading, modes, FRF and static must work without the plot extra."""
    statement = (
        "import pathlib, numpy as np, mountlab; "
        "s = mountlab.load(pathlib.Path('examples/park_singh_sec52_hydraulic.yaml')); "
        "mountlab.modes(s); mountlab.modes(s, method='real'); mountlab.frf(s, np.linspace(1, 50, 5)); "
        "mountlab.static(s)"
    )
    code = f"{statement}; import sys; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, cwd=ROOT)
    assert out.stdout.strip() == "False"
