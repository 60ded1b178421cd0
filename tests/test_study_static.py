"""Static deflections per load case in a study: every variant's exact-kinematics equilibrium.

Checked against a closed form (a symmetric body on four equal mounts with a bump stop, where the
equilibrium is a pure translation), against the one-variant operating-point solver on the powertrain
with its stops engaged, and through the one-variant fallback; plus the study file's checks."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import mountlab.design._batched_static as batched_static
from mountlab.analysis._operating import operating_point
from mountlab.design._sampling import sample_values
from mountlab.design._study import evaluate_chunk, prepare, study
from mountlab.design._variants import apply_values
from mountlab.errors import InputError, NumericalError
from mountlab.io.study_file import loads_study

G = 9.80665
MASS = 120.0  # kg
K = 100e3  # N/m, the rate of each mount's w axis
STOP_CLEARANCE = 2.5e-3  # m
STOP_RATE = 400e3  # N/m

SYSTEM = f"""
name: four equal mounts, a bump stop on each
body:
  mass: {MASS} kg
  inertia: {{xx: 4 kg*m^2, yy: 5 kg*m^2, zz: 6 kg*m^2}}
gravity: [0 m/s^2, 0 m/s^2, -{G} m/s^2]
load_cases:
  - {{name: curb, gravity: true}}
mounts:
""" + "".join(
    f"""  - name: m{i}
    position: [{x} mm, {y} mm, 0 mm]
    u: {{k: 50 N/mm}}
    v: {{k: 50 N/mm}}
    w: {{k: {K / 1e3} N/mm, curve: {{rate: {K / 1e3} N/mm, stops: {{negative: {{clearance: {STOP_CLEARANCE * 1e3} mm, rate: {STOP_RATE / 1e3} N/mm}}}}}}}}
"""
    for i, (x, y) in enumerate([(300, 200), (-300, 200), (300, -200), (-300, -200)])
)

CLOSED_FORM_STUDY = """
system: four.yaml
method: real
sampler: {kind: grid, levels: 5}
parameters:
  - {field: "body.mass", kind: scale, distribution: uniform, low: 0.6, high: 1.6}
  - {field: "mounts[*].w", kind: scale, distribution: uniform, low: 0.8, high: 1.25, common: true}
outputs: [static]
requirements:
  - {output: "static[curb].m0.w", above: -3 mm}
"""


def _sag(mass_factor: float, rate_factor: float) -> float:
    """Each mount's compression [m] under a quarter of the weight: k f d = W/4 below the clearance,
    k f d + k_s f (d − c) = W/4 beyond it (the stop scales with the element, as its curve does)."""
    quarter = MASS * mass_factor * G / 4.0
    d = quarter / (K * rate_factor)
    if d <= STOP_CLEARANCE:
        return d
    return (quarter + STOP_RATE * rate_factor * STOP_CLEARANCE) / (rate_factor * (K + STOP_RATE))


def test_closed_form_with_the_stop_engaged_in_some_variants(tmp_path: Path) -> None:
    (tmp_path / "four.yaml").write_text(SYSTEM)
    spec = loads_study(CLOSED_FORM_STUDY, file="study.yaml", folder=tmp_path)
    result = study(spec, chunk=7)
    table = result.variants
    sags = [_sag(m, f) for m, f in zip(table["body.mass"], table["mounts[*].w"], strict=True)]
    engaged = sum(s > STOP_CLEARANCE for s in sags)
    assert 0 < engaged < len(sags)  # both branches of the closed form are exercised
    for i in range(4):
        # Newton's last step lands at round-off: 1e-12 m on deflections of millimetres.
        assert np.allclose(table[f"static[curb].m{i}.w"], -np.array(sags), rtol=0, atol=1e-12)
        # Symmetry: no shear deflection (the body only translates).
        assert np.max(np.abs(table[f"static[curb].m{i}.u"])) < 1e-12
    # The requirement is read in mm and counted on the closed form.
    req = result.summary.requirements[0]
    assert req.met == sum(-s >= -3e-3 for s in sags)
    assert req.n == len(sags)


POWERTRAIN_STUDY = """
system: powertrain_load_cases.yaml
method: mechanical
sampler: {kind: random, samples: 96, seed: 3}
parameters:
  - {field: "mounts['engine'].w", kind: scale, distribution: normal, sigma: 0.1}
  - {field: "mounts['front'].w", kind: scale, distribution: uniform, low: 0.7, high: 1.3}
  - {field: "mounts['rear'].*", kind: scale, distribution: uniform, low: 0.7, high: 1.3}
  - {field: "mounts[1].position.z", kind: offset, distribution: uniform, low: -5 mm, high: 5 mm}
  - {field: "body.mass", kind: scale, distribution: uniform, low: 0.9, high: 1.1}
outputs: [modes, static]
"""


def _one_by_one(spec, values: np.ndarray, rows: range) -> dict[str, np.ndarray]:  # type: ignore[no-untyped-def]
    """The deflection columns from `operating_point` on each variant (load stepping from the unloaded
    pose, one variant at a time)."""
    out: dict[str, list[float]] = {}
    for v in rows:
        variant = apply_values(spec.system, spec.parameters, values[v])
        for case in variant.load_cases:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # table curves extrapolated: the same in both
                op = operating_point(variant, case.name)
            for m, mount in enumerate(variant.mounts):
                for a, axis in enumerate("uvw"):
                    out.setdefault(f"static[{case.name}].{mount.name}.{axis}", []).append(op.deflection[m, a])
    return {k: np.array(v) for k, v in out.items()}


def test_powertrain_equals_the_one_variant_solver(examples_dir: Path) -> None:
    spec = loads_study(POWERTRAIN_STUDY, file="study.yaml", folder=examples_dir)
    kernel, names = prepare(spec)
    values = sample_values(spec.sampler, spec.parameters)
    columns = evaluate_chunk(kernel, 0, values)
    expected = _one_by_one(spec, values, range(values.shape[0]))
    assert set(expected) <= set(names)
    assert len(expected) == 5 * 4 * 3  # five cases, four mounts, three axes
    stops = 0
    for name, column in expected.items():
        # Both converge to 1e-10 of the load: deflections agree to 1e-9 m (measured 7e-13).
        assert np.max(np.abs(columns[name] - column)) < 1e-9, name
        stops += int(np.sum(np.abs(column) > 4e-3))
    assert stops > 0  # some variants sit on their stops


def test_the_fallback_solves_alone(examples_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = loads_study(POWERTRAIN_STUDY, file="study.yaml", folder=examples_dir)
    kernel, _ = prepare(spec)
    values = sample_values(spec.sampler, spec.parameters)[:6]
    stacked = evaluate_chunk(kernel, 0, values)
    calls: list[int] = []
    alone = batched_static._alone

    def counted(*args):  # type: ignore[no-untyped-def]
        calls.append(1)
        return alone(*args)

    monkeypatch.setattr(batched_static, "BATCH_ITERATIONS", 0)
    monkeypatch.setattr(batched_static, "_alone", counted)
    fallback = evaluate_chunk(kernel, 0, values)
    assert len(calls) == 6 * 5  # every variant under every case
    for name in stacked:
        if name.startswith("static["):
            assert np.max(np.abs(fallback[name] - stacked[name])) < 1e-9, name


def test_a_variant_no_mount_can_reach_is_named(tmp_path: Path) -> None:
    (tmp_path / "four.yaml").write_text(SYSTEM)
    text = CLOSED_FORM_STUDY.replace("high: 1.6", "high: 400").replace("levels: 5", "levels: 3")
    spec = loads_study(text, file="study.yaml", folder=tmp_path)
    with pytest.raises(
        NumericalError, match=r"^variant \d+ \(body.mass=.*\): load case 'curb': .* more than 100 mm"
    ):
        study(spec)


def test_static_needs_load_cases(examples_dir: Path) -> None:
    text = POWERTRAIN_STUDY.replace("powertrain_load_cases.yaml", "park_singh_sec52_hydraulic.yaml")
    text = text.replace("mounts['engine'].w", "mounts[0].w").replace("mounts['front'].w", "mounts[1].w")
    text = text.replace("mounts['rear'].*", "mounts[2].*")
    with pytest.raises(InputError, match="no load_cases") as err:
        loads_study(text, file="study.yaml", folder=examples_dir)
    assert err.value.location is not None and err.value.location.line == 11


def test_modes_unchanged_by_the_static_output(examples_dir: Path) -> None:
    both = loads_study(POWERTRAIN_STUDY, file="study.yaml", folder=examples_dir)
    modes_only = loads_study(
        POWERTRAIN_STUDY.replace("[modes, static]", "[modes]"), file="study.yaml", folder=examples_dir
    )
    a, b = study(both).variants, study(modes_only).variants
    for name in b.columns:
        assert np.array_equal(a[name].to_numpy(), b[name].to_numpy()), name
    assert math.isclose(a.shape[1] - b.shape[1], 60)


def test_curves_evaluate_arrays_as_scalars() -> None:
    from mountlab.model.curves import Stop, StopCurve, TableCurve

    table = TableCurve(
        np.array([-6e-3, -2e-3, 0.0, 1e-3, 4e-3]), np.array([-900.0, -250.0, 0.0, 120.0, 800.0])
    )
    curves = [
        StopCurve(2e5, Stop(4e-3, 2e6), Stop(6e-3, 1e6)),
        StopCurve(1e5),
        table,
        table.scaled(1.3),
    ]
    d = np.concatenate([np.linspace(-9e-3, 9e-3, 1001), table.deflection, [-6e-3, 4e-3, -4e-3, 6e-3]])
    for curve in curves:
        force, rate = curve.evaluate_array(d)
        expected = np.array([curve.evaluate(float(x)) for x in d])
        # The same arithmetic elementwise: equal bit for bit, knots, stop contacts and ends included.
        assert np.array_equal(force, expected[:, 0]) and np.array_equal(rate, expected[:, 1]), (
            curve.describe()
        )
