"""CLI options (issue 9): finite numbers, grid and sample limits, help texts with units, static
--gravity, coupling's note, transient --input against --duration, no tracebacks for bad values."""

from __future__ import annotations

import inspect
import json
import re
import typing
from pathlib import Path

import numpy as np
import pytest
from typer.main import get_command
from typer.testing import CliRunner, Result

from conftest import cli_refused_check
from mountlab.cli import app
from mountlab.cli._util import MAX_FREQUENCIES, MAX_OPTION_MAGNITUDE, MAX_TIME_SAMPLES, _option_names

runner = CliRunner()
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
RUBBER = EXAMPLES / "park_singh_sec52_rubber.yaml"
HYDRAULIC = EXAMPLES / "park_singh_sec52_hydraulic.yaml"

# Arguments with which each command runs quickly; a bad option is added to them.
BASE: dict[str, list[str]] = {
    "validate": [str(RUBBER)],
    "schema": [],
    "modes": [str(HYDRAULIC)],
    "static": [str(RUBBER)],
    "frf": [str(RUBBER), "--points", "3"],
    "impulse": [str(RUBBER), "--duration", "0.01"],
    "transient": [str(RUBBER), "--generator", "step", "--duration", "0.01", "--dt", "1e-3"],
    "coupling": [str(RUBBER)],
    "paths": [str(EXAMPLES / "measured" / "vehicle_frf.yaml"), "--fmin", "10", "--fmax", "12"],
    "focalize": ["--r-y", "198 mm", "--phi", "30 deg"],
    "decouple": [str(HYDRAULIC), "--vary", "1.orientation.x=-45 deg,45 deg"],
    "optimize": [
        str(EXAMPLES / "optimize_coupled_hydraulic.yaml"),
        "--spec",
        str(EXAMPLES / "optimize_coupled_hydraulic.spec.yaml"),
    ],
    "fit": [str(EXAMPLES / "measured_hydromount.csv")],
    "report": [str(RUBBER), "-o", "never-written.html"],  # every refusal comes before any output
    "convert": [str(EXAMPLES / "park_singh_sec52_rubber.bdf"), "--units", "mm-t-s"],
    "export": [str(RUBBER)],
    "study": [str(EXAMPLES / "tolerance_study.yaml"), "--samples", "16", "--out", "study-results"],
}
COMMANDS = get_command(app).commands  # type: ignore[attr-defined]


def invoke(*args: object, **kwargs: object) -> Result:
    return runner.invoke(app, [str(a) for a in args], **kwargs)  # type: ignore[arg-type]


refused = cli_refused_check


def test_every_command_has_base_arguments() -> None:
    assert set(COMMANDS) == set(BASE)


def _float_options() -> list[tuple[str, str]]:
    """(command, option) for every float option, from the command functions' annotations."""
    found = []
    for name, command in COMMANDS.items():
        func = inspect.unwrap(command.callback)
        hints = typing.get_type_hints(func, include_extras=True)
        options = _option_names(func)
        for param, hint in hints.items():
            base = typing.get_args(hint)[0] if typing.get_origin(hint) is typing.Annotated else hint
            if base is float or base == (float | None):
                found.append((name, options[param]))
    return found


FLOAT_OPTIONS = _float_options()


def test_float_options_are_found() -> None:
    assert ("modes", "--reference-frequency") in FLOAT_OPTIONS
    assert ("transient", "--t-start") in FLOAT_OPTIONS and ("transient", "--amplitude") in FLOAT_OPTIONS
    assert len(FLOAT_OPTIONS) >= 15


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "NaN", "1e999"])
@pytest.mark.parametrize(("command", "option"), FLOAT_OPTIONS, ids=[f"{c} {o}" for c, o in FLOAT_OPTIONS])
def test_non_finite_float_options_are_refused(command: str, option: str, value: str) -> None:
    refused(invoke(command, *BASE[command], option, value), option, "finite")


@pytest.mark.parametrize(("command", "option"), FLOAT_OPTIONS, ids=[f"{c} {o}" for c, o in FLOAT_OPTIONS])
def test_huge_float_options_are_refused(command: str, option: str) -> None:
    refused(invoke(command, *BASE[command], option, "1e300"), option, f"{MAX_OPTION_MAGNITUDE:g}")


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (
            ["transient", *BASE["transient"][:3], "--generator", "firing", "--harmonics", "nan,1"],
            "--harmonics",
        ),
        (
            ["transient", *BASE["transient"][:3], "--generator", "firing", "--harmonics", "1,inf"],
            "--harmonics",
        ),
        (["frf", str(RUBBER), "--point", "P=nan mm,0,0"], "--point"),
        (["focalize", "--r-y", "nan"], "--r-y"),
        (["focalize", "--r-y", "198 mm", "--phi", "30 deg", "--lk", "inf"], "--lk"),
        (["decouple", str(HYDRAULIC), "--vary", "1.orientation.x=nan,45 deg"], "--vary"),
    ],
)
def test_non_finite_numbers_in_text_options_are_refused(args: list[str], needle: str) -> None:
    refused(invoke(*args), needle)


# -- limits ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "args",
    [
        ["frf", str(RUBBER), "--points", str(MAX_FREQUENCIES + 1)],
        ["frf", str(RUBBER), "--points", "10000000000"],
        ["coupling", str(RUBBER), "--fmin", "1", "--points", str(MAX_FREQUENCIES + 1)],
    ],
)
def test_frequency_limit(args: list[str]) -> None:
    result = invoke(*args)
    refused(result, "--points", f"limit of {MAX_FREQUENCIES}")
    assert re.search(r"about [0-9.e+]+ [GM]B", result.stderr)


@pytest.mark.parametrize(
    "args",
    [
        ["impulse", str(RUBBER), "--duration", "1000", "--dt", "1e-6"],
        ["impulse", str(RUBBER), "--duration", "1e12", "--dt", "1e-12"],
        ["transient", str(RUBBER), "--generator", "firing", "--duration", "100", "--dt", "1e-5"],
    ],
)
def test_sample_limit(args: list[str]) -> None:
    result = invoke(*args)
    refused(result, "--duration", f"limit of {MAX_TIME_SAMPLES}")
    assert "GB" in result.stderr or "samples" in result.stderr


# -- help -----------------------------------------------------------------------------------------------
def _flat(text: str) -> str:
    return re.sub(r"[\s│]+", "", text)


@pytest.mark.parametrize("command", sorted(BASE))
def test_help_shows_every_unit(command: str) -> None:
    """Every bracketed unit of every help text appears in --help ([s] and [rpm] were eaten as markup)."""
    result = invoke(command, "--help", env={"COLUMNS": "400", "TERMINAL_WIDTH": "400"})
    assert result.exit_code == 0
    shown = _flat(result.stdout)
    texts = [COMMANDS[command].help or ""] + [
        getattr(p, "help", None) or "" for p in COMMANDS[command].params
    ]
    checked = 0
    for text in texts:
        for token in re.findall(r"\[[^\]]+\]", text.replace("\\[", "[")):
            assert _flat(token) in shown, (command, token)
            checked += 1
    if command in ("impulse", "transient", "frf", "modes"):
        assert checked > 0


def test_units_in_transient_help() -> None:
    shown = _flat(invoke("transient", "--help", env={"COLUMNS": "400"}).stdout)
    for unit in ("[s]", "[rpm]", "[Hz]", "[Nm]"):
        assert unit in shown


def test_impulse_offers_no_direct_method() -> None:
    result = invoke("impulse", str(RUBBER), "--method", "direct")
    assert result.exit_code == 2  # a usage error: not a choice
    assert "Traceback" not in result.stdout + result.stderr
    shown = invoke("impulse", "--help", env={"COLUMNS": "400"}).stdout
    assert "direct" not in shown.replace("direct inversion", "")


# -- static --gravity ---------------------------------------------------------------------------------
def test_static_gravity_adds_the_weight() -> None:
    import mountlab

    mass = mountlab.load(RUBBER).body.mass
    plain = json.loads(invoke("static", RUBBER, "--json").stdout)
    heavy = json.loads(invoke("static", RUBBER, "--gravity", "--json").stdout)

    def total(data: dict) -> np.ndarray:
        return np.sum([[m["force_global"][a] for a in "xyz"] for m in data["mounts"]], axis=0)

    # Equilibrium: the mounts pass the applied load on to the base, so the weight m g (g = 9.80665 m/s²,
    # standard gravity) appears downward in their sum. 1e-9 relative is rounding of the solve.
    weight = np.array([0.0, 0.0, -mass * 9.80665])
    np.testing.assert_allclose(total(heavy) - total(plain), weight, rtol=0, atol=1e-9 * mass * 9.80665)
    assert heavy["load"]["z"] == pytest.approx(-mass * 9.80665, rel=1e-15)
    assert heavy["displacement"]["z"] < plain["displacement"]["z"]  # the body sinks
    # The weight does positive work on its own displacement: Δq · W > 0.
    dz = heavy["displacement"]["z"] - plain["displacement"]["z"]
    assert dz * weight[2] > 0
    assert invoke("static", RUBBER, "--gravity").exit_code == 0


# -- coupling, transient --input ----------------------------------------------------------------------
def test_coupling_says_why_the_response_index_is_missing() -> None:
    text = invoke("coupling", RUBBER).stdout
    assert "response index: not computed" in text and "--fmin" in text
    data = json.loads(invoke("coupling", RUBBER, "--json").stdout)
    assert "--fmin" in data["response_note"]
    assert "not computed" not in invoke("coupling", RUBBER, "--fmin", "1", "--points", "20").stdout


@pytest.fixture
def cli_history(tmp_path: Path) -> Path:
    """A 0.05 s torque history."""
    path = tmp_path / "load.csv"
    rows = "".join(f"{k * 0.005:.3f},{1.0 if k else 0.0}\n" for k in range(11))
    path.write_text("t [s],tx [N*m]\n" + rows, encoding="utf-8")
    return path


def test_input_shorter_than_duration_is_an_error(cli_history: Path) -> None:
    refused(invoke("transient", RUBBER, "--input", cli_history, "--duration", "1"), "shorter than --duration")
    refused(invoke("transient", RUBBER, "--input", cli_history, "--dt", "1e-3"), "--dt")


def test_duration_keeps_the_start_of_the_input(cli_history: Path) -> None:
    data = json.loads(
        invoke("transient", RUBBER, "--input", cli_history, "--duration", "0.02", "--json").stdout
    )
    np.testing.assert_allclose(data["time_s"], [0.0, 0.005, 0.01, 0.015, 0.02], rtol=0, atol=1e-15)
    whole = json.loads(invoke("transient", RUBBER, "--input", cli_history, "--json").stdout)
    assert len(whole["time_s"]) == 11


# -- no tracebacks ------------------------------------------------------------------------------------
BAD_VALUES = [
    ["frf", str(RUBBER), "--points", "-1"],
    ["frf", str(RUBBER), "--fmin", "50", "--fmax", "10"],
    ["frf", str(RUBBER), "--spacing", "cubic"],
    ["frf", str(RUBBER), "--points", "many"],
    ["coupling", str(RUBBER), "--fmin", "1", "--points", "0"],
    ["impulse", str(RUBBER), "--dt", "0"],
    ["impulse", str(RUBBER), "--dt", "-1"],
    ["impulse", str(RUBBER), "--duration", "0"],
    ["impulse", str(RUBBER), "--dt", "2", "--duration", "1"],
    ["transient", str(RUBBER)],
    ["transient", str(RUBBER), "--generator", "firing", "--cylinders", "0"],
    ["transient", str(RUBBER), "--generator", "firing", "--rpm", "-100"],
    ["transient", str(RUBBER), "--generator", "sweep", "--rpm", "0", "--rpm-end", "0"],
    ["transient", str(RUBBER), "--generator", "firing", "--harmonics", "a,b"],
    ["transient", str(RUBBER), "--generator", "step", "--rise-time", "-1"],
    ["transient", str(RUBBER), "--generator", "harmonic", "--frequency", "-1"],
    ["transient", str(RUBBER), "--input", "missing.csv"],
    ["modes", str(HYDRAULIC), "--reference-frequency", "-1"],
    ["modes", str(HYDRAULIC), "--method", "IV"],
    ["decouple", str(HYDRAULIC), "--vary", "x"],
    ["decouple", str(HYDRAULIC), "--vary", "1.orientation.x=-45 deg,45 deg", "--goal", "0"],
    ["decouple", str(HYDRAULIC), "--vary", "1.orientation.x=-45 deg,45 deg", "--goal", "2"],
    ["decouple", str(HYDRAULIC), "--vary", "1.orientation.x=-45 deg,45 deg", "--starts", "0"],
    ["decouple", str(HYDRAULIC), "--vary", "1.orientation.x=-45 deg,45 deg", "--target", "w"],
    [*(["optimize"] + BASE["optimize"]), "--maxiter", "0"],
    ["focalize", "--r-y", "0"],
    ["focalize", "--r-y", "198 mm", "--phi", "1000 deg"],
    ["focalize", "--r-y", "198 mm", "--lk", "-1", "--phi", "30 deg"],
    ["focalize", "--r-y", "198 kg"],
]


@pytest.mark.parametrize("args", BAD_VALUES, ids=[" ".join(a[:1] + a[2:]) for a in BAD_VALUES])
def test_bad_values_give_no_traceback(args: list[str]) -> None:
    result = invoke(*args)
    assert result.exit_code == 2, (result.stdout, result.stderr)
    assert isinstance(result.exception, SystemExit)
    assert "Traceback" not in result.stdout + result.stderr
    if "Usage" not in result.stderr:  # typer's boxed usage errors are fine; everything else is one line
        assert result.stderr.startswith("error: ") and result.stderr.count("\n") == 1, result.stderr


# -- start-up -----------------------------------------------------------------------------------------
def test_help_imports_no_numpy_scipy_or_pint() -> None:
    """``mountlab --help`` stays light (issue 10): the commands import the heavy packages themselves."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "sys.argv = ['mountlab', '--help']\n"
        "from mountlab.cli import main\n"
        "try:\n    main()\nexcept SystemExit:\n    pass\n"
        "heavy = sorted({m.split('.')[0] for m in sys.modules} & {'numpy', 'scipy', 'pint', 'matplotlib'})\n"
        "print('HEAVY', heavy, file=sys.stderr)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in done.stderr, done.stderr
