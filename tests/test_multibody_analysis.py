"""Analyses of several bodies (issue 12, step 3): real and complex modes with KE fractions per body, the
frequency response by Methods I/II/III, loads on any body, and the JSON outputs.

References are independent of the analysis code: numpy's eigenvalues of M⁻¹K, the one-body system and
the merged rigid body (tests/test_multibody_assembly.py builds them), Maxwell-Betti reciprocity, and the
hand-solved D(ω) q = f.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.analysis._frf import FrfMethod
from mountlab.assembly import dynamic_stiffness_matrix, mass_matrix
from mountlab.cli import app
from mountlab.model.elements import Element, KelvinVoigt, Maxwell
from mountlab.model.system import Excitation, System
from test_multibody_assembly import (
    POWERTRAIN,
    SUBFRAME,
    _frequencies,
    _hydraulic,
    _iso,
    _merged,
    _tf_bushing,
    _two_body,
)


def _kv(k: float, c: float = 0.0) -> KelvinVoigt:
    return KelvinVoigt(k=k, c=c)


def test_real_modes_of_two_bodies() -> None:
    system = _two_body()
    result = mountlab.real_modes(system)
    # numpy's eigenvalues of M⁻¹K (a different algorithm from the Cholesky/eigh path): 1e-10 relative.
    np.testing.assert_allclose(2 * np.pi * result.natural_frequencies_hz, _frequencies(system), rtol=1e-10)
    assert result.mode_shapes.shape == (12, 12) and result.body_names == ("powertrain", "subframe")
    # Fractions of the total kinetic energy over both bodies sum to 1; the first body's are normalised
    # within it; the shares are the per-body sums (rounding only).
    np.testing.assert_allclose(result.ke_fractions_bodies.sum(axis=(1, 2)), 1.0, atol=1e-12)
    np.testing.assert_allclose(result.body_share, result.ke_fractions_bodies.sum(axis=2), atol=1e-15)
    np.testing.assert_allclose(result.ke_fractions.sum(axis=1), 1.0, atol=1e-12)
    m = mass_matrix(system)
    phi = result.mode_shapes
    energy = phi * (m @ phi)  # φ_i (Mφ)_i per coordinate and mode: the KE fractions by hand
    np.testing.assert_allclose(
        result.body_share[:, 1], energy[6:].sum(axis=0) / energy.sum(axis=0), atol=1e-12
    )
    # The six low modes are the powertrain's, the six high ones the subframe's (the bushings are 4x stiffer).
    assert np.all(result.body_share[:6, 0] > 0.9) and np.all(result.body_share[6:, 1] > 0.9)
    assert all(d.startswith("powertrain.") for d in result.dominant[:6])


def test_heavy_stiff_subframe_modes_are_the_one_body_modes() -> None:
    # As in test_multibody_assembly (relative frequency shifts ≤ 0.25e-6): real modes to 1e-6, and the
    # complex modes of a hydraulic engine mount too (its internal coordinate sits between the bodies).
    heavy = dataclasses.replace(SUBFRAME, mass=SUBFRAME.mass * 1e6, inertia=SUBFRAME.inertia * 1e6)
    bushing = _iso(8.0e5 * 1e6, 300.0 * 1e6)
    engine = (_kv(2.0e5, 150.0), _kv(2.0e5, 150.0), _hydraulic())
    system = _two_body(engine=engine, bushing=bushing, subframe=heavy)
    single = _two_body(engine=engine, ground_engine=True)
    real2 = mountlab.real_modes(system).natural_frequencies_hz
    real1 = mountlab.real_modes(single).natural_frequencies_hz
    np.testing.assert_allclose(real2[:6], real1, rtol=1e-6)
    c2 = mountlab.complex_modes(system, "mechanical")
    c1 = mountlab.complex_modes(single, "mechanical")
    low = c2.eigenvalues[np.abs(c2.eigenvalues) < 2 * np.pi * 50]
    assert low.size == c1.eigenvalues.size
    np.testing.assert_allclose(low, c1.eigenvalues, rtol=1e-6)
    # The powertrain-dominated modes carry (almost) no subframe energy: share ≤ 1e-6 · a few.
    assert np.all(c2.body_share[: c1.eigenvalues.size, 1] < 1e-5)
    np.testing.assert_allclose(c2.ke_fractions[: c1.eigenvalues.size], c1.ke_fractions, atol=1e-5)


def test_stiff_joints_give_the_merged_body_modes() -> None:
    system = _two_body(engine=_iso(8.0e5 * 1e6))
    body, c = _merged(POWERTRAIN, SUBFRAME)
    bushings = tuple(
        dataclasses.replace(m, position=m.position - c, connects=None) for m in system.mounts[3:]
    )
    merged = System(body=body, mounts=bushings)
    two = mountlab.real_modes(system).natural_frequencies_hz[:6]
    np.testing.assert_allclose(two, mountlab.real_modes(merged).natural_frequencies_hz, rtol=1e-5)


@pytest.mark.parametrize(
    ("bushing", "methods"),
    [
        ((_kv(8.0e5, 300.0), _kv(8.0e5, 300.0), _tf_bushing()), ("tf", "tf-paper")),
        (
            (_kv(8.0e5, 300.0), Maxwell(k0=6.0e5, branches=((3.0e5, 900.0),)), _kv(9.0e5, 200.0)),
            ("mechanical", "tf"),
        ),
    ],
)
def test_frf_methods_agree(bushing: tuple[Element, Element, Element], methods: tuple[FrfMethod, ...]) -> None:
    # Exact methods for these elements: agreement to rounding, 1e-9 relative to each frequency's largest
    # response (the modal sums' conditioning on this system is below ~1e5).
    engine = (_kv(2.0e5, 150.0), _kv(2.0e5, 150.0), _hydraulic())
    system = _two_body(engine=engine, bushing=bushing)
    f = np.geomspace(0.5, 200.0, 60)
    for excitation in (
        Excitation(torque=np.array([1.0, 0.2, 0.0])),
        Excitation(force=np.array([0.0, 1.0, 0.5]), body="subframe"),
    ):
        loaded = dataclasses.replace(system, excitation=excitation)
        direct = mountlab.frf(loaded, f, "direct")
        scale = np.max(np.abs(direct.body_responses), axis=(1, 2))[:, None, None]
        for method in methods:
            other = mountlab.frf(loaded, f, method)
            assert np.max(np.abs(other.body_responses - direct.body_responses) / scale) < 1e-9, method
            forces = np.max(np.abs(direct.mount_force), axis=(1, 2))[:, None, None]
            assert np.max(np.abs(other.mount_force - direct.mount_force) / forces) < 1e-9, method


def test_load_on_the_subframe_and_reciprocity() -> None:
    system = _two_body()
    f = np.array([3.0, 11.0, 47.0])
    omega = 2 * np.pi * f
    unit_sub = dataclasses.replace(
        system, excitation=Excitation(force=np.array([0.0, 0.0, 1.0]), body="subframe")
    )
    unit_pt = dataclasses.replace(system, excitation=Excitation(force=np.array([0.0, 0.0, 1.0])))
    r_sub = mountlab.frf(unit_sub, f).body_responses
    r_pt = mountlab.frf(unit_pt, f).body_responses
    # Maxwell-Betti: D(ω) is symmetric, so z of the powertrain under a unit z force on the subframe
    # equals z of the subframe under a unit z force on the powertrain (rounding of two LU solves).
    np.testing.assert_allclose(r_sub[:, 0, 2], r_pt[:, 1, 2], rtol=1e-12)
    # And both equal the hand-solved D(ω)⁻¹ column.
    d = dynamic_stiffness_matrix(system, omega) - omega[:, None, None] ** 2 * mass_matrix(system)
    column = np.linalg.solve(d, np.broadcast_to(np.eye(12)[:, 8], (3, 12))[..., None])[..., 0]
    np.testing.assert_allclose(r_sub.reshape(3, 12), column, rtol=1e-12, atol=1e-12 * np.abs(column).max())
    # The first body's response is `response`.
    np.testing.assert_array_equal(mountlab.frf(unit_sub, f).response, r_sub[:, 0])


def _file(tmp_path: Path) -> Path:
    text = (Path(__file__).parent / "fixtures" / "good_minimal.yaml").read_text()
    body, mounts = text.split("excitation:", 1)[0], text.split("mounts:", 1)[1]
    sub = "\n".join(
        f"  - {{name: s{i}, connects: [subframe, ground], position: [{x} mm, {y} mm, -300 mm], "
        "u: {k: 800 N/mm, c: 300 N*s/m}, v: {k: 800 N/mm, c: 300 N*s/m}, w: {k: 1000 N/mm, c: 300 N*s/m}}"
        for i, (x, y) in enumerate([(300, 400), (300, -400), (-500, 400), (-500, -400)])
    )
    bodies = body.replace("body:\n", "bodies:\n  - name: powertrain\n").replace(
        "  mass: 100.5", "    mass: 100.5"
    )
    bodies = bodies.replace("  inertia: {xx: 1.65", "    inertia: {xx: 1.65")
    bodies += (
        "  - name: subframe\n    mass: 30 kg\n    cg: [-100 mm, 0 mm, -280 mm]\n"
        "    inertia: {xx: 1.5 kg*m^2, yy: 0.8 kg*m^2, zz: 2 kg*m^2, xy: 0, xz: 0, yz: 0}\n"
    )
    mounts = mounts.replace("    position:", "    connects: [powertrain, subframe]\n    position:")
    path = tmp_path / "two.yaml"
    path.write_text(bodies + "excitation:\n  torque: [1 N*m, 0 N*m, 0 N*m]\nmounts:" + mounts + sub + "\n")
    return path


def test_cli_json_of_several_bodies(tmp_path: Path) -> None:
    path = _file(tmp_path)
    runner = CliRunner()
    modes = runner.invoke(app, ["modes", str(path), "--method", "mechanical", "--json"])
    assert modes.exit_code == 0, modes.output
    data = json.loads(modes.output)
    for mode in data["modes"]:
        bodies = mode["ke_fraction_bodies"]
        assert set(bodies) == {"powertrain", "subframe"} and set(bodies["subframe"]) == {
            "x",
            "y",
            "z",
            "rx",
            "ry",
            "rz",
        }
        total = sum(sum(v.values()) for v in bodies.values())
        assert abs(total - 1.0) < 1e-12  # fractions of the total: rounding only
        assert abs(sum(mode["ke_fraction"].values()) - 1.0) < 1e-12  # the first body, within it
        assert abs(mode["body_share"]["powertrain"] - sum(bodies["powertrain"].values())) < 1e-12
    frf = runner.invoke(app, ["frf", str(path), "--fmin", "1", "--fmax", "50", "--points", "7", "--json"])
    assert frf.exit_code == 0, frf.output
    out = json.loads(frf.output)
    assert set(out["bodies"]) == {"powertrain", "subframe"}
    assert out["bodies"]["powertrain"]["rx"] == out["response"]["rx"]
    table = runner.invoke(app, ["modes", str(path)])
    assert table.exit_code == 0 and "subframe %" in table.output
    refused = runner.invoke(app, ["modes", str(path), "--adjoint"])
    assert refused.exit_code == 2 and "--json" in refused.output


def test_single_body_json_is_unchanged() -> None:
    system = mountlab.load(Path(__file__).parent / "fixtures" / "good_minimal.yaml")
    for result in (mountlab.real_modes(system), mountlab.complex_modes(system, "mechanical")):
        assert "ke_fraction_bodies" not in result.to_dict()["modes"][0]
        assert result.body_share.shape == (6, 1)
    assert "bodies" not in mountlab.frf(system, [1.0, 2.0]).to_dict()
