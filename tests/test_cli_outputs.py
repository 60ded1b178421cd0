"""Output files of the CLI (issue 9): umask, all or nothing, refused targets, exports with units.

Independent checks of the exports: a body point moves as the rigid body does, u_P = u + θ × r (small
rotations); the mount forces obey Newton's second law for the body, Σ F_base = F_ext + ω² m u_CG in the
frequency domain (the body's inertia force is what the mounts do not pass on).
"""

from __future__ import annotations

import csv
import io
import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner, Result

from conftest import cli_refused_check
from mountlab.cli import app

runner = CliRunner()
DOFS = ("x", "y", "z", "rx", "ry", "rz")
SENTINEL = "previous,results\n1,2\n"


def invoke(*args: object) -> Result:
    return runner.invoke(app, [str(a) for a in args])


refused = cli_refused_check


@pytest.fixture
def cli_system(examples_dir: Path, tmp_path: Path) -> Path:
    """A copy of the rubber example in its own folder (nothing else in it)."""
    target = tmp_path / "g.yaml"
    target.write_text((examples_dir / "park_singh_sec52_rubber.yaml").read_text(encoding="utf-8"))
    return target


@pytest.fixture
def cli_umask_027():
    old = os.umask(0o027)
    try:
        yield 0o027
    finally:
        os.umask(old)


def names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


# -- umask and modes -------------------------------------------------------------------------------
def test_new_outputs_follow_the_umask(cli_system: Path, cli_umask_027: int) -> None:
    pytest.importorskip("matplotlib")
    folder = cli_system.parent
    result = invoke("frf", cli_system, "--points", "5", "--csv", folder / "o.csv", "--plot", folder / "p.png")
    assert result.exit_code == 0, result.stderr
    for name in ("o.csv", "p.png"):
        # 0o666 & ~0o027 = 0o640 (the old code made every file 0o600).
        assert stat.S_IMODE(os.stat(folder / name).st_mode) == 0o640


def test_existing_output_keeps_its_mode(cli_system: Path) -> None:
    out = cli_system.parent / "o.csv"
    out.write_text(SENTINEL, encoding="utf-8")
    os.chmod(out, 0o644)
    assert invoke("frf", cli_system, "--points", "5", "--csv", out).exit_code == 0
    assert stat.S_IMODE(os.stat(out).st_mode) == 0o644
    assert out.read_text(encoding="utf-8") != SENTINEL


def test_time_output_keeps_its_mode(cli_system: Path) -> None:
    out = cli_system.parent / "t.csv"
    out.write_text(SENTINEL, encoding="utf-8")
    os.chmod(out, 0o664)
    assert invoke("impulse", cli_system, "--duration", "0.01", "--csv", out).exit_code == 0
    assert stat.S_IMODE(os.stat(out).st_mode) == 0o664


# -- all or nothing ----------------------------------------------------------------------------------
def test_unwritable_plot_folder_leaves_no_csv(cli_system: Path) -> None:
    """`--csv o.csv --plot <unwritable>/p.png` left o.csv behind; /proc refuses new files even for root."""
    pytest.importorskip("matplotlib")
    folder = cli_system.parent
    result = invoke("frf", cli_system, "--points", "5", "--csv", folder / "o.csv", "--plot", "/proc/p.png")
    refused(result, "--plot", "/proc")
    assert names(folder) == ["g.yaml"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_folder_is_refused_before_work(cli_system: Path, tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    os.chmod(ro, 0o555)
    try:
        refused(invoke("frf", cli_system, "--points", "5", "--csv", ro / "p.csv"), "cannot write")
        assert not (ro / "p.csv").exists()
    finally:
        os.chmod(ro, 0o755)


def test_failure_while_writing_changes_no_output(cli_system: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The CSV is written first; when the plot then fails, the old CSV is still there, unchanged, and no
    temporary file is left."""
    pytest.importorskip("matplotlib")
    import mountlab.plotting
    from mountlab.errors import InputError

    def broken(figure: object, path: object) -> None:
        raise InputError("simulated failure while saving the plot")

    monkeypatch.setattr(mountlab.plotting, "save_figure", broken)
    folder = cli_system.parent
    out = folder / "o.csv"
    out.write_text(SENTINEL, encoding="utf-8")
    result = invoke("frf", cli_system, "--points", "5", "--csv", out, "--plot", folder / "p.png")
    refused(result, "simulated failure")
    assert out.read_text(encoding="utf-8") == SENTINEL
    assert names(folder) == ["g.yaml", "o.csv"]


def test_unexpected_exception_leaves_no_temporary_file(
    cli_system: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import mountlab.io.results

    def broken(*args: object, **kwargs: object) -> str:
        raise RuntimeError("boom")

    monkeypatch.setattr(mountlab.io.results, "frf_csv_text", broken)
    folder = cli_system.parent
    result = invoke("frf", cli_system, "--points", "5", "--csv", folder / "o.csv")
    assert isinstance(result.exception, RuntimeError)
    assert names(folder) == ["g.yaml"]


def test_targets_are_checked_before_the_input_is_read(tmp_path: Path) -> None:
    """A bad target is reported even though the system file does not exist: checked first."""
    result = invoke("frf", tmp_path / "missing.yaml", "--csv", tmp_path)
    refused(result, "--csv", "is a directory")


# -- refused targets ---------------------------------------------------------------------------------
def test_fifo_is_refused_and_left_alone(cli_system: Path) -> None:
    fifo = cli_system.parent / "pipe.csv"
    os.mkfifo(fifo)
    refused(invoke("frf", cli_system, "--points", "5", "--csv", fifo), "not a regular file")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)  # the old code replaced it with a regular file


def test_directory_and_empty_name_are_refused(cli_system: Path) -> None:
    refused(invoke("frf", cli_system, "--csv", cli_system.parent), "is a directory")
    refused(invoke("impulse", cli_system, "--csv", ""), "--csv", "empty")


def test_symlink_needs_force(cli_system: Path) -> None:
    folder = cli_system.parent
    real = folder / "real.csv"
    real.write_text(SENTINEL, encoding="utf-8")
    link = folder / "link.csv"
    link.symlink_to(real)
    refused(invoke("frf", cli_system, "--points", "5", "--csv", link), "symbolic link", "--force")
    assert real.read_text(encoding="utf-8") == SENTINEL
    assert invoke("frf", cli_system, "--points", "5", "--csv", link, "--force").exit_code == 0
    assert link.is_symlink()  # the link stays; the file it points to has the results
    assert real.read_text(encoding="utf-8").startswith("f [Hz],")


def test_symlink_onto_the_input_is_refused_even_with_force(cli_system: Path) -> None:
    link = cli_system.parent / "link.csv"
    link.symlink_to(cli_system)
    before = cli_system.read_bytes()
    refused(invoke("frf", cli_system, "--csv", link, "--force"), "one of the command's inputs")
    assert cli_system.read_bytes() == before


@pytest.mark.parametrize("command", ["frf", "impulse", "transient"])
def test_the_system_file_is_never_an_output(cli_system: Path, command: str) -> None:
    before = cli_system.read_bytes()
    extra = ["--generator", "step"] if command == "transient" else []
    refused(invoke(command, cli_system, *extra, "--csv", cli_system), "one of the command's inputs")
    hardlink = cli_system.parent / "same.csv"
    os.link(cli_system, hardlink)
    refused(invoke(command, cli_system, *extra, "--csv", hardlink), "one of the command's inputs")
    assert cli_system.read_bytes() == before


def test_load_history_and_spec_and_data_are_never_outputs(examples_dir: Path, tmp_path: Path) -> None:
    history = tmp_path / "load.csv"
    history.write_text("t [s],tx [N*m]\n0,0\n0.01,1\n0.02,1\n", encoding="utf-8")
    before = history.read_bytes()
    system = examples_dir / "park_singh_sec52_rubber.yaml"
    refused(invoke("transient", system, "--input", history, "--csv", history), "inputs")
    assert history.read_bytes() == before
    spec = tmp_path / "spec.yaml"
    spec.write_bytes((examples_dir / "optimize_coupled_hydraulic.spec.yaml").read_bytes())
    refused(
        invoke(
            "optimize", examples_dir / "optimize_coupled_hydraulic.yaml", "--spec", spec, "--output", spec
        ),
        "inputs",
    )
    data = tmp_path / "m.csv"
    data.write_bytes((examples_dir / "measured_hydromount.csv").read_bytes())
    refused(invoke("fit", data, "--out", data), "inputs")
    assert data.read_bytes() == (examples_dir / "measured_hydromount.csv").read_bytes()


def test_files_the_system_read_are_never_outputs(cli_system: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``System.input_files`` (every file a system read, e.g. its tables) are inputs too."""
    import mountlab.io.system_file

    table = cli_system.parent / "table.csv"
    table.write_text(SENTINEL, encoding="utf-8")
    real_load = mountlab.io.system_file.load

    def load(path: object, *, allow_outside: bool = False, units: str | None = None) -> object:
        system = real_load(path, allow_outside=allow_outside, units=units)
        object.__setattr__(system, "input_files", (str(cli_system.resolve()), str(table.resolve())))
        return system

    monkeypatch.setattr(mountlab.io.system_file, "load", load)
    refused(invoke("frf", cli_system, "--points", "5", "--csv", table), "inputs")
    assert table.read_text(encoding="utf-8") == SENTINEL


def test_a_data_file_of_a_real_system_is_never_an_output(tmp_path: Path) -> None:
    """No stub: a system with a ``fit:`` element read its CSV, so ``--csv`` onto that CSV is refused."""
    import shutil

    examples = Path(__file__).resolve().parents[1] / "examples"
    for name in ("park_singh_sec52_measured.yaml", "measured_hydromount.csv"):
        shutil.copy(examples / name, tmp_path)
    data = tmp_path / "measured_hydromount.csv"
    before = data.read_bytes()
    refused(
        invoke("frf", tmp_path / "park_singh_sec52_measured.yaml", "--points", "5", "--csv", data), "inputs"
    )
    assert data.read_bytes() == before


def test_same_file_for_two_outputs_is_refused(cli_system: Path) -> None:
    pytest.importorskip("matplotlib")
    out = cli_system.parent / "o.png"
    refused(invoke("frf", cli_system, "--csv", out, "--plot", out), "also given to")
    assert names(cli_system.parent) == ["g.yaml"]


# -- exports ------------------------------------------------------------------------------------------
def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    rows = list(csv.reader(io.StringIO(path.read_text(encoding="utf-8"))))
    return rows[0], np.array(rows[1:], dtype=float)


def column(header: list[str], table: np.ndarray, name: str) -> np.ndarray:
    return table[:, header.index(name)]


R_POINT = np.array([0.4, -0.1, 0.3])  # [m], the point 'front=400 mm,-100 mm,300 mm'


def test_frf_csv_points_and_forces(cli_system: Path) -> None:
    import mountlab

    out = cli_system.parent / "o.csv"
    args = ("--points", "30", "--forces", "--point", "front=400 mm,-100 mm,300 mm", "--csv", out)
    assert invoke("frf", cli_system, *args).exit_code == 0
    header, table = read_csv(out)
    system = mountlab.load(cli_system)
    mounts = [m.name for m in system.mounts]
    assert header[0] == "f [Hz]"
    assert "rx.re [rad]" in header and "front.z.im [m]" in header
    assert all(f"{m}.{a}.re [N]" in header for m in mounts for a in "xyz")

    def cplx(name: str) -> np.ndarray:
        return column(header, table, f"{name}.re [{unit(name)}]") + 1j * column(
            header, table, f"{name}.im [{unit(name)}]"
        )

    def unit(name: str) -> str:
        return "rad" if name in ("rx", "ry", "rz") else ("N" if name.split(".")[0] in mounts else "m")

    u = np.stack([cplx(d) for d in ("x", "y", "z")], axis=1)
    theta = np.stack([cplx(d) for d in ("rx", "ry", "rz")], axis=1)
    point = np.stack([cplx(f"front.{a}") for a in "xyz"], axis=1)
    # Rigid body: u_P = u + θ × r. 1e-12 relative of the largest motion is rounding of repr'd floats.
    expected = u + np.cross(theta, R_POINT)
    np.testing.assert_allclose(point, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    # Newton for the body under a pure torque: Σ F_base = m ω² u_CG (no external force).
    assert not np.any(system.excitation.force)
    omega = 2 * np.pi * table[:, 0]
    total = sum(np.stack([cplx(f"{m}.{a}") for a in "xyz"], axis=1) for m in mounts)
    inertia = system.body.mass * omega[:, None] ** 2 * u
    np.testing.assert_allclose(total, inertia, rtol=0, atol=1e-9 * np.abs(inertia).max())


def test_frf_json_mount_force_layout(cli_system: Path) -> None:
    import mountlab

    result = invoke("frf", cli_system, "--points", "4", "--forces", "--point", "P=0,0,100 mm", "--json")
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    system = mountlab.load(cli_system)
    api = mountlab.frf(system, np.array(data["frequency_hz"]), points={"P": [0, 0, 0.1]})
    assert set(data["mount_force"]) == {m.name for m in system.mounts}
    for m, name in enumerate(api.mount_names):
        for a, axis in enumerate("xyz"):
            values = data["mount_force"][name][axis]
            assert set(values) == {"re", "im"}
            np.testing.assert_array_equal(
                np.array(values["re"]) + 1j * np.array(values["im"]), api.mount_force[:, m, a]
            )
    np.testing.assert_array_equal(data["points"]["P"]["x"]["re"], api.point_displacement[:, 0, 0].real)
    plain = json.loads(invoke("frf", cli_system, "--points", "4", "--json").stdout)
    assert "mount_force" not in plain and "points" not in plain


@pytest.mark.parametrize("command", ["impulse", "transient"])
def test_time_exports(cli_system: Path, command: str) -> None:
    out = cli_system.parent / "t.csv"
    extra = ["--generator", "step", "--dt", "1e-3"] if command == "transient" else ["--dt", "1e-3"]
    args = (*extra, "--duration", "0.05", "--forces", "--point", "front=400 mm,-100 mm,300 mm")
    result = invoke(command, cli_system, *args, "--csv", out)
    assert result.exit_code == 0, result.stderr
    header, table = read_csv(out)
    assert header[:7] == ["t [s]", "x [m]", "y [m]", "z [m]", "rx [rad]", "ry [rad]", "rz [rad]"]
    u, theta = table[:, 1:4], table[:, 4:7]
    point = np.stack([column(header, table, f"front.{a} [m]") for a in "xyz"], axis=1)
    expected = u + np.cross(theta, R_POINT)
    np.testing.assert_allclose(point, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    data = json.loads(invoke(command, cli_system, *args, "--json").stdout)
    assert len(data["mount_force"]) == 4
    first = next(iter(data["mount_force"].values()))
    assert set(first) == {"x", "y", "z"} and len(first["x"]) == len(data["time_s"]) == 51
    name = next(iter(data["mount_force"]))
    np.testing.assert_array_equal(column(header, table, f"{name}.z [N]"), first["z"])
    np.testing.assert_allclose(data["points"]["front"]["y"], point[:, 1], rtol=0, atol=0)


@pytest.mark.parametrize(
    "text",
    ["front", "front=1 mm,2 mm", "=1 mm,2 mm,3 mm", "front=400,0,0", "front=1 kg,0,0", "front=nan mm,0,0"],
)
def test_bad_points_are_refused(cli_system: Path, text: str) -> None:
    refused(invoke("frf", cli_system, "--point", text), "--point")


def test_a_failed_rename_restores_the_outputs_already_replaced(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """OutputSet.commit: if the second rename fails, the first target gets its old content back."""
    from mountlab.errors import InputError
    from mountlab.io.results import OutputSet

    first, second = tmp_path / "a.csv", tmp_path / "b.csv"
    first.write_text(SENTINEL, encoding="utf-8")
    outputs = OutputSet()
    outputs.add(first, "--csv")
    outputs.add(second, "--plot")
    outputs.write_text(first, "new a\n")
    outputs.write_text(second, "new b\n")
    real_replace = os.replace
    calls: list[object] = []

    def flaky(src: object, dst: object) -> None:
        calls.append(dst)
        if Path(str(dst)) == second:
            raise OSError(28, "No space left on device")
        real_replace(src, dst)  # type: ignore[arg-type]

    monkeypatch.setattr(os, "replace", flaky)
    with pytest.raises(InputError, match="no output was changed"):
        outputs.commit()
    monkeypatch.setattr(os, "replace", real_replace)
    assert first.read_text(encoding="utf-8") == SENTINEL
    assert names(tmp_path) == ["a.csv"]
