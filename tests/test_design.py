"""Design: writing system files, design variables, the decoupling solver and mount-system optimisation.

Tiers (STYLE.md): round trips and invariants (dump/load, angle inversion, apply on each kind); known-answer
recovery (the paper's Sec. 8.3 TRA-decoupled design, phi = 0 and r_z = 0, paper notes item 15); the
optimisation example meets its spec; bad spec files give located errors.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.assembly import dynamic_stiffness_matrix, mass_matrix
from mountlab.design._decouple import (
    DesignVariable,
    apply,
    current_values,
    decouple,
    roll_purity,
    scale_element,
)
from mountlab.design._optimize import evaluate_design, optimize
from mountlab.errors import InputError
from mountlab.io.spec_file import load_spec, loads_spec, parse_vary
from mountlab.io.write_system import dump_system, write_system
from mountlab.model import orientation_angles
from mountlab.model.body import rotation_xyz
from mountlab.model.elements import Hydraulic, Hysteretic, KelvinVoigt, Table, TransferFunction

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SEC83 = EXAMPLES / "park_singh_sec83_two_hydraulic.yaml"
OPT_SYSTEM = EXAMPLES / "optimize_coupled_hydraulic.yaml"
OPT_SPEC = EXAMPLES / "optimize_coupled_hydraulic.spec.yaml"
SYSTEM_FILES = sorted(
    p for p in EXAMPLES.glob("*.yaml") if not p.name.endswith((".spec.yaml", "_study.yaml"))
)

# Frequencies [rad/s] at which round-tripped dynamic stiffness matrices are compared (inside every table).
OMEGA = 2 * np.pi * np.array([1.0, 7.0, 30.0, 120.0])

# Every element type, a non-trivial orientation, a CG offset, products of inertia and a force at a point.
ALL_ELEMENTS = """
name: "every element: tf, table, hysteretic, hydraulic"
body:
  mass: 120 kg
  inertia: {xx: 4.1 kg*m^2, yy: 6.3 kg*m^2, zz: 5.2 kg*m^2, xy: -0.21 kg*m^2, xz: 0.13 kg*m^2, yz: 0.05 kg*m^2}
  cg: [10 mm, 5 mm, 80 mm]
excitation:
  torque: [100 N*m, 0 N*m, 3 N*m]
  force: [0 N, 20 N, -5 N]
  point: [200 mm, 0 mm, 50 mm]
mounts:
  - name: engine left
    position: [300 mm, -200 mm, -90 mm]
    orientation: [-27.5 deg, 12.25 deg, 3.1 deg]
    u: {k: 150 N/mm, loss_factor: 0.12}
    v: {tf: {num: [2.0, 4500.0, 300000.0], den: [1.0, 90.0]}}  # passive: Im K = ω(90·4500 − 3e5 + 2ω²)/|jω + 90|² ≥ 0
    w: {hydraulic: {k_r: 512.95 N/mm, c_r: 198 N*s/m, m_M: 62.8 kg, c_M: 2666 N*s/m, k_M: 436.95 N/mm}}
  - name: engine right
    position: [300 mm, 200 mm, -90 mm]
    axes: {u: [0.6, 0.8, 0], v: [-0.8, 0.6, 0], w: [0, 0, 1]}
    u: {k: 112 N/mm, c: 12 N*s/m}
    v: {k: 112 N/mm, c: 12 N*s/m}
    w: {table: {f: [0.5 Hz, 10 Hz, 200 Hz], k: [250 N/mm, 300 N/mm, 420 N/mm], c: [40 N*s/m, 25 N*s/m, 10 N*s/m], extrapolate: hold}}
  - name: rear
    position: [-350 mm, 0 mm, -60 mm]
    orientation: [0 deg, 90 deg, 0 deg]
    u: {k: 200 N/mm, c: 20 N*s/m}
    v: {k: 90 N/mm, c: 9 N*s/m}
    w: {k: 90 N/mm, c: 9 N*s/m}
"""


def _same_system(a: mountlab.System, b: mountlab.System) -> None:
    # Tolerance 1e-12 relative: each number goes through one decimal conversion and one unit scaling.
    np.testing.assert_allclose(mass_matrix(b), mass_matrix(a), rtol=1e-12, atol=0)
    ka, kb = dynamic_stiffness_matrix(a, OMEGA), dynamic_stiffness_matrix(b, OMEGA)
    np.testing.assert_allclose(kb, ka, rtol=1e-12, atol=1e-12 * np.max(np.abs(ka)))
    np.testing.assert_allclose(b.excitation.generalized, a.excitation.generalized, rtol=1e-12, atol=1e-12)
    assert [m.name for m in b.mounts] == [m.name for m in a.mounts]
    for ma, mb in zip(a.mounts, b.mounts, strict=True):
        np.testing.assert_allclose(mb.position, ma.position, rtol=0, atol=1e-15)
        np.testing.assert_allclose(mb.rotation, ma.rotation, rtol=0, atol=1e-12)
        assert [type(e) for e in mb.elements] == [type(e) for e in ma.elements]
    assert b.name == a.name
    assert tuple(getattr(b, "dofs", ())) == tuple(getattr(a, "dofs", ()))


# --- writing system files -----------------------------------------------------------------------------


@pytest.mark.parametrize("path", SYSTEM_FILES, ids=lambda p: p.name)
def test_dump_system_round_trips_every_example(path: Path) -> None:
    system = mountlab.load(path)
    if (
        system.receivers
    ):  # a receiver's modes live in a CSV file, which dump_system does not write: it refuses
        with pytest.raises(mountlab.InputError, match=r"receiver\(s\) vehicle.*not supported yet"):
            dump_system(system)
        return
    text = dump_system(system)
    again = mountlab.loads(text)
    _same_system(system, again)
    # A fixed point: writing what was read back changes nothing (but the comment naming the source file).
    assert dump_system(again) == dump_system(dataclasses.replace(system, source=None))


def test_dump_system_round_trips_every_element_type_and_units() -> None:
    system = mountlab.loads(ALL_ELEMENTS)
    text = dump_system(system)
    _same_system(system, mountlab.loads(text))
    assert "cg:" not in text  # positions are written relative to the CG
    assert "300 N/mm" in text and "512.95 N/mm" in text and "deg" in text and "-27.5 deg" in text


def test_dump_system_keeps_reduced_dofs() -> None:
    system = mountlab.load(SYSTEM_FILES[0])
    if "dofs" not in {f.name for f in dataclasses.fields(system)}:
        pytest.skip("this core has no reduced models yet")
    plane = dataclasses.replace(system, dofs=("y", "z", "rx"))
    again = mountlab.loads(dump_system(plane))
    assert again.dofs == ("y", "z", "rx")


def test_write_system_is_whole_or_nothing(tmp_path: Path) -> None:
    system = mountlab.load(SEC83)
    target = tmp_path / "out.yaml"
    write_system(system, target)
    assert target.read_text(encoding="utf-8") == dump_system(system)
    with pytest.raises(InputError, match="does not exist"):
        write_system(system, tmp_path / "missing" / "out.yaml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.yaml"]  # no temporary left behind


def test_orientation_angles_invert_rotation_xyz() -> None:
    rng = np.random.default_rng(5)
    angles = rng.uniform([-np.pi, -np.pi / 2, -np.pi], [np.pi, np.pi / 2, np.pi], size=(200, 3))
    gimbal = np.array([[0.3, np.pi / 2, -0.4], [-1.1, -np.pi / 2, 0.7]])
    for a in np.vstack([angles, gimbal]):
        r = rotation_xyz(a)
        # 1e-12: a few roundings of sin/cos/atan2 on unit-size entries.
        np.testing.assert_allclose(rotation_xyz(orientation_angles(r)), r, atol=1e-12)
    np.testing.assert_allclose(
        orientation_angles(rotation_xyz([0.2, -0.3, 0.4])), [0.2, -0.3, 0.4], atol=1e-14
    )


# --- design variables ----------------------------------------------------------------------------------


def test_apply_position_with_mirror_in_y() -> None:
    system = mountlab.load(SEC83)
    z = DesignVariable("1", "position", "z", -0.12, 0.05, mirror="2")
    y = DesignVariable("3", "position", "y", -0.3, -0.1, mirror="4")
    new = apply(system, [z, y], [-0.01, -0.25])
    m = {mount.name: mount for mount in new.mounts}
    np.testing.assert_allclose(m["1"].position, [0.318, -0.198, -0.01], atol=1e-15)
    np.testing.assert_allclose(m["2"].position, [0.318, 0.198, -0.01], atol=1e-15)
    np.testing.assert_allclose(m["3"].position, [-0.318, -0.25, -0.068], atol=1e-15)
    np.testing.assert_allclose(m["4"].position, [-0.318, 0.25, -0.068], atol=1e-15)
    np.testing.assert_allclose(system.mounts[0].position, [0.318, -0.198, -0.068])  # input unchanged


def test_apply_orientation_mirrors_the_rotation() -> None:
    system = mountlab.load(SEC83)
    phi = DesignVariable("1", "orientation", "x", -1.0, 1.0, mirror="2")
    yaw = DesignVariable("1", "orientation", "z", -1.0, 1.0, mirror="2")
    pitch = DesignVariable("3", "orientation", "y", -1.0, 1.0, mirror="4")
    new = apply(system, [phi, yaw, pitch], [-0.4, 0.1, 0.2])
    m = {mount.name: mount for mount in new.mounts}
    np.testing.assert_allclose(m["1"].rotation, rotation_xyz([-0.4, 0.0, 0.1]), atol=1e-15)
    s = np.diag([1.0, -1.0, 1.0])  # reflection in the x-z plane
    np.testing.assert_allclose(m["2"].rotation, s @ m["1"].rotation @ s, atol=1e-15)
    np.testing.assert_allclose(m["3"].rotation, rotation_xyz([np.radians(-15), 0.2, 0.0]), atol=1e-15)
    np.testing.assert_allclose(m["4"].rotation, rotation_xyz([np.radians(15), 0.2, 0.0]), atol=1e-15)


def test_apply_at_current_values_reproduces_the_system() -> None:
    system = mountlab.load(SEC83)
    variables = [
        DesignVariable("1", "orientation", "x", -1.0, 1.0, mirror="2"),
        DesignVariable("1", "position", "z", -0.12, 0.05, mirror="2"),
        DesignVariable("3", "rate", "all", 0.5, 2.0, mirror="4"),
    ]
    values = current_values(system, variables)
    np.testing.assert_allclose(values, [np.radians(-15), -0.068, 1.0], atol=1e-15)
    same = apply(system, variables, values)
    k0, k1 = dynamic_stiffness_matrix(system, OMEGA), dynamic_stiffness_matrix(same, OMEGA)
    np.testing.assert_allclose(k1, k0, rtol=1e-14, atol=1e-14 * np.max(np.abs(k0)))


def test_apply_rate_scales_elements() -> None:
    system = mountlab.load(SEC83)
    w = DesignVariable("1", "rate", "w", 0.2, 2.0)
    rubber = DesignVariable("2", "rate", "w", 0.2, 2.0, part="rubber")
    every = DesignVariable("3", "rate", "all", 0.2, 2.0)
    new = apply(system, [w, rubber, every], [1.5, 0.5, 0.8])
    old = {m.name: m for m in system.mounts}
    m = {mount.name: mount for mount in new.mounts}
    # Whole hydraulic element: K(jω) scales exactly, so the notch and peak stay put.
    np.testing.assert_allclose(
        m["1"].elements[2].dynamic_stiffness(OMEGA), 1.5 * old["1"].elements[2].dynamic_stiffness(OMEGA)
    )
    assert m["1"].elements[0] is old["1"].elements[0]
    h = m["2"].elements[2]
    assert isinstance(h, Hydraulic)
    assert (h.k_r, h.c_r) == pytest.approx((0.5 * 512.95e3, 0.5 * 198.0))
    assert (h.m_M, h.c_M, h.k_M) == (62.8, 2666.0, 436.95e3)
    for e_new, e_old in zip(m["3"].elements, old["3"].elements, strict=True):
        np.testing.assert_allclose(e_new.dynamic_stiffness(OMEGA), 0.8 * e_old.dynamic_stiffness(OMEGA))
    assert m["4"] is old["4"]  # untouched mounts are the same objects


def test_scale_element_every_type() -> None:
    elements = [
        KelvinVoigt(k=2e5, c=30.0),
        Hysteretic(k=2e5, loss_factor=0.1),
        Hydraulic(k_r=5e5, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=4.4e5),
        TransferFunction.from_coefficients(np.array([2.0, 450.0, 3e5]), np.array([1.0, 90.0])),
        Table(np.array([1.0, 10.0, 100.0]), np.array([2e5, 2.5e5, 3e5]), np.array([40.0, 30.0, 20.0])),
    ]
    omega = 2 * np.pi * np.array([1.0, 5.0, 50.0])
    for element in elements:
        scaled = scale_element(element, 1.7)
        np.testing.assert_allclose(scaled.dynamic_stiffness(omega), 1.7 * element.dynamic_stiffness(omega))
        assert type(scaled) is type(element)


def test_design_variable_errors() -> None:
    system = mountlab.load(SEC83)
    with pytest.raises(InputError, match="axis"):
        DesignVariable("1", "rate", "x", 0.5, 2.0)
    with pytest.raises(InputError, match="lower < upper"):
        DesignVariable("1", "position", "z", 0.1, -0.1)
    with pytest.raises(InputError, match="positive"):
        DesignVariable("1", "rate", "w", 0.0, 2.0)
    with pytest.raises(InputError, match="no mount named '9'"):
        apply(system, [DesignVariable("9", "position", "z", -0.1, 0.1)], [0.0])
    clash = [
        DesignVariable("1", "position", "z", -0.1, 0.1, mirror="2"),
        DesignVariable("2", "position", "z", -0.1, 0.1),
    ]
    with pytest.raises(InputError, match="both set position z of mount '2'"):
        apply(system, clash, [0.0, 0.0])
    with pytest.raises(InputError, match="1 values for 2"):
        apply(system, [*clash[:1], DesignVariable("3", "rate", "w", 0.5, 2)], [0.0])


# --- decoupling (Sec. 8.3) -----------------------------------------------------------------------------

PHI_RZ = (
    DesignVariable("1", "orientation", "x", np.radians(-45), np.radians(45), mirror="2"),
    DesignVariable("1", "position", "z", -0.12, 0.05, mirror="2"),
)


def _eq38_height(phi: float, l_k: float = 2.5, r_y: float = 0.198) -> float:
    """Eq. 38: r_z of a focalized symmetric pair (mounts below the CG: negative)."""
    return -r_y * (l_k - 1) * np.tan(phi) / (l_k * np.tan(phi) ** 2 + 1)


def test_decouple_finds_the_papers_tra_decoupled_design() -> None:
    """From the coupled start (phi = 15 deg, r_z = -68 mm) to the TRA-decoupled design of Table 6.

    Paper notes item 15: the decoupled design is phi = 0 and r_z = 0 for mounts 1-2. The rear pair stays at
    phi = 15 deg, r_z = -68 mm, where Eq. 38 wants -67.47 mm: focalized only to 0.53 mm (like item 16), so
    no front-pair design is exactly pure; the purest is within 1 mm of r_z = 0 (it trades the remaining y
    and yaw components), and phi = 0 to 1e-4 rad. The test below removes the 0.53 mm and finds (0, 0) exactly.
    """
    system = mountlab.load(SEC83)
    result = decouple(system, PHI_RZ, method="mechanical")
    assert result.purity_before < 0.8
    assert result.purity_before == pytest.approx(0.699, abs=5e-4)  # rx KE fraction of the 8.9 Hz mode
    assert result.success and result.purity_after > 0.999
    phi, r_z = result.values
    assert abs(phi) < 1e-4  # rad
    assert abs(r_z) < 1e-3  # m
    assert roll_purity(result.system, "mechanical") == pytest.approx(
        (result.purity_after, result.frequency_after_hz)
    )
    # The design is the same whether the hydraulic mounts are Method III or Method II (same right vectors).
    np.testing.assert_allclose(decouple(system, PHI_RZ, method="tf").values, result.values, atol=1e-6)


def test_decouple_recovers_phi_zero_rz_zero_exactly() -> None:
    """With the rear pair on Eq. 38 exactly, phi = 0 and r_z = 0 is an exact solution: found to 1e-9."""
    system = mountlab.load(SEC83)
    rear = [DesignVariable("3", "position", "z", -0.2, 0.0, mirror="4")]
    system = apply(system, rear, [_eq38_height(np.radians(15))])
    result = decouple(system, PHI_RZ, method="mechanical")
    np.testing.assert_allclose(result.values, [0.0, 0.0], atol=1e-9)
    assert result.purity_after > 1 - 1e-12
    assert result.evaluations < 100


def test_decouple_leaves_a_decoupled_design_alone() -> None:
    """Real modes of the Sec. 8.3 start are decoupled (Eq. 38 holds to 0.5 mm): nothing to do."""
    system = mountlab.load(SEC83)
    result = decouple(system, PHI_RZ, method="real")
    assert result.purity_before > 0.9999 and result.success
    assert result.system is system and result.evaluations == 0
    np.testing.assert_array_equal(result.values, result.initial_values)


def test_decouple_refuses_a_dof_that_is_not_one() -> None:
    with pytest.raises(InputError, match="unknown dof"):
        decouple(mountlab.load(SEC83), PHI_RZ, target="roll")


# --- optimisation ----------------------------------------------------------------------------------------


def _max_roll_purity(system: mountlab.System) -> float:
    """Independent check: the largest rx KE fraction among body modes of the complex system."""
    result = mountlab.modes(system, "mechanical")
    assert isinstance(result, mountlab.ComplexModes)
    body = [r for r, kind in enumerate(result.kinds) if kind == "body"]
    return float(np.max(result.ke_fractions[body, 3]))


def test_optimisation_example_meets_its_spec(tmp_path: Path) -> None:
    system = mountlab.load(OPT_SYSTEM)
    spec = load_spec(OPT_SPEC, system)
    assert _max_roll_purity(system) < 0.8  # the start is badly coupled
    result = optimize(system, spec)
    rows = {row["quantity"]: row for row in result.table}
    before = evaluate_design(system, spec)
    assert np.min(before.constraints) < 0  # and infeasible: roll out of band, near idle, impure
    assert before.frequency_hz["rx"] > 23 and before.purity["rx"] < 0.6
    assert result.success, [r for r in result.table if not r["ok"]]
    for dof in ("x", "y", "z", "rx", "ry", "rz"):
        assert rows[f"frequency {dof}"]["ok"]
    assert rows["purity rx"]["after"] > 0.95
    assert _max_roll_purity(result.system) > 0.95
    assert result.elapsed_s < 30  # about 1 s on a laptop; generous for slow CI machines
    # The result is a system file: written and read back, it has the same modes.
    write_system(result.system, tmp_path / "optimised.yaml")
    back = mountlab.load(tmp_path / "optimised.yaml")
    np.testing.assert_allclose(
        mountlab.modes(back, "mechanical").natural_frequencies_hz,
        mountlab.modes(result.system, "mechanical").natural_frequencies_hz,
        rtol=1e-10,
    )


def test_optimisation_example_with_differential_evolution() -> None:
    system = mountlab.load(OPT_SYSTEM)
    spec = dataclasses.replace(
        load_spec(OPT_SPEC, system), backend="differential_evolution", maxiter=8, popsize=4, seed=3
    )
    result = optimize(system, spec)
    assert result.success, [r for r in result.table if not r["ok"]]
    assert _max_roll_purity(result.system) > 0.95
    again = optimize(system, spec)
    np.testing.assert_array_equal(again.values, result.values)  # seeded: reproducible


# --- spec files ------------------------------------------------------------------------------------------

SPEC_TEXT = OPT_SPEC.read_text(encoding="utf-8")


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


# (description, old, new, line marker in the new text, field, message regex)
BAD_SPECS = [
    (
        "unknown mount",
        '{mount: "1", kind: position',
        '{mount: "7", kind: position',
        "kind: position",
        "variables[1].mount",
        r"no mount named '7'",
    ),
    ("unknown unit", "-120 mm", "-120 mmm", "-120 mmm", "variables[1].bounds[0]", r"unknown unit"),
    ("wrong dimension", "-120 mm", "-120 deg", "-120 deg", "variables[1].bounds[0]", r"length"),
    (
        "rate axis",
        "kind: rate, axis: w",
        "kind: rate, axis: x",
        "kind: rate",
        "variables[2].axis",
        r"u \| v \| w",
    ),
    ("misspelt key", "purity:", "purty:", "purty:", "purty", r"did you mean 'purity'"),
    ("unknown dof", "  rz: [20 Hz", "  rzz: [20 Hz", "rzz:", "bands.rzz", r"did you mean 'rz'"),
    ("band order", "[15 Hz, 23 Hz]", "[23 Hz, 15 Hz]", "[23 Hz, 15 Hz]", "bands.rx", r"low < high"),
    ("purity above 1", "purity: {rx: 0.95}", "purity: {rx: 1.5}", "purity:", "purity.rx", r"\(0, 1\)"),
    (
        "one bound",
        "bounds: [0.2, 1.5]",
        "bounds: [0.2]",
        "bounds: [0.2]",
        "variables[2].bounds",
        r"lower, upper",
    ),
    ("idle key", "margin: 2 Hz", "margn: 2 Hz", "margn", "idle.margn", r"did you mean 'margin'"),
    ("backend", "backend: minimize", "backend: newton", "backend:", "backend", r"minimize"),
    (
        "negative rate",
        "bounds: [0.2, 1.5]",
        "bounds: [-0.2, 1.5]",
        "[-0.2, 1.5]",
        "variables[2].bounds[0]",
        r"positive",
    ),
    (
        "mirror itself",
        'mirror: "2"}\n  - {mount: "1", kind: position',
        'mirror: "1"}\n  - {mount: "1", kind: position',
        'mirror: "1"',
        "variables[0].mirror",
        r"itself",
    ),
    (
        "same quantity twice",
        'kind: position, axis: z, bounds: [-120 mm, 0 mm], mirror: "2"',
        "kind: orientation, axis: x, bounds: [-120 mm, 0 mm]",
        "kind: orientation, axis: x, bounds: [-120",
        "variables[1].bounds[0]",
        r"angle",
    ),
    (
        "deflection limit",
        "max_deflection: 4 mm",
        "max_deflection: -4 mm",
        "max_deflection",
        "static.max_deflection",
        r"positive",
    ),
    ("rpm unit", "rpm: 800", "rpm: 800 N", "rpm:", "idle.rpm", r"frequency"),
    ("duplicate key", "seed: 1\n", "seed: 1\nseed: 2\n", "seed: 2", "seed", r"duplicate"),
    (
        "no variables",
        "variables:\n",
        "variables: []\nold_variables:\n",
        "old_variables",
        "old_variables",
        r"unknown key",
    ),
]


@pytest.mark.parametrize(
    ("what", "old", "new", "marker", "field", "pattern"), BAD_SPECS, ids=[b[0] for b in BAD_SPECS]
)
def test_bad_spec_file_is_located(
    tmp_path: Path, what: str, old: str, new: str, marker: str, field: str, pattern: str
) -> None:
    assert old in SPEC_TEXT, what
    text = SPEC_TEXT.replace(old, new, 1)
    path = tmp_path / "bad.spec.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_spec(path, mountlab.load(OPT_SYSTEM))
    where = info.value.location
    assert where.file == str(path)
    assert where.line == _line_of(text, marker), str(info.value)
    assert where.field == field, str(info.value)
    assert re.search(pattern, info.value.message), info.value.message


def test_same_quantity_twice_is_located_at_the_variable() -> None:
    text = SPEC_TEXT.replace(
        '{mount: "1", kind: rate, axis: w, bounds: [0.2, 1.5]}',
        '{mount: "2", kind: orientation, axis: x, bounds: [-10 deg, 10 deg]}',
    )
    with pytest.raises(InputError, match="both set orientation x of mount '2'") as info:
        loads_spec(text, file="s.yaml", system=mountlab.load(OPT_SYSTEM))
    assert info.value.location.field == "variables[2]"
    assert info.value.location.line == _line_of(text, '{mount: "2", kind: orientation')


def test_spec_rate_bounds_as_stiffness_and_units() -> None:
    system = mountlab.load(OPT_SYSTEM)
    text = SPEC_TEXT.replace("bounds: [0.2, 1.5]", "bounds: [102.59 N/mm, 769.425 N/mm]").replace(
        "rx: 0.95}", 'rx: "95 %"}'
    )
    spec = loads_spec(text, system=system)
    rate = spec.variables[2]
    assert (rate.lower, rate.upper) == pytest.approx((0.2, 1.5))  # divided by k_r = 512.95 N/mm
    assert spec.purity[0].minimum == pytest.approx(0.95)
    assert spec.idle is not None and spec.idle.firing_frequency_hz == pytest.approx(80 / 3)
    assert spec.static is not None and spec.static.limit_for("3") == pytest.approx(0.004)


def test_parse_vary() -> None:
    system = mountlab.load(SEC83)
    assert parse_vary("1.orientation.x=-45 deg,45 deg,mirror=2", system) == DesignVariable(
        "1", "orientation", "x", np.radians(-45), np.radians(45), mirror="2"
    )
    assert parse_vary("1.rate.w=0.5,2,part=rubber", system).part == "rubber"
    for text, pattern in [
        ("1.position.z=1", "cannot read"),
        ("1.orient.x=1,2", "unknown kind"),
        ("9.rate.w=1,2", "no mount named '9'"),
        ("1.position.z=-1 mm,1 mm,flip=2", "unknown option"),
    ]:
        with pytest.raises(InputError, match=pattern) as info:
            parse_vary(text, system)
        assert info.value.location.field == "--vary"
